//! The axis-aligned box, POV-Ray's `box { <corner1>, <corner2> }` (object
//! space; the world orders the corners into `min` and `max`). Its faces are
//! numbered `2a` (the `min` side) and `2a + 1` (the `max` side) for axis `a`.
//!
//! A face's uv is the point's two other coordinates, in axis order after `a`
//! (`a + 1`, `a + 2`, cyclically), normalised to the box's extent. Its
//! tessellation is a grid on each face, shared along the edges.

use luz_math::{Bounds3, Ray, Vec3};

use super::{fraction, grid, lerp, push_if, segments, HitSink, ShapeHit, Surface};

/// A box's fields, borrowed from [`super::Geometry::Box`].
#[derive(Clone, Copy)]
pub(super) struct Cuboid<'a> {
    /// Lower corner (object space).
    pub(super) min: &'a Vec3,
    /// Upper corner (object space).
    pub(super) max: &'a Vec3,
}

/// Where `ray` enters and leaves the box from `min` to `max` (the whole line,
/// behind the origin too), with the faces it crosses there (0–5: -x, +x, -y,
/// +y, -z, +z); `None` when it misses.
pub(super) fn slab_span(ray: &Ray, min: Vec3, max: Vec3) -> Option<(f64, f64, u32, u32)> {
    let inv = Vec3::ONE.div_elem(ray.direction);
    let mut t0 = f64::NEG_INFINITY;
    let mut t1 = f64::INFINITY;
    let mut f0 = 0u32;
    let mut f1 = 0u32;
    for a in 0..3 {
        if ray.direction[a] == 0.0 {
            if ray.origin[a] < min[a] || ray.origin[a] > max[a] {
                return None;
            }
            continue;
        }
        let mut ta = (min[a] - ray.origin[a]) * inv[a];
        let mut tb = (max[a] - ray.origin[a]) * inv[a];
        let (mut fa, mut fb) = (a as u32 * 2, a as u32 * 2 + 1);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
            std::mem::swap(&mut fa, &mut fb);
        }
        if ta > t0 {
            t0 = ta;
            f0 = fa;
        }
        if tb < t1 {
            t1 = tb;
            f1 = fb;
        }
    }
    (t0 <= t1).then_some((t0, t1, f0, f1))
}

impl Surface for Cuboid<'_> {
    fn bounds(&self) -> Bounds3 {
        let Cuboid { min, max } = *self;
        Bounds3::new(*min, *max)
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let Cuboid { min, max } = *self;
        let Some((t0, t1, f0, f1)) = slab_span(ray, *min, *max) else {
            return;
        };
        push_if(hits, t0, t_min, t_max, f0);
        push_if(hits, t1, t_min, t_max, f1);
    }

    fn inside(&self, p: Vec3) -> bool {
        let Cuboid { min, max } = *self;
        p.x > min.x && p.x < max.x && p.y > min.y && p.y < max.y && p.z > min.z && p.z < max.z
    }

    fn normal(&self, _p: Vec3, hit: &ShapeHit) -> Vec3 {
        let a = (hit.index / 2) as usize;
        let mut n = Vec3::ZERO;
        n[a] = if hit.index.is_multiple_of(2) {
            -1.0
        } else {
            1.0
        };
        n
    }

    fn area(&self) -> Option<f64> {
        let Cuboid { min, max } = *self;
        let d = *max - *min;
        Some(2.0 * (d.x * d.y + d.y * d.z + d.z * d.x))
    }

    fn flat_triangles(&self) -> Option<Vec<[Vec3; 3]>> {
        let Cuboid { min, max } = *self;
        let c = |i: usize| {
            Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        // Faces as corner indices, counter-clockwise seen from outside
        // (right-handed arithmetic), so the cross product points out.
        const FACES: [[usize; 4]; 6] = [
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
        ];
        let mut out = Vec::with_capacity(12);
        for f in FACES {
            out.push([c(f[0]), c(f[1]), c(f[2])]);
            out.push([c(f[0]), c(f[2]), c(f[3])]);
        }
        Some(out)
    }

    fn uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let Cuboid { min, max } = *self;
        let a = (hit.index / 2) as usize % 3;
        let unit = |k: usize| {
            let e = max[k] - min[k];
            if e > 0.0 {
                ((p[k] - min[k]) / e).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        (unit((a + 1) % 3), unit((a + 2) % 3))
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        let Cuboid { min, max } = *self;
        // One count per axis, so the faces meeting at an edge share its points.
        let n: [usize; 3] = std::array::from_fn(|k| segments(max[k] - min[k], size, 1));
        let coord = |k: usize, i: usize| lerp(min[k], max[k], fraction(i, n[k]));
        let mut out = Vec::new();
        for a in 0..3 {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            for side in [false, true] {
                let fixed = if side { max[a] } else { min[a] };
                let at = |i: usize, j: usize| {
                    let mut p = Vec3::ZERO;
                    p[a] = fixed;
                    p[b] = coord(b, i);
                    p[c] = coord(c, j);
                    p
                };
                // e_b × e_c = e_a: outwards on the max side.
                grid(n[b], n[c], !side, at, &mut out);
            }
        }
        out
    }
}

impl Cuboid<'_> {
    /// POV-Ray's uv of a box for `uv_mapping`: the six faces laid out as the
    /// cross of a cube map in `[0, 1]²` (a quarter wide, a third high each),
    /// none mirrored seen from outside.
    pub fn pov_uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let d = *self.max - *self.min;
        let q = (p - *self.min).div_elem(d);
        let (third, quarter) = (1.0 / 3.0, 0.25);
        match hit.index {
            0 => (q.z * quarter, third + q.y * third),
            1 => (0.75 - q.z * quarter, third + q.y * third),
            2 => (quarter + q.x * quarter, q.z * third),
            3 => (quarter + q.x * quarter, 1.0 - q.z * third),
            4 => (1.0 - q.x * quarter, third + q.y * third),
            _ => (quarter + q.x * quarter, third + q.y * third),
        }
    }
}
