//! Ray-shape intersection in object space, following POV-Ray's contract: every
//! intersection along a ray (for CSG), an `inside` test, and the surface normal.
//!
//! Rays are not normalised, so `t` is the same in object and world space.

use std::sync::Arc;

use luz_math::{solve_quadratic, solve_quartic, Bounds3, Ray, Vec3};

use crate::accel::{Accelerator, TraversalStats, TriRay, TriangleMesh};

/// Relative tolerance for self-intersection on leaving a surface.
pub const EPSILON: f64 = 1e-6;

/// An intersection with a shape, in object space.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShapeHit {
    /// Ray parameter.
    pub t: f64,
    /// Shape-specific data: a face number for boxes and cones, a triangle index for meshes.
    pub index: u32,
    /// Barycentric coordinates for triangles.
    pub uv: (f64, f64),
}

/// A triangle mesh prepared for tracing, with its own accelerator (f32).
pub struct MeshGeometry {
    /// Positions.
    pub vertices: Vec<Vec3>,
    /// Vertex normals.
    pub normals: Vec<Vec3>,
    /// Vertex indices per triangle.
    pub triangles: Vec<[u32; 3]>,
    /// Normal indices per triangle (smooth triangles).
    pub normal_indices: Vec<Option<[u32; 3]>>,
    /// The triangles in `f32` for the accelerator.
    pub tri_mesh: TriangleMesh,
    /// The accelerator over them (`--accel`).
    pub accel: Box<dyn Accelerator>,
    /// Object-space bounds.
    pub bounds: Bounds3,
    /// Direction used to decide inside by counting crossings.
    pub inside_vector: Option<Vec3>,
}

impl std::fmt::Debug for MeshGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshGeometry")
            .field("triangles", &self.triangles.len())
            .field("accel", &self.accel.name())
            .finish()
    }
}

/// Polygon data in its plane's 2D frame.
#[derive(Debug, Clone)]
pub struct PolygonGeometry {
    /// Unit normal of the plane.
    pub normal: Vec3,
    /// Plane offset: `normal . p = d`.
    pub d: f64,
    /// In-plane axes.
    pub u: Vec3,
    /// Second in-plane axis.
    pub v: Vec3,
    /// Edges as 2D segments (all loops).
    pub edges: Vec<[(f64, f64); 2]>,
}

/// The shapes, in object space.
#[derive(Debug)]
pub enum Geometry {
    /// Sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f64,
    },
    /// Plane `n . p = d`.
    Plane {
        /// Unit normal.
        normal: Vec3,
        /// Offset.
        d: f64,
    },
    /// Axis-aligned box.
    Box {
        /// Lower corner.
        min: Vec3,
        /// Upper corner.
        max: Vec3,
    },
    /// Cone or cylinder.
    Cone {
        /// Base centre.
        base: Vec3,
        /// Unit axis.
        axis: Vec3,
        /// Axis length.
        length: f64,
        /// Radius at the base.
        base_radius: f64,
        /// Radius at the cap.
        cap_radius: f64,
        /// No caps.
        open: bool,
    },
    /// Disc.
    Disc {
        /// Centre.
        center: Vec3,
        /// Unit normal.
        normal: Vec3,
        /// Outer radius squared.
        radius2: f64,
        /// Hole radius squared.
        hole2: f64,
    },
    /// Torus about y.
    Torus {
        /// Major radius.
        major: f64,
        /// Minor radius.
        minor: f64,
    },
    /// Polygon.
    Polygon(Box<PolygonGeometry>),
    /// Mesh, shared by every instance of the same declared mesh.
    Mesh(Arc<MeshGeometry>),
}

/// Where intersections go: a list (for CSG) or a nearest-hit keeper.
pub trait HitSink {
    /// Record a hit.
    fn push(&mut self, hit: ShapeHit);
}

impl HitSink for Vec<ShapeHit> {
    #[inline]
    fn push(&mut self, hit: ShapeHit) {
        Vec::push(self, hit);
    }
}

/// Keeps only the nearest hit.
#[derive(Default)]
pub struct Nearest(pub Option<ShapeHit>);

impl HitSink for Nearest {
    #[inline]
    fn push(&mut self, hit: ShapeHit) {
        if self.0.is_none_or(|b| hit.t < b.t) {
            self.0 = Some(hit);
        }
    }
}

#[inline]
fn push_if(hits: &mut impl HitSink, t: f64, t_min: f64, t_max: f64, index: u32) {
    if t > t_min && t < t_max {
        hits.push(ShapeHit {
            t,
            index,
            uv: (0.0, 0.0),
        });
    }
}

impl Geometry {
    /// Object-space bounds (infinite for planes).
    pub fn bounds(&self) -> Bounds3 {
        match self {
            Geometry::Sphere { center, radius } => Bounds3::new(
                *center - Vec3::splat(*radius),
                *center + Vec3::splat(*radius),
            ),
            Geometry::Plane { .. } => Bounds3::INFINITE,
            Geometry::Box { min, max } => Bounds3::new(*min, *max),
            Geometry::Cone {
                base,
                axis,
                length,
                base_radius,
                cap_radius,
                ..
            } => {
                let cap = *base + *axis * *length;
                let ext = |r: f64| {
                    // Extent of a disc of radius r with normal `axis`.
                    Vec3::new(
                        r * (1.0 - axis.x * axis.x).max(0.0).sqrt(),
                        r * (1.0 - axis.y * axis.y).max(0.0).sqrt(),
                        r * (1.0 - axis.z * axis.z).max(0.0).sqrt(),
                    )
                };
                let (eb, ec) = (ext(base_radius.abs()), ext(cap_radius.abs()));
                Bounds3::new(*base - eb, *base + eb).union(&Bounds3::new(cap - ec, cap + ec))
            }
            Geometry::Disc {
                center, radius2, ..
            } => {
                let r = radius2.sqrt();
                Bounds3::new(*center - Vec3::splat(r), *center + Vec3::splat(r))
            }
            Geometry::Torus { major, minor } => {
                let r = major + minor;
                Bounds3::new(Vec3::new(-r, -minor, -r), Vec3::new(r, *minor, r))
            }
            Geometry::Polygon(p) => {
                let mut b = Bounds3::EMPTY;
                for e in &p.edges {
                    let q = p.u * e[0].0 + p.v * e[0].1 + p.normal * p.d;
                    b = b.include(q);
                }
                b
            }
            Geometry::Mesh(m) => m.bounds,
        }
    }

    /// Every intersection in `(t_min, t_max)`, appended to `hits` (unsorted).
    pub fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        match self {
            Geometry::Sphere { center, radius } => {
                let oc = ray.origin - *center;
                let a = ray.direction.length_squared();
                let b = 2.0 * oc.dot(ray.direction);
                let c = oc.length_squared() - radius * radius;
                if let Some((t0, t1)) = solve_quadratic(a, b, c) {
                    push_if(hits, t0, t_min, t_max, 0);
                    push_if(hits, t1, t_min, t_max, 0);
                }
            }
            Geometry::Plane { normal, d } => {
                let dn = normal.dot(ray.direction);
                if dn != 0.0 {
                    let t = (d - normal.dot(ray.origin)) / dn;
                    push_if(hits, t, t_min, t_max, 0);
                }
            }
            Geometry::Box { min, max } => {
                let inv = Vec3::ONE.div_elem(ray.direction);
                let mut t0 = f64::NEG_INFINITY;
                let mut t1 = f64::INFINITY;
                let mut f0 = 0u32;
                let mut f1 = 0u32;
                for a in 0..3 {
                    if ray.direction[a] == 0.0 {
                        if ray.origin[a] < min[a] || ray.origin[a] > max[a] {
                            return;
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
                if t0 > t1 {
                    return;
                }
                push_if(hits, t0, t_min, t_max, f0);
                push_if(hits, t1, t_min, t_max, f1);
            }
            Geometry::Cone {
                base,
                axis,
                length,
                base_radius,
                cap_radius,
                open,
            } => {
                let o = ray.origin - *base;
                let d = ray.direction;
                let k = (cap_radius - base_radius) / length;
                let oh = o.dot(*axis);
                let dh = d.dot(*axis);
                let op = o - *axis * oh;
                let dp = d - *axis * dh;
                let r0 = base_radius + k * oh;
                let a = dp.length_squared() - k * k * dh * dh;
                let b = 2.0 * (op.dot(dp) - k * r0 * dh);
                let c = op.length_squared() - r0 * r0;
                if let Some((t0, t1)) = solve_quadratic(a, b, c) {
                    for t in [t0, t1] {
                        let h = oh + t * dh;
                        if h >= 0.0 && h <= *length && base_radius + k * h >= 0.0 {
                            push_if(hits, t, t_min, t_max, 0);
                        }
                    }
                }
                if !open && dh != 0.0 {
                    for (face, h, r) in [(1u32, 0.0, *base_radius), (2u32, *length, *cap_radius)] {
                        let t = (h - oh) / dh;
                        let p = op + dp * t;
                        if p.length_squared() <= r * r {
                            push_if(hits, t, t_min, t_max, face);
                        }
                    }
                }
            }
            Geometry::Disc {
                center,
                normal,
                radius2,
                hole2,
            } => {
                let dn = normal.dot(ray.direction);
                if dn != 0.0 {
                    let t = normal.dot(*center - ray.origin) / dn;
                    let p = ray.at(t) - *center;
                    let r2 = p.length_squared();
                    if r2 <= *radius2 && r2 >= *hole2 {
                        push_if(hits, t, t_min, t_max, 0);
                    }
                }
            }
            Geometry::Torus { major, minor } => torus_hits(*major, *minor, ray, t_min, t_max, hits),
            Geometry::Polygon(p) => {
                let dn = p.normal.dot(ray.direction);
                if dn != 0.0 {
                    let t = (p.d - p.normal.dot(ray.origin)) / dn;
                    if t > t_min && t < t_max {
                        let q = ray.at(t);
                        if polygon_contains(p, q.dot(p.u), q.dot(p.v)) {
                            push_if(hits, t, t_min, t_max, 0);
                        }
                    }
                }
            }
            Geometry::Mesh(m) => {
                // Every hit: the nearest, then the nearest beyond it, and so on.
                let mut from = t_min;
                for _ in 0..4096 {
                    let Some(h) = m.nearest(ray, from, t_max) else {
                        break;
                    };
                    from = h.t;
                    hits.push(h);
                }
            }
        }
    }

    /// The nearest intersection in `(t_min, t_max)`.
    pub fn first_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        match self {
            Geometry::Mesh(m) => m.nearest(ray, t_min, t_max),
            _ => {
                let mut n = Nearest::default();
                self.all_hits(ray, t_min, t_max, &mut n);
                n.0
            }
        }
    }

    /// True when `p` (object space) is inside the shape.
    pub fn inside(&self, p: Vec3) -> bool {
        match self {
            Geometry::Sphere { center, radius } => (p - *center).length_squared() < radius * radius,
            Geometry::Plane { normal, d } => normal.dot(p) < *d,
            Geometry::Box { min, max } => {
                p.x > min.x
                    && p.x < max.x
                    && p.y > min.y
                    && p.y < max.y
                    && p.z > min.z
                    && p.z < max.z
            }
            Geometry::Cone {
                base,
                axis,
                length,
                base_radius,
                cap_radius,
                ..
            } => {
                let o = p - *base;
                let h = o.dot(*axis);
                if h <= 0.0 || h >= *length {
                    return false;
                }
                let r = base_radius + (cap_radius - base_radius) * h / length;
                (o - *axis * h).length_squared() < r * r
            }
            Geometry::Disc { center, normal, .. } => normal.dot(p - *center) < 0.0,
            Geometry::Torus { major, minor } => {
                let q = (p.x * p.x + p.z * p.z).sqrt() - major;
                q * q + p.y * p.y < minor * minor
            }
            Geometry::Polygon(_) => false,
            Geometry::Mesh(m) => {
                let Some(dir) = m.inside_vector else {
                    return false;
                };
                let ray = Ray::new(p, dir);
                let mut hits: Vec<ShapeHit> = Vec::new();
                self.all_hits(&ray, 0.0, f64::INFINITY, &mut hits);
                hits.len() % 2 == 1
            }
        }
    }

    /// Object-space normal (not normalised, pointing out) at `p` for `hit`.
    pub fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        match self {
            Geometry::Sphere { center, .. } => p - *center,
            Geometry::Plane { normal, .. } => *normal,
            Geometry::Box { .. } => {
                let a = (hit.index / 2) as usize;
                let mut n = Vec3::ZERO;
                n[a] = if hit.index.is_multiple_of(2) {
                    -1.0
                } else {
                    1.0
                };
                n
            }
            Geometry::Cone {
                base,
                axis,
                length,
                base_radius,
                cap_radius,
                ..
            } => match hit.index {
                1 => -*axis,
                2 => *axis,
                _ => {
                    let o = p - *base;
                    let h = o.dot(*axis);
                    let k = (cap_radius - base_radius) / length;
                    let radial = o - *axis * h;
                    let r = base_radius + k * h;
                    radial - *axis * (r * k)
                }
            },
            Geometry::Disc { normal, .. } => *normal,
            Geometry::Torus { major, .. } => {
                let rxz = (p.x * p.x + p.z * p.z).sqrt();
                if rxz == 0.0 {
                    return Vec3::Y;
                }
                let c = Vec3::new(p.x / rxz * major, 0.0, p.z / rxz * major);
                p - c
            }
            Geometry::Polygon(pg) => pg.normal,
            Geometry::Mesh(m) => m.normal(hit),
        }
    }
}

fn torus_hits(major: f64, minor: f64, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
    // Normalise the direction and start near the torus for accuracy.
    let len = ray.direction.length();
    if len == 0.0 {
        return;
    }
    let d = ray.direction / len;
    let bound = major + minor;
    // Distance along d to the bounding sphere.
    let b = ray.origin.dot(d);
    let c = ray.origin.length_squared() - bound * bound;
    let disc = b * b - c;
    if disc < 0.0 {
        return;
    }
    let shift = (-b - disc.sqrt()).max(0.0);
    let o = ray.origin + d * shift;
    let (r2, a2) = (major * major, minor * minor);
    let od = o.dot(d);
    let oo = o.length_squared();
    let k = oo - a2 - r2;
    // (t^2 + 2 od t + oo - a2 - r2)^2 = -4 r2 (... ) form:
    let c3 = 4.0 * od;
    let c2 = 2.0 * k + 4.0 * od * od + 4.0 * r2 * d.y * d.y;
    let c1 = 4.0 * k * od + 8.0 * r2 * o.y * d.y;
    let c0 = k * k - 4.0 * r2 * (a2 - o.y * o.y);
    let mut roots = [0.0; 4];
    let n = solve_quartic(c3, c2, c1, c0, &mut roots);
    for &s in roots.iter().take(n) {
        let t = (s + shift) / len;
        // Reject spurious roots.
        let p = ray.at(t);
        let q = (p.x * p.x + p.z * p.z).sqrt() - major;
        if (q * q + p.y * p.y - a2).abs() <= 1e-4 * (a2 + 1.0) {
            push_if(hits, t, t_min, t_max, 0);
        }
    }
}

/// Even-odd point-in-polygon test over all edges.
pub fn polygon_contains(p: &PolygonGeometry, x: f64, y: f64) -> bool {
    let mut inside = false;
    for e in &p.edges {
        let (x0, y0) = e[0];
        let (x1, y1) = e[1];
        if (y0 > y) != (y1 > y) {
            let xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0);
            if x < xc {
                inside = !inside;
            }
        }
    }
    inside
}

impl PolygonGeometry {
    /// Build from closed loops of 3D points lying in one plane; `None` when degenerate.
    pub fn new(loops: &[Vec<Vec3>]) -> Option<PolygonGeometry> {
        // Newell's method over the outer loop gives a robust normal.
        let mut n = Vec3::ZERO;
        for l in loops {
            for i in 0..l.len() {
                let a = l[i];
                let b = l[(i + 1) % l.len()];
                n.x += (a.y - b.y) * (a.z + b.z);
                n.y += (a.z - b.z) * (a.x + b.x);
                n.z += (a.x - b.x) * (a.y + b.y);
            }
            if n.length() > 1e-12 {
                break;
            }
        }
        if n.length() < 1e-12 {
            return None;
        }
        let n = n.normalize();
        let first = loops[0][0];
        let d = n.dot(first);
        let helper = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
        let u = n.cross(helper).normalize();
        let v = n.cross(u);
        let mut edges = Vec::new();
        for l in loops {
            for i in 0..l.len() {
                let a = l[i];
                let b = l[(i + 1) % l.len()];
                edges.push([(a.dot(u), a.dot(v)), (b.dot(u), b.dot(v))]);
            }
        }
        Some(PolygonGeometry {
            normal: n,
            d,
            u,
            v,
            edges,
        })
    }
}

impl MeshGeometry {
    /// The nearest triangle in `(t_min, t_max)`, found by the accelerator in `f32`.
    #[inline]
    pub fn nearest(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let r = TriRay {
            origin: [
                ray.origin.x as f32,
                ray.origin.y as f32,
                ray.origin.z as f32,
            ],
            direction: [
                ray.direction.x as f32,
                ray.direction.y as f32,
                ray.direction.z as f32,
            ],
            t_min: t_min as f32,
            t_max: t_max as f32,
        };
        let mut st = TraversalStats::default();
        let h = self.accel.intersect(&self.tri_mesh, &r, &mut st);
        crate::accel::count_work(st.nodes, st.triangles);
        let h = h?;
        Some(ShapeHit {
            t: h.t as f64,
            index: h.triangle,
            uv: (h.u as f64, h.v as f64),
        })
    }

    /// Normal at a hit: interpolated for smooth triangles, else the face normal.
    pub fn normal(&self, hit: &ShapeHit) -> Vec3 {
        let i = hit.index as usize;
        let [a, b, c] = self.triangles[i];
        let (u, v) = hit.uv;
        let face = (self.vertices[b as usize] - self.vertices[a as usize])
            .cross(self.vertices[c as usize] - self.vertices[a as usize]);
        if let Some(Some([na, nb, nc])) = self.normal_indices.get(i) {
            let n = self.normals[*na as usize] * (1.0 - u - v)
                + self.normals[*nb as usize] * u
                + self.normals[*nc as usize] * v;
            if n.length_squared() > 0.0 {
                // Keep the smooth normal on the face normal's side.
                return if n.dot(face) < 0.0 { -n } else { n };
            }
        }
        face
    }
}

/// Surface measures of the shapes: area, sampling a point by area, and flat
/// tessellation (the part of the shape contract that emitters, and later
/// radiosity patches, need). Object space.
impl Geometry {
    /// Surface area in object units²; `None` for unbounded planes.
    pub fn area(&self) -> Option<f64> {
        use std::f64::consts::PI;
        Some(match self {
            Geometry::Sphere { radius, .. } => 4.0 * PI * radius * radius,
            Geometry::Plane { .. } => return None,
            Geometry::Box { min, max } => {
                let d = *max - *min;
                2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
            }
            Geometry::Cone {
                length,
                base_radius,
                cap_radius,
                open,
                ..
            } => {
                let (r1, r2) = (base_radius.abs(), cap_radius.abs());
                let slant = (length * length + (r1 - r2) * (r1 - r2)).sqrt();
                let caps = if *open { 0.0 } else { PI * (r1 * r1 + r2 * r2) };
                PI * (r1 + r2) * slant + caps
            }
            Geometry::Disc { radius2, hole2, .. } => PI * (radius2 - hole2),
            Geometry::Torus { major, minor } => 4.0 * PI * PI * major * minor,
            Geometry::Polygon(_) | Geometry::Mesh(_) => {
                self.flat_triangles()?.iter().map(triangle_area).sum()
            }
        })
    }

    /// The shape as triangles when it is made of flat faces (polygons, boxes,
    /// meshes), exactly; `None` for curved shapes. The triangles keep the
    /// shape's orientation: for boxes their normal `(b - a) × (c - a)` points
    /// outwards, for polygons and meshes it follows the vertex order as given.
    pub fn flat_triangles(&self) -> Option<Vec<[Vec3; 3]>> {
        match self {
            Geometry::Polygon(p) => Some(polygon_triangles(p)),
            Geometry::Mesh(m) => Some(
                m.triangles
                    .iter()
                    .map(|t| t.map(|i| m.vertices[i as usize]))
                    .collect(),
            ),
            Geometry::Box { min, max } => {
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
            _ => None,
        }
    }

    /// A point uniformly distributed by area on a curved shape, with its unit
    /// outward normal, from `u` in [0,1)²; `None` for the flat shapes (sample
    /// their [`Geometry::flat_triangles`]) and for shapes without a sampler yet
    /// (cones, tori).
    pub fn sample_curved(&self, u: [f64; 2]) -> Option<(Vec3, Vec3)> {
        match self {
            Geometry::Sphere { center, radius } => {
                let n = crate::warp::uniform_sphere(u);
                Some((*center + n * *radius, n))
            }
            Geometry::Disc {
                center,
                normal,
                radius2,
                hole2,
            } => {
                // Uniform in the annulus: r² uniform between hole² and radius².
                let r = (hole2 + u[0] * (radius2 - hole2)).sqrt();
                let phi = 2.0 * std::f64::consts::PI * u[1];
                let (a, b) = crate::warp::orthonormal_basis(*normal);
                Some((*center + (a * phi.cos() + b * phi.sin()) * r, *normal))
            }
            _ => None,
        }
    }
}

/// Area of a triangle.
pub fn triangle_area(t: &[Vec3; 3]) -> f64 {
    0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length()
}

/// A polygon's region (even-odd rule over all its loops, so holes are left
/// out) as triangles: a trapezoidal decomposition between the distinct heights
/// of its vertices, in the polygon's plane frame. Each triangle is wound so
/// that its normal agrees with the polygon's (Newell's) normal.
pub fn polygon_triangles(p: &PolygonGeometry) -> Vec<[Vec3; 3]> {
    let mut ys: Vec<f64> = p.edges.iter().flat_map(|e| [e[0].1, e[1].1]).collect();
    ys.sort_by(|a, b| a.total_cmp(b));
    ys.dedup();
    let to3 = |x: f64, y: f64| p.u * x + p.v * y + p.normal * p.d;
    // The frame (u, v, normal) is right-handed: v = normal × u.
    let mut out = Vec::new();
    let mut xs: Vec<(f64, f64, f64)> = Vec::new();
    for w in ys.windows(2) {
        let (y0, y1) = (w[0], w[1]);
        let ym = 0.5 * (y0 + y1);
        xs.clear();
        for e in &p.edges {
            let ((ax, ay), (bx, by)) = (e[0], e[1]);
            if (ay > ym) == (by > ym) {
                continue;
            }
            let at = |y: f64| ax + (y - ay) * (bx - ax) / (by - ay);
            xs.push((at(ym), at(y0), at(y1)));
        }
        xs.sort_by(|a, b| a.0.total_cmp(&b.0));
        for pair in xs.chunks_exact(2) {
            let (l, r) = (pair[0], pair[1]);
            let (a, b, c, d) = (to3(l.1, y0), to3(r.1, y0), to3(r.2, y1), to3(l.2, y1));
            // Counter-clockwise in the (u, v) plane: the normal is `normal`.
            for t in [[a, b, c], [a, c, d]] {
                if triangle_area(&t) > 1e-300 {
                    out.push(t);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first(g: &Geometry, o: Vec3, d: Vec3) -> Option<f64> {
        g.first_hit(&Ray::new(o, d), 1e-9, f64::INFINITY)
            .map(|h| h.t)
    }

    #[test]
    fn sphere_hits_from_outside_and_inside() {
        let s = Geometry::Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        };
        assert!((first(&s, Vec3::new(0.0, 0.0, -5.0), Vec3::Z).unwrap() - 4.0).abs() < 1e-12);
        assert!((first(&s, Vec3::ZERO, Vec3::Z).unwrap() - 1.0).abs() < 1e-12);
        // Unnormalised direction: t scales.
        assert!((first(&s, Vec3::new(0.0, 0.0, -5.0), Vec3::Z * 2.0).unwrap() - 2.0).abs() < 1e-12);
        // Grazing: tangent ray touches at one point; a ray just outside misses.
        assert!(first(&s, Vec3::new(0.0, 1.0 + 1e-9, -5.0), Vec3::Z).is_none());
        assert!(first(&s, Vec3::new(0.0, 1.0 - 1e-6, -5.0), Vec3::Z).is_some());
        assert!(s.inside(Vec3::new(0.5, 0.0, 0.0)) && !s.inside(Vec3::new(1.5, 0.0, 0.0)));
    }

    #[test]
    fn box_faces_and_normals() {
        let b = Geometry::Box {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let r = Ray::new(Vec3::new(0.2, 0.3, -3.0), Vec3::Z);
        let h = b.first_hit(&r, 1e-9, f64::INFINITY).unwrap();
        assert!((h.t - 2.0).abs() < 1e-12);
        assert_eq!(b.normal(r.at(h.t), &h), Vec3::new(0.0, 0.0, -1.0));
        // From inside: exits through +z.
        let r = Ray::new(Vec3::ZERO, Vec3::Z);
        let h = b.first_hit(&r, 1e-9, f64::INFINITY).unwrap();
        assert!((h.t - 1.0).abs() < 1e-12);
        assert_eq!(b.normal(r.at(h.t), &h), Vec3::Z);
        // Ray along a face plane outside the slab misses.
        assert!(first(&b, Vec3::new(0.0, 2.0, -3.0), Vec3::Z).is_none());
    }

    #[test]
    fn cylinder_and_cone() {
        let c = Geometry::Cone {
            base: Vec3::ZERO,
            axis: Vec3::Y,
            length: 2.0,
            base_radius: 1.0,
            cap_radius: 1.0,
            open: false,
        };
        assert!((first(&c, Vec3::new(-3.0, 1.0, 0.0), Vec3::X).unwrap() - 2.0).abs() < 1e-12);
        // Cap from above.
        assert!((first(&c, Vec3::new(0.0, 5.0, 0.0), -Vec3::Y).unwrap() - 3.0).abs() < 1e-12);
        // Open: passes through the top into the inside wall... from above, hits nothing in the axis.
        let o = Geometry::Cone {
            base: Vec3::ZERO,
            axis: Vec3::Y,
            length: 2.0,
            base_radius: 1.0,
            cap_radius: 1.0,
            open: true,
        };
        assert!(first(&o, Vec3::new(0.0, 5.0, 0.0), -Vec3::Y).is_none());
        // A cone to a point: radius 0.5 at half height.
        let k = Geometry::Cone {
            base: Vec3::ZERO,
            axis: Vec3::Y,
            length: 2.0,
            base_radius: 1.0,
            cap_radius: 0.0,
            open: false,
        };
        assert!((first(&k, Vec3::new(-3.0, 1.0, 0.0), Vec3::X).unwrap() - 2.5).abs() < 1e-9);
        assert!(k.inside(Vec3::new(0.0, 1.0, 0.4)) && !k.inside(Vec3::new(0.0, 1.0, 0.6)));
    }

    #[test]
    fn torus_hits_both_tubes() {
        let t = Geometry::Torus {
            major: 2.0,
            minor: 0.5,
        };
        let mut hits: Vec<ShapeHit> = Vec::new();
        t.all_hits(
            &Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X),
            0.0,
            f64::INFINITY,
            &mut hits,
        );
        let mut ts: Vec<f64> = hits.iter().map(|h| h.t).collect();
        ts.sort_by(f64::total_cmp);
        assert_eq!(ts.len(), 4, "{ts:?}");
        for (got, want) in ts.iter().zip([2.5, 3.5, 6.5, 7.5]) {
            assert!((got - want).abs() < 1e-7, "{ts:?}");
        }
        // Through the hole along y: no hit.
        assert!(first(&t, Vec3::new(0.0, 5.0, 0.0), -Vec3::Y).is_none());
        assert!(t.inside(Vec3::new(2.0, 0.1, 0.0)) && !t.inside(Vec3::ZERO));
    }

    #[test]
    fn polygon_with_hole_even_odd() {
        // The notes' letter O: an outer square with a square hole.
        let outer = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 6.0, 0.0),
            Vec3::new(4.0, 6.0, 0.0),
            Vec3::new(4.0, 0.0, 0.0),
        ];
        let hole = vec![
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 5.0, 0.0),
            Vec3::new(3.0, 5.0, 0.0),
            Vec3::new(3.0, 1.0, 0.0),
        ];
        let g = Geometry::Polygon(Box::new(PolygonGeometry::new(&[outer, hole]).unwrap()));
        assert!(first(&g, Vec3::new(0.5, 3.0, -1.0), Vec3::Z).is_some());
        assert!(
            first(&g, Vec3::new(2.0, 3.0, -1.0), Vec3::Z).is_none(),
            "the hole"
        );
        assert!(first(&g, Vec3::new(5.0, 3.0, -1.0), Vec3::Z).is_none());
    }

    #[test]
    fn plane_and_disc() {
        let p = Geometry::Plane {
            normal: Vec3::Y,
            d: 1.0,
        };
        assert!((first(&p, Vec3::new(0.0, 3.0, 0.0), -Vec3::Y).unwrap() - 2.0).abs() < 1e-12);
        assert!(
            first(&p, Vec3::new(0.0, 3.0, 0.0), Vec3::X).is_none(),
            "parallel"
        );
        assert!(p.inside(Vec3::ZERO) && !p.inside(Vec3::new(0.0, 2.0, 0.0)));
        let d = Geometry::Disc {
            center: Vec3::ZERO,
            normal: Vec3::Y,
            radius2: 1.0,
            hole2: 0.25,
        };
        assert!(first(&d, Vec3::new(0.7, 1.0, 0.0), -Vec3::Y).is_some());
        assert!(
            first(&d, Vec3::new(0.2, 1.0, 0.0), -Vec3::Y).is_none(),
            "hole"
        );
        assert!(first(&d, Vec3::new(1.2, 1.0, 0.0), -Vec3::Y).is_none());
    }
}
