//! The triangle mesh, POV-Ray's `mesh { triangle { ... } smooth_triangle { ...
//! } [inside_vector <v>] }` and `mesh2 { vertex_vectors, normal_vectors,
//! face_indices, normal_indices ... }` (and meshes read from OBJ or PLY files):
//! triangles traced in `f32` through their own accelerator (object space). A
//! mesh has an inside only when `inside_vector` is given; it is then decided by
//! counting crossings along that direction. Each hit's `index` is its triangle
//! and `uv` its barycentric coordinates.
//!
//! Its surface uv is the triangle's uv vectors (`uv_vectors`, OBJ `vt`)
//! interpolated, as the mesh gives them (not necessarily in [0,1]²), or the
//! barycentric coordinates for a triangle without them. It is tessellated by
//! splitting each triangle into four until its edges are short enough.

use luz_math::{Bounds3, Ray, Vec3};

use super::{subdivide, triangle_area, HitSink, ShapeHit, Surface};
use crate::accel::{Accelerator, TraversalStats, TriRay, TriangleMesh};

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
    /// Texture coordinates; empty when the mesh has none.
    pub uvs: Vec<[f64; 2]>,
    /// uv indices per triangle (into `uvs`); empty, or `None` for a triangle
    /// without them.
    pub uv_indices: Vec<Option<[u32; 3]>>,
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

impl Surface for MeshGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let m = self;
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

    fn inside(&self, p: Vec3) -> bool {
        let m = self;
        let Some(dir) = m.inside_vector else {
            return false;
        };
        let ray = Ray::new(p, dir);
        let mut hits: Vec<ShapeHit> = Vec::new();
        self.all_hits(&ray, 0.0, f64::INFINITY, &mut hits);
        hits.len() % 2 == 1
    }

    fn normal(&self, _p: Vec3, hit: &ShapeHit) -> Vec3 {
        MeshGeometry::normal(self, hit)
    }

    fn area(&self) -> Option<f64> {
        Some(self.flat_triangles()?.iter().map(triangle_area).sum())
    }

    fn flat_triangles(&self) -> Option<Vec<[Vec3; 3]>> {
        let m = self;
        Some(
            m.triangles
                .iter()
                .map(|t| t.map(|i| m.vertices[i as usize]))
                .collect(),
        )
    }

    fn uv(&self, _p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let (u, v) = hit.uv;
        match self.uv_indices.get(hit.index as usize) {
            Some(Some([a, b, c])) => {
                let [a, b, c] = [a, b, c].map(|&i| self.uvs[i as usize]);
                let w = 1.0 - u - v;
                (
                    a[0] * w + b[0] * u + c[0] * v,
                    a[1] * w + b[1] * u + c[1] * v,
                )
            }
            _ => (u, v),
        }
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        let mut out = Vec::new();
        for t in &self.triangles {
            subdivide(t.map(|i| self.vertices[i as usize]), size, &mut out);
        }
        out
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
