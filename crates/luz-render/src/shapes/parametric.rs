//! POV-Ray's `parametric`: the surface `S(u, v) = (x(u, v), y(u, v), z(u, v))`
//! over a rectangle of `(u, v)`, seen only inside its container. It is not
//! solid: nothing is inside it, and a ray meets it once (its nearest point
//! in the container), as in POV-Ray.
//!
//! POV-Ray finds the hit by subdividing the `(u, v)` rectangle with bounds
//! from `max_gradient`. Here the surface is sampled once on a grid whose
//! cells are about as long in u as in v on the surface (some 32 000 cells),
//! the grid's triangles that reach the container go into a triangle BVH,
//! and a ray's hits on those triangles, nearest first, are refined by
//! Newton's method on `S(u, v) = o + t d` (in u, v and t) to the surface
//! itself; a hit that does not converge keeps the triangle's. The normal is
//! POV-Ray's: the cross product of the forward differences of `S` over
//! `accuracy` in u and in v. The uv is `(u, v)` scaled to `[0, 1]²`
//! (`uv_mapping` sees `(u, v)` themselves, as POV-Ray's); the area and the
//! tessellation are the grid's triangles within the container's bounds.

use luz_math::{Bounds3, Ray, Vec3};
use luz_scene::ParametricData;

use super::{HitSink, ShapeHit, Surface};
use crate::accel::{Accelerator, TraversalStats, TriRay, TriangleMesh};
use crate::Functions;

/// About how many grid cells the surface is sampled with.
const CELLS: f64 = 32768.0;

/// A parametric surface prepared for intersection.
pub struct ParametricGeometry {
    data: ParametricData,
    /// Grid cells along u and v.
    cells: [usize; 2],
    /// The grid triangles that reach the container's bounds.
    mesh: TriangleMesh,
    /// Per triangle: its cell (`(j * cells_u + i) * 2 + half`).
    cell_of: Vec<u32>,
    accel: Box<dyn Accelerator>,
    /// How far the grid's triangles may stray from the surface (the search
    /// for a hit starts this much before the interval).
    slack: f64,
    bounds: Bounds3,
    area: f64,
}

impl std::fmt::Debug for ParametricGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParametricGeometry")
            .field("cells", &self.cells)
            .field("triangles", &self.mesh.indices.len())
            .finish()
    }
}

impl ParametricGeometry {
    /// The surface of `data`; `None` when no part of its grid reaches the
    /// container (or the functions give no finite point).
    pub fn new(data: &ParametricData) -> Option<ParametricGeometry> {
        let s = |u: f64, v: f64| surface_point(data, u, v);
        let (lo, hi) = (data.uv_min, data.uv_max);
        let (du, dv) = (hi[0] - lo[0], hi[1] - lo[1]);
        if !(du > 0.0 && dv > 0.0 && du.is_finite() && dv.is_finite()) {
            return None;
        }
        // The surface's lengths along u and along v (the longest of a few
        // lines across), for cells about square on the surface.
        let length = |along_u: bool| {
            let mut best = 0.0f64;
            for k in 0..5 {
                let w = (k as f64 + 0.5) / 5.0;
                let mut len = 0.0;
                let mut prev = None;
                for i in 0..=64 {
                    let a = i as f64 / 64.0;
                    let p = if along_u {
                        s(lo[0] + a * du, lo[1] + w * dv)
                    } else {
                        s(lo[0] + w * du, lo[1] + a * dv)
                    };
                    if let (Some(q), true) = (prev, p.is_finite()) {
                        len += (p - q).length();
                    }
                    prev = p.is_finite().then_some(p);
                }
                best = best.max(len);
            }
            best
        };
        let (lu, lv) = (length(true).max(1e-9), length(false).max(1e-9));
        let nu = (CELLS * lu / lv).sqrt().round().clamp(4.0, 4096.0) as usize;
        let nv = (CELLS / nu as f64).round().clamp(4.0, 4096.0) as usize;
        let points: Vec<Vec3> = (0..=nv)
            .flat_map(|j| {
                (0..=nu).map(move |i| {
                    s(
                        lo[0] + du * i as f64 / nu as f64,
                        lo[1] + dv * j as f64 / nv as f64,
                    )
                })
            })
            .collect();
        let reach = data.container.bounds();
        let margin = (reach.max - reach.min).max_component() * 1e-3;
        let reach = Bounds3::new(
            reach.min - Vec3::splat(margin),
            reach.max + Vec3::splat(margin),
        );
        let at = |i: usize, j: usize| j * (nu + 1) + i;
        let mut indices = Vec::new();
        let mut cell_of = Vec::new();
        let mut bounds = Bounds3::EMPTY;
        let mut area = 0.0;
        let mut slack = 0.0f64;
        for j in 0..nv {
            for i in 0..nu {
                let c = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                for (half, tri) in [[c[0], c[1], c[2]], [c[0], c[2], c[3]]].iter().enumerate() {
                    let p = tri.map(|k| points[k]);
                    if !p.iter().all(|q| q.is_finite()) {
                        continue;
                    }
                    let b = Bounds3::EMPTY.include(p[0]).include(p[1]).include(p[2]);
                    if b.intersect(&reach).is_empty() {
                        continue;
                    }
                    bounds = bounds.union(&b);
                    area += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
                    indices.push(tri.map(|k| k as u32));
                    cell_of.push(((j * nu + i) * 2 + half) as u32);
                }
                // The chord's distance from the surface at the cell's centre.
                let mid = s(
                    lo[0] + du * (i as f64 + 0.5) / nu as f64,
                    lo[1] + dv * (j as f64 + 0.5) / nv as f64,
                );
                let flat = (points[c[0]] + points[c[2]]) * 0.5;
                let gap = (mid - flat).length();
                if gap.is_finite() {
                    slack = slack.max(gap);
                }
            }
        }
        if indices.is_empty() {
            return None;
        }
        let mesh = TriangleMesh {
            positions: points
                .iter()
                .map(|p| {
                    let p = if p.is_finite() { *p } else { Vec3::ZERO };
                    [p.x as f32, p.y as f32, p.z as f32]
                })
                .collect(),
            indices,
        };
        let accel = Box::new(crate::accel::bvh::TriangleBvh::build(&mesh));
        // The surface within the container, and what the grid's chords miss.
        let cb = data.container.bounds();
        let pad = Vec3::splat(2.0 * slack + margin);
        let bounds = Bounds3::new(
            (bounds.min - pad).max(cb.min),
            (bounds.max + pad).min(cb.max),
        );
        Some(ParametricGeometry {
            data: data.clone(),
            cells: [nu, nv],
            mesh,
            cell_of,
            accel,
            slack: 2.0 * slack + margin,
            bounds,
            area,
        })
    }

    /// `S(u, v)`.
    #[inline]
    fn point(&self, u: f64, v: f64) -> Vec3 {
        surface_point(&self.data, u, v)
    }

    /// The `(u, v)` of the point of triangle `tri` with barycentric weights
    /// `b1`, `b2` of its corners 1 and 2.
    fn grid_uv(&self, tri: u32, b1: f64, b2: f64) -> (f64, f64) {
        let c = self.cell_of[tri as usize];
        let (cell, half) = ((c / 2) as usize, c % 2);
        let [nu, nv] = self.cells;
        let (i, j) = ((cell % nu) as f64, (cell / nu) as f64);
        // Corners in cell units: (0,0), (1,0), (1,1) or (0,0), (1,1), (0,1).
        let (x, y) = if half == 0 {
            (b1 + b2, b2)
        } else {
            (b1, b1 + b2)
        };
        let (lo, hi) = (self.data.uv_min, self.data.uv_max);
        (
            lo[0] + (hi[0] - lo[0]) * (i + x) / nu as f64,
            lo[1] + (hi[1] - lo[1]) * (j + y) / nv as f64,
        )
    }

    /// Newton's method on `S(u, v) - (o + t d) = 0` from `(u, v, t)`: the
    /// point of the surface on the ray near it, if it converges there.
    fn refine(&self, ray: &Ray, mut u: f64, mut v: f64, mut t: f64) -> Option<(f64, f64, f64)> {
        let (lo, hi) = (self.data.uv_min, self.data.uv_max);
        let (hu, hv) = ((hi[0] - lo[0]) * 1e-7, (hi[1] - lo[1]) * 1e-7);
        let scale = (self.bounds.max - self.bounds.min)
            .max_component()
            .max(1e-9);
        let d = ray.direction;
        for _ in 0..12 {
            let s = self.point(u, v);
            let f = s - ray.at(t);
            if !f.is_finite() {
                return None;
            }
            if f.length() < scale * 1e-10 {
                break;
            }
            let su = (self.point(u + hu, v) - s) / hu;
            let sv = (self.point(u, v + hv) - s) / hv;
            // Solve [su sv -d] (δu, δv, δt) = -f by Cramer's rule.
            let m = -d;
            let det = su.dot(sv.cross(m));
            if det.abs() < 1e-300 || !det.is_finite() {
                return None;
            }
            let r = -f;
            let du = r.dot(sv.cross(m)) / det;
            let dv = su.dot(r.cross(m)) / det;
            let dt = su.dot(sv.cross(r)) / det;
            u += du;
            v += dv;
            t += dt;
        }
        let off = (self.point(u, v) - ray.at(t)).length();
        let inside_uv = u >= lo[0] - hu && u <= hi[0] + hu && v >= lo[1] - hv && v <= hi[1] + hv;
        (off < scale * 1e-7 && inside_uv).then_some((
            u.clamp(lo[0], hi[0]),
            v.clamp(lo[1], hi[1]),
            t,
        ))
    }

    /// The nearest point of the surface along `ray` in `(t_min, t_max)` and
    /// inside the container.
    fn nearest(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let (c0, c1, _, _) = super::isosurface::container_span(&self.data.container, ray)?;
        let (lo, hi) = (t_min.max(c0), t_max.min(c1));
        if lo >= hi {
            return None;
        }
        let dl = ray.direction.length();
        let slack = self.slack / dl.max(1e-300);
        let o = ray.origin;
        let d = ray.direction;
        let mut from = lo - slack;
        let mut stats = TraversalStats::default();
        for _ in 0..64 {
            let r = TriRay {
                origin: [o.x as f32, o.y as f32, o.z as f32],
                direction: [d.x as f32, d.y as f32, d.z as f32],
                t_min: from as f32,
                t_max: (hi + slack) as f32,
            };
            let h = self.accel.intersect(&self.mesh, &r, &mut stats)?;
            let (u0, v0) = self.grid_uv(h.triangle, f64::from(h.u), f64::from(h.v));
            let th = f64::from(h.t);
            let found = match self.refine(ray, u0, v0, th) {
                Some(x) => Some(x),
                // Not converged: the grid's own hit, where it is in range.
                None => Some((u0, v0, th)),
            };
            if let Some((u, v, t)) = found {
                if t > lo && t < hi {
                    return Some(ShapeHit {
                        t,
                        index: h.triangle,
                        uv: (u, v),
                    });
                }
            }
            // Past this triangle (a little, so that the next one is new).
            let next = th + (th.abs() * 1e-6).max(1e-9);
            if next >= hi + slack {
                return None;
            }
            from = next;
        }
        None
    }

    /// POV-Ray's `uv_mapping` coordinates: `(u, v)` themselves.
    pub(super) fn pov_uv(&self, hit: &ShapeHit) -> (f64, f64) {
        hit.uv
    }
}

/// `S(u, v)` of `data`'s functions.
#[inline]
fn surface_point(data: &ParametricData, u: f64, v: f64) -> Vec3 {
    let args = [u, v, 0.0];
    Vec3::new(
        data.functions[0].eval(&args, &Functions),
        data.functions[1].eval(&args, &Functions),
        data.functions[2].eval(&args, &Functions),
    )
}

impl Surface for ParametricGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        // POV-Ray reports one hit (the nearest) per ray.
        if let Some(h) = self.nearest(ray, t_min, t_max) {
            hits.push(h);
        }
    }

    fn inside(&self, _p: Vec3) -> bool {
        false
    }

    fn normal(&self, _p: Vec3, hit: &ShapeHit) -> Vec3 {
        let (u, v) = hit.uv;
        let a = self.data.accuracy;
        let s = self.point(u, v);
        let n = (self.point(u + a, v) - s).cross(self.point(u, v + a) - s);
        if n.length_squared() > 0.0 && n.is_finite() {
            return n.normalize();
        }
        // A degenerate point (a pole): the grid triangle's normal.
        let [a, b, c] = self
            .mesh
            .corners(hit.index as usize)
            .map(|p| Vec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])));
        (b - a).cross(c - a).normalize()
    }

    fn area(&self) -> Option<f64> {
        Some(self.area)
    }

    fn uv(&self, _p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let (lo, hi) = (self.data.uv_min, self.data.uv_max);
        (
            (hit.uv.0 - lo[0]) / (hi[0] - lo[0]),
            (hit.uv.1 - lo[1]) / (hi[1] - lo[1]),
        )
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        (0..self.mesh.indices.len())
            .map(|i| {
                self.mesh
                    .corners(i)
                    .map(|p| Vec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
            })
            .collect()
    }
}
