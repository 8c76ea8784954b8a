//! POV-Ray's `height_field`: a grid of heights over the unit square, two
//! triangles a cell (the lower one on the cell's corners (x, z), (x+1, z),
//! (x, z+1), the upper one on (x+1, z+1), (x, z+1), (x+1, z)), in POV-Ray's
//! grid units inside (x and z one a cell, y the 16-bit height; the shape's
//! object space is that grid scaled into the unit square, y by 1/65536).
//!
//! Rays are clipped to the box from the water level (or the lowest point) to
//! the highest point, so the surface under the water is cut away, as in
//! POV-Ray. The triangles are found by the triangle accelerator (`f32`) and
//! each hit's distance recomputed in `f64` from its triangle's plane. The
//! normal is the triangle's (POV-Ray's), or with `smooth` the bilinear blend
//! of the four corner normals of the cell (each the sum of the four triangles
//! around the grid point, stored as POV-Ray stores them, in 16-bit steps).
//! The inside is below the surface within the box, as POV-Ray has it. The uv
//! is (x, z) over the unit square; area and sampling are not provided;
//! tessellation gives the triangles.

use luz_math::{Bounds3, Ray, Vec3};
use luz_scene::HeightFieldData;

use super::{HitSink, ShapeHit, Surface};
use crate::accel::{Accelerator, TraversalStats, TriRay, TriangleMesh};

/// A height field prepared for intersection.
pub struct HeightFieldGeometry {
    /// Cells along x and z.
    nx: usize,
    nz: usize,
    /// Grid-point heights, row by row (`(nx + 1) * (nz + 1)`).
    heights: Vec<f64>,
    /// The box's bottom and top in height units.
    bottom: f64,
    top: f64,
    /// The cut-off below which heights are raised for the inside test.
    water: f64,
    /// With `smooth`: each grid point's normal in POV-Ray's 16-bit steps.
    normals: Option<Vec<[i16; 3]>>,
    tri_mesh: TriangleMesh,
    accel: Box<dyn Accelerator>,
}

impl std::fmt::Debug for HeightFieldGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeightFieldGeometry")
            .field("cells", &(self.nx, self.nz))
            .field("smooth", &self.normals.is_some())
            .finish()
    }
}

impl HeightFieldGeometry {
    /// The height field of `d`; `None` for fewer than 2 × 2 points.
    pub fn new(d: &HeightFieldData) -> Option<HeightFieldGeometry> {
        if d.columns < 2 || d.rows < 2 || d.heights.len() != d.columns * d.rows {
            return None;
        }
        let (nx, nz) = (d.columns - 1, d.rows - 1);
        let heights: Vec<f64> = d.heights.iter().map(|&h| f64::from(h)).collect();
        let (lo, hi) = d.height_range();
        let water = f64::from(lo).max(65536.0 * d.water_level) - 0.001;
        let top = f64::from(hi) + 0.001;
        let at = |x: usize, z: usize| heights[z * d.columns + x];
        let mut positions = Vec::with_capacity(d.columns * d.rows);
        for z in 0..d.rows {
            for x in 0..d.columns {
                positions.push([x as f32, at(x, z) as f32, z as f32]);
            }
        }
        let v = |x: usize, z: usize| (z * d.columns + x) as u32;
        let mut indices = Vec::with_capacity(2 * nx * nz);
        for z in 0..nz {
            for x in 0..nx {
                indices.push([v(x, z), v(x + 1, z), v(x, z + 1)]);
                indices.push([v(x + 1, z + 1), v(x, z + 1), v(x + 1, z)]);
            }
        }
        let tri_mesh = TriangleMesh { positions, indices };
        let accel: Box<dyn Accelerator> =
            Box::new(crate::accel::bvh::TriangleBvh::build(&tri_mesh));
        let normals = d.smooth.then(|| smooth_normals(&heights, nx, nz));
        Some(HeightFieldGeometry {
            nx,
            nz,
            heights,
            bottom: water,
            top,
            water,
            normals,
            tri_mesh,
            accel,
        })
    }

    /// Grid from object space, per axis.
    fn scale(&self) -> Vec3 {
        Vec3::new(self.nx as f64, 65536.0, self.nz as f64)
    }

    #[inline]
    fn h(&self, x: usize, z: usize) -> f64 {
        self.heights[z * (self.nx + 1) + x]
    }

    /// A triangle's corner, point on its plane and (unnormalised) normal in
    /// grid units: POV-Ray's forms.
    fn plane(&self, index: u32) -> (Vec3, Vec3) {
        let cell = index as usize / 2;
        let (x, z) = (cell % self.nx, cell / self.nx);
        if index.is_multiple_of(2) {
            let (y1, y2, y3) = (self.h(x, z), self.h(x + 1, z), self.h(x, z + 1));
            (
                Vec3::new(x as f64, y1, z as f64),
                Vec3::new(y1 - y2, 1.0, y1 - y3),
            )
        } else {
            let (y1, y2, y3) = (self.h(x + 1, z + 1), self.h(x, z + 1), self.h(x + 1, z));
            (
                Vec3::new(x as f64 + 1.0, y1, z as f64 + 1.0),
                Vec3::new(y2 - y1, 1.0, y3 - y1),
            )
        }
    }

    /// The box along the grid-space ray `o + t d`.
    fn box_span(&self, o: Vec3, d: Vec3) -> Option<(f64, f64)> {
        let lo = Vec3::new(0.0, self.bottom, 0.0);
        let hi = Vec3::new(self.nx as f64, self.top, self.nz as f64);
        super::box_shape::slab_span(&Ray::new(o, d), lo, hi).map(|s| (s.0, s.1))
    }

    /// Each hit in `(t_min, t_max)` (nearest first), to `hits`; only the
    /// nearest when `first`.
    fn hits(&self, ray: &Ray, t_min: f64, t_max: f64, first: bool, hits: &mut impl HitSink) {
        let s = self.scale();
        let (o, d) = (ray.origin.mul_elem(s), ray.direction.mul_elem(s));
        let Some((d1, d2)) = self.box_span(o, d) else {
            return;
        };
        let lo = d1.max(1e-6).max(t_min);
        let hi = d2.min(t_max);
        if lo >= hi {
            return;
        }
        let mut from = lo;
        let mut st = TraversalStats::default();
        for _ in 0..4096 {
            let r = TriRay {
                origin: [o.x as f32, o.y as f32, o.z as f32],
                direction: [d.x as f32, d.y as f32, d.z as f32],
                t_min: from as f32,
                t_max: hi as f32,
            };
            let Some(h) = self.accel.intersect(&self.tri_mesh, &r, &mut st) else {
                break;
            };
            // The distance again in f64, from the triangle's plane.
            let (p, n) = self.plane(h.triangle);
            let dot = n.dot(d);
            let t = if dot.abs() > 1e-10 {
                n.dot(p - o) / dot
            } else {
                f64::from(h.t)
            };
            from = f64::from(h.t).max(from);
            if t > lo && t < hi {
                hits.push(ShapeHit {
                    t,
                    index: h.triangle,
                    uv: (0.0, 0.0),
                });
                if first {
                    break;
                }
            }
        }
        crate::accel::count_work(st.nodes, st.triangles);
    }

    /// The nearest hit in `(t_min, t_max)`.
    pub fn nearest(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let mut n = super::Nearest::default();
        self.hits(ray, t_min, t_max, true, &mut n);
        n.0
    }
}

/// POV-Ray's smoothed normals: at each grid point the sum of the unit normals
/// of the four triangles fanned around it (turned up), normalised and stored
/// as 16-bit integers of 32767 steps.
fn smooth_normals(heights: &[f64], nx: usize, nz: usize) -> Vec<[i16; 3]> {
    let cols = nx + 1;
    let at = |x: i64, z: i64| -> Option<Vec3> {
        if x < 0 || z < 0 || x as usize > nx || z as usize > nz {
            return None;
        }
        Some(Vec3::new(
            x as f64,
            heights[z as usize * cols + x as usize],
            z as f64,
        ))
    };
    let unit = |v: Vec3| {
        let l = v.length();
        if l.abs() > 1e-10 {
            v / l
        } else {
            Vec3::Y
        }
    };
    let mut out = Vec::with_capacity(cols * (nz + 1));
    for z in 0..=nz as i64 {
        for x in 0..=nx as i64 {
            let mut n = Vec3::ZERO;
            for (a, b) in [
                ((x + 1, z), (x, z + 1)),
                ((x, z + 1), (x - 1, z)),
                ((x - 1, z), (x, z - 1)),
                ((x, z - 1), (x + 1, z)),
            ] {
                if let (Some(v0), Some(v1), Some(v2)) = (at(x, z), at(a.0, a.1), at(b.0, b.1)) {
                    let mut t = unit((v2 - v0).cross(v1 - v0));
                    if t.y < 0.0 {
                        t = -t;
                    }
                    n += t;
                }
            }
            let n = unit(n);
            out.push([
                (32767.0 * n.x) as i16,
                (32767.0 * n.y) as i16,
                (32767.0 * n.z) as i16,
            ]);
        }
    }
    out
}

impl Surface for HeightFieldGeometry {
    fn bounds(&self) -> Bounds3 {
        Bounds3::new(
            Vec3::new(0.0, self.bottom / 65536.0, 0.0),
            Vec3::new(1.0, self.top / 65536.0, 1.0),
        )
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        self.hits(ray, t_min, t_max, false, hits);
    }

    fn inside(&self, p: Vec3) -> bool {
        let g = p.mul_elem(self.scale());
        if g.x < 0.0 || g.x >= self.nx as f64 || g.z < 0.0 || g.z >= self.nz as f64 {
            return false;
        }
        if g.y >= self.top {
            return false;
        }
        if g.y < self.water {
            return true;
        }
        let (px, pz) = (g.x as usize, g.z as usize);
        let (fx, fz) = (g.x - px as f64, g.z - pz as f64);
        let w = |v: f64| v.max(self.water);
        let (origin, n) = if fx + fz < 1.0 {
            let (y1, y2, y3) = (
                w(self.h(px, pz)),
                w(self.h(px + 1, pz)),
                w(self.h(px, pz + 1)),
            );
            (
                Vec3::new(px as f64, y1, pz as f64),
                Vec3::new(y1 - y2, 1.0, y1 - y3),
            )
        } else {
            let (cx, cz) = (g.x.ceil() as usize, g.z.ceil() as usize);
            let (y1, y2, y3) = (
                w(self.h(cx, cz)),
                w(self.h(cx - 1, cz)),
                w(self.h(cx, cz - 1)),
            );
            (
                Vec3::new(cx as f64, y1, cz as f64),
                Vec3::new(y2 - y1, 1.0, y3 - y1),
            )
        };
        g.dot(n) < origin.dot(n)
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        let s = self.scale();
        let Some(normals) = &self.normals else {
            return self.plane(hit.index).1.mul_elem(s);
        };
        let g = p.mul_elem(s);
        let px = (g.x.max(0.0) as usize).min(self.nx - 1);
        let pz = (g.z.max(0.0) as usize).min(self.nz - 1);
        let (fx, fz) = (g.x - px as f64, g.z - pz as f64);
        let corner = |x: usize, z: usize| {
            let n = normals[z * (self.nx + 1) + x];
            Vec3::new(f64::from(n[0]), f64::from(n[1]), f64::from(n[2]))
                .mul_elem(s)
                .normalize()
        };
        let (u, v) = (1.0 - fx, 1.0 - fz);
        (corner(px, pz) * u + corner(px + 1, pz) * fx) * v
            + (corner(px, pz + 1) * u + corner(px + 1, pz + 1) * fx) * fz
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        (p.x, p.z)
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        let s = self.scale();
        self.tri_mesh
            .indices
            .iter()
            .map(|t| {
                t.map(|i| {
                    let q = self.tri_mesh.positions[i as usize];
                    Vec3::new(f64::from(q[0]), self.heights[i as usize], f64::from(q[2]))
                        .div_elem(s)
                })
            })
            .collect()
    }
}
