//! POV-Ray's `mesh_camera`: each pixel's ray leaves a face of a mesh.
//!
//! The pixel picks a face (distribution 0, 1 and 2: by the pixel's index; 3:
//! the face whose uv triangle holds the pixel's uv); the ray starts at the
//! face's centroid (or, for 3, at the point of that uv), moved along the face
//! normal by the camera's `location` z, and goes along the normal (reversed
//! when the camera's `direction` z is negative), all through the mesh's
//! transform.

use std::sync::Arc;

use luz_math::{Transform, Vec3};

use crate::MeshData;

/// How a mesh camera gives pixels their faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaceDistribution {
    /// 0: pixel `i` (row by row) takes face `i` of every mesh; ray `k` of the
    /// pixel leaves mesh `k` and the pixel is the mean of its rays.
    PerMesh,
    /// 1: the meshes' faces in one list, pixel `i` takes face `i`.
    Summed,
    /// 2: the meshes side by side, each one as many columns of the image as the
    /// image's width over the meshes' count.
    SideBySide,
    /// 3: the face of the first mesh whose uv triangle holds the pixel's uv.
    Uv,
}

impl FaceDistribution {
    /// The distribution of POV-Ray's number (0 to 3).
    pub fn from_number(n: u32) -> Option<FaceDistribution> {
        Some(match n {
            0 => FaceDistribution::PerMesh,
            1 => FaceDistribution::Summed,
            2 => FaceDistribution::SideBySide,
            3 => FaceDistribution::Uv,
            _ => return None,
        })
    }
}

/// One mesh of a mesh camera.
#[derive(Clone, Debug)]
pub struct CameraMesh {
    /// The triangles, mesh space.
    pub data: Arc<MeshData>,
    /// world_from_mesh.
    pub transform: Transform,
    /// The faces in POV-Ray's order: the indices of `data`'s triangles that are not
    /// degenerate (POV-Ray drops those from a mesh); `None`: every triangle.
    pub faces: Option<Arc<[u32]>>,
}

impl CameraMesh {
    /// A camera mesh over `data`'s triangles that have an area.
    pub fn new(data: Arc<MeshData>, transform: Transform) -> CameraMesh {
        let flat = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|i| data.vertices.get(i as usize).copied());
            match (a, b, c) {
                (Some(a), Some(b), Some(c)) => (a - b).cross(c - b).length() == 0.0,
                _ => true,
            }
        };
        let faces = data.triangles.iter().any(flat).then(|| {
            (0..data.triangles.len() as u32)
                .filter(|&i| !flat(&data.triangles[i as usize]))
                .collect::<Vec<u32>>()
                .into()
        });
        CameraMesh {
            data,
            transform,
            faces,
        }
    }

    /// How many faces.
    pub fn face_count(&self) -> usize {
        match &self.faces {
            Some(f) => f.len(),
            None => self.data.triangles.len(),
        }
    }

    /// The corners of face `i` (mesh space).
    fn corners(&self, i: usize) -> [Vec3; 3] {
        let t = match &self.faces {
            Some(f) => self.data.triangles[f[i] as usize],
            None => self.data.triangles[i],
        };
        t.map(|k| self.data.vertices[k as usize])
    }

    /// The triangle index in `data` of face `i`.
    fn triangle(&self, i: usize) -> usize {
        match &self.faces {
            Some(f) => f[i] as usize,
            None => i,
        }
    }
}

/// POV-Ray's face normal: `(p3 - p1) × (p2 - p1)`, unit length (POV-Ray's
/// left-handed winding).
pub fn face_normal(p: [Vec3; 3]) -> Vec3 {
    let n = (p[2] - p[0]).cross(p[1] - p[0]);
    let l = n.length();
    if l > 0.0 {
        n / l
    } else {
        n
    }
}

/// `camera { mesh_camera { RAYS DISTRIBUTION [MAX_DISTANCE] MESH... [smooth] } }`.
#[derive(Clone, Debug)]
pub struct MeshCamera {
    /// Rays per pixel (at least 1; more than 1 only for distributions 0 and 1).
    pub rays_per_pixel: u32,
    /// How pixels find their faces.
    pub distribution: FaceDistribution,
    /// The farthest a camera ray sees (0: no limit).
    pub max_distance: f64,
    /// The meshes, in the order given.
    pub meshes: Vec<CameraMesh>,
    /// `smooth`: distribution 3's rays follow the interpolated vertex normals.
    pub smooth: bool,
    /// Distribution 3's index: POV-Ray's 10 × 10 uv cells, each with the faces
    /// (of the first mesh, in order) whose uv bounds reach it.
    uv_cells: Vec<Vec<u32>>,
}

impl MeshCamera {
    /// A mesh camera (its uv index built for distribution 3).
    pub fn new(
        rays_per_pixel: u32,
        distribution: FaceDistribution,
        max_distance: f64,
        meshes: Vec<CameraMesh>,
        smooth: bool,
    ) -> MeshCamera {
        let mut uv_cells = Vec::new();
        if distribution == FaceDistribution::Uv {
            if let Some(m) = meshes.first() {
                uv_cells = vec![Vec::new(); 100];
                for i in 0..m.face_count() {
                    let uv = face_uvs(m, i);
                    // POV-Ray's cells: the uv times 10, truncated, at most 9.
                    let cell = |x: f64| ((x * 10.0) as i64).min(9);
                    let (u0, u1) = span(uv.map(|p| cell(p[0])));
                    let (v0, v1) = span(uv.map(|p| cell(p[1])));
                    for v in v0.max(0)..=v1 {
                        for u in u0.max(0)..=u1 {
                            uv_cells[(v * 10 + u) as usize].push(i as u32);
                        }
                    }
                }
            }
        }
        MeshCamera {
            rays_per_pixel: rays_per_pixel.max(1),
            distribution,
            max_distance,
            meshes,
            smooth,
            uv_cells,
        }
    }

    /// How many of a pixel's rays can exist: `rays_per_pixel` for distribution 0;
    /// 1 for the others (POV-Ray's distribution 1 moves ray k past every face).
    pub fn traced_rays(&self) -> u32 {
        match self.distribution {
            FaceDistribution::PerMesh => self.rays_per_pixel,
            _ => 1,
        }
    }

    /// Camera ray `k` of the pixel sample at film position `at` = `(fx, fy)`
    /// (pixels, 0,0 the top left corner) of an image of `size` = `(w, h)`: its origin and unit
    /// direction, or `None` where POV-Ray casts no such ray. `offset` is the
    /// camera's `location` z (the distance the origin moves along the normal),
    /// `reverse` whether its `direction` z is negative.
    pub fn ray(
        &self,
        size: (u32, u32),
        at: (f64, f64),
        k: u32,
        offset: f64,
        reverse: bool,
    ) -> Option<(Vec3, Vec3)> {
        let ((w, h), (fx, fy)) = (size, at);
        // POV-Ray's pixel position as its mesh camera takes it: x from the pixel's
        // left edge plus a half, y from its top edge less a half, both kept in the image.
        let (wf, hf) = (f64::from(w), f64::from(h));
        let x = fx.clamp(0.0, (wf - 1.0).max(0.0));
        let y = (fy - 1.0).clamp(0.0, (hf - 1.0).max(0.0));
        let (col, row) = (x as u64, y as u64);
        let (mesh, origin, normal) = match self.distribution {
            FaceDistribution::PerMesh => {
                let m = self.meshes.get(k as usize)?;
                let i = face_in(m, row * u64::from(w) + col)?;
                let (o, n) = centroid_ray(m, i);
                (m, o, n)
            }
            FaceDistribution::Summed => {
                if k > 0 {
                    // POV-Ray moves ray k by k times the faces' count: past them all.
                    return None;
                }
                let mut i = row * u64::from(w) + col;
                let mut found = None;
                for m in &self.meshes {
                    let n = m.face_count() as u64;
                    if i < n {
                        found = Some((m, i as usize));
                        break;
                    }
                    i -= n;
                }
                let (m, i) = found?;
                let (o, n) = centroid_ray(m, i);
                (m, o, n)
            }
            FaceDistribution::SideBySide => {
                if k > 0 || self.meshes.is_empty() {
                    return None;
                }
                let n = self.meshes.len();
                let which = ((x / (wf / n as f64)) as usize).min(n - 1);
                let m = &self.meshes[which];
                // POV-Ray's index: the row times a mesh's columns plus the image's
                // column (not the mesh's own).
                let i = face_in(m, row * (u64::from(w) / n as u64) + col)?;
                let (o, nn) = centroid_ray(m, i);
                (m, o, nn)
            }
            FaceDistribution::Uv => {
                if k > 0 {
                    return None;
                }
                let m = self.meshes.first()?;
                let u = (x - 0.5) / wf;
                let v = 1.0 - (y + 0.5) / hf;
                let cell = |t: f64| ((t * 10.0).max(0.0) as usize).min(9);
                let (i, b) = self
                    .uv_cells
                    .get(cell(v) * 10 + cell(u))?
                    .iter()
                    .find_map(|&i| {
                        let b = uv_barycentric(face_uvs(m, i as usize), u, v)?;
                        Some((i as usize, b))
                    })?;
                let p = m.corners(i);
                let o = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
                let n = if self.smooth {
                    smooth_normal(m, i, b).unwrap_or_else(|| face_normal(p))
                } else {
                    face_normal(p)
                };
                (m, o, n)
            }
        };
        let origin = origin + normal * offset;
        let normal = if reverse { -normal } else { normal };
        let o = mesh.transform.point(origin);
        let d = mesh.transform.normal(normal);
        let l = d.length();
        (l > 0.0 && o.is_finite() && d.is_finite()).then(|| (o, d / l))
    }
}

fn span(v: [i64; 3]) -> (i64, i64) {
    (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
}

/// Face `i` of `m` if there is one.
fn face_in(m: &CameraMesh, i: u64) -> Option<usize> {
    (i < m.face_count() as u64).then_some(i as usize)
}

/// The centroid of face `i` and its normal.
fn centroid_ray(m: &CameraMesh, i: usize) -> (Vec3, Vec3) {
    let p = m.corners(i);
    ((p[0] + p[1] + p[2]) / 3.0, face_normal(p))
}

/// The uvs of face `i` (POV-Ray's are 0,0 for a triangle without `uv_vectors`).
fn face_uvs(m: &CameraMesh, i: usize) -> [[f64; 2]; 3] {
    let t = m.triangle(i);
    match m.data.uv_indices.get(t).copied().flatten() {
        Some(ix) => ix.map(|k| m.data.uvs.get(k as usize).copied().unwrap_or([0.0; 2])),
        None => [[0.0; 2]; 3],
    }
}

/// The barycentric coordinates of `(u, v)` in the uv triangle `t`, when it lies in it.
fn uv_barycentric(t: [[f64; 2]; 3], u: f64, v: f64) -> Option<[f64; 3]> {
    let [p1, p2, p3] = t;
    let scale = (p2[0] - p1[0]) * (p3[1] - p1[1]) - (p3[0] - p1[0]) * (p2[1] - p1[1]);
    if scale == 0.0 {
        return None;
    }
    let b1 = ((p2[0] - u) * (p3[1] - v) - (p3[0] - u) * (p2[1] - v)) / scale;
    let b2 = ((p3[0] - u) * (p1[1] - v) - (p1[0] - u) * (p3[1] - v)) / scale;
    let b3 = ((p1[0] - u) * (p2[1] - v) - (p2[0] - u) * (p1[1] - v)) / scale;
    (b1 >= 0.0 && b2 >= 0.0 && b3 >= 0.0).then_some([b1, b2, b3])
}

/// The vertex normals of face `i` interpolated at barycentric `b`; `None` for a
/// flat face (no normals, or three equal ones, as POV-Ray takes it).
fn smooth_normal(m: &CameraMesh, i: usize, b: [f64; 3]) -> Option<Vec3> {
    let t = m.triangle(i);
    let ix = m.data.normal_indices.get(t).copied().flatten()?;
    let n = ix.map(|k| {
        m.data
            .normals
            .get(k as usize)
            .copied()
            .unwrap_or(Vec3::ZERO)
    });
    let unit = |v: Vec3| {
        let l = v.length();
        if l > 0.0 {
            v / l
        } else {
            v
        }
    };
    let n = n.map(unit);
    let d1 = n[0] - n[1];
    let d2 = n[0] - n[2];
    if d1.dot(d1) <= 1e-10 && d2.dot(d2) <= 1e-10 {
        return None;
    }
    Some(n[0] * b[0] + n[1] * b[1] + n[2] * b[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles in the z = 0 plane, wound so that POV-Ray's normal is -z.
    fn square() -> Arc<MeshData> {
        Arc::new(MeshData {
            vertices: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(3.0, 0.0, 0.0),
                Vec3::new(0.0, 3.0, 0.0),
                Vec3::new(3.0, 3.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [1, 3, 2]],
            ..MeshData::default()
        })
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn distribution_0_shoots_from_centroids_along_the_normals() {
        let m = CameraMesh::new(square(), Transform::IDENTITY);
        let cam = MeshCamera::new(1, FaceDistribution::PerMesh, 0.0, vec![m], false);
        // (p3 - p1) × (p2 - p1) = (0,3,0) × (3,0,0) = (0,0,-9).
        let (o, d) = cam.ray((2, 1), (0.5, 0.5), 0, 0.0, false).unwrap();
        assert!(close(o, Vec3::new(1.0, 1.0, 0.0)), "{o:?}");
        assert!(close(d, Vec3::new(0.0, 0.0, -1.0)), "{d:?}");
        let (o, d) = cam.ray((2, 1), (1.5, 0.5), 0, 0.0, false).unwrap();
        assert!(close(o, Vec3::new(2.0, 2.0, 0.0)), "{o:?}");
        assert!(close(d, Vec3::new(0.0, 0.0, -1.0)), "{d:?}");
        // The location's z moves the origin along the normal; a negative direction
        // z turns the ray round (the move is still along the normal).
        let (o, d) = cam.ray((2, 1), (1.5, 0.5), 0, 0.5, true).unwrap();
        assert!(close(o, Vec3::new(2.0, 2.0, -0.5)), "{o:?}");
        assert!(close(d, Vec3::new(0.0, 0.0, 1.0)), "{d:?}");
        // A pixel past the faces casts no ray, and ray 1 needs a second mesh.
        assert!(cam.ray((3, 1), (2.5, 0.5), 0, 0.0, false).is_none());
        assert!(cam.ray((2, 1), (0.5, 0.5), 1, 0.0, false).is_none());
    }

    #[test]
    fn the_mesh_transform_moves_origin_and_turns_direction() {
        let t = Transform::translate(Vec3::new(0.0, 0.0, 5.0))
            .then(&Transform::scale(Vec3::new(2.0, 1.0, 1.0)).unwrap());
        let m = CameraMesh::new(square(), t);
        let cam = MeshCamera::new(1, FaceDistribution::Summed, 0.0, vec![m], false);
        let (o, d) = cam.ray((2, 1), (1.5, 0.5), 0, 0.0, false).unwrap();
        assert!(close(o, Vec3::new(4.0, 2.0, 5.0)), "{o:?}");
        assert!(close(d, Vec3::new(0.0, 0.0, -1.0)), "{d:?}");
        // Distribution 1 traces only the first ray of a pixel.
        assert!(cam.ray((2, 1), (1.5, 0.5), 1, 0.0, false).is_none());
    }

    #[test]
    fn pov_ray_rows_start_a_row_late() {
        // POV-Ray's mesh camera takes the pixel's y less one: rows 0 and 1 both
        // see the first row of faces.
        let m = CameraMesh::new(square(), Transform::IDENTITY);
        let cam = MeshCamera::new(1, FaceDistribution::PerMesh, 0.0, vec![m], false);
        let a = cam.ray((1, 2), (0.5, 0.5), 0, 0.0, false).unwrap();
        let b = cam.ray((1, 2), (0.5, 1.5), 0, 0.0, false).unwrap();
        assert!(close(a.0, b.0));
    }

    #[test]
    fn degenerate_triangles_are_no_faces() {
        let mut d = (*square()).clone();
        d.vertices.push(Vec3::new(9.0, 9.0, 0.0));
        d.triangles.insert(0, [4, 4, 4]);
        let m = CameraMesh::new(Arc::new(d), Transform::IDENTITY);
        assert_eq!(m.face_count(), 2);
        let cam = MeshCamera::new(1, FaceDistribution::PerMesh, 0.0, vec![m], false);
        let (o, _) = cam.ray((2, 1), (0.5, 0.5), 0, 0.0, false).unwrap();
        assert!(close(o, Vec3::new(1.0, 1.0, 0.0)), "{o:?}");
    }

    #[test]
    fn distribution_3_starts_at_the_pixel_uv_and_smooth_bends_the_ray() {
        let mut d = (*square()).clone();
        d.uvs = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
        d.uv_indices = vec![Some([0, 1, 2]), Some([1, 3, 2])];
        d.normals = vec![
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(0.0, 0.0, -1.0),
        ];
        d.normal_indices = vec![Some([0, 1, 2]), Some([1, 1, 1])];
        let d = Arc::new(d);
        let flat = MeshCamera::new(
            1,
            FaceDistribution::Uv,
            0.0,
            vec![CameraMesh::new(d.clone(), Transform::IDENTITY)],
            false,
        );
        // 10×10 pixels; pixel (2, 8): u = (2.5 - .5)/10, v = 1 - (7.5 + .5)/10.
        let (o, dir) = flat.ray((10, 10), (2.5, 8.5), 0, 0.0, false).unwrap();
        assert!(close(o, Vec3::new(0.6, 0.6, 0.0)), "{o:?}");
        assert!(close(dir, Vec3::new(0.0, 0.0, -1.0)));
        let smooth = MeshCamera::new(
            1,
            FaceDistribution::Uv,
            0.0,
            vec![CameraMesh::new(d, Transform::IDENTITY)],
            true,
        );
        let (_, dir) = smooth.ray((10, 10), (2.5, 8.5), 0, 0.0, false).unwrap();
        // Barycentric (0.6, 0.2, 0.2): 0.6 n1 + 0.2 n2 + 0.2 n3, n2 unit length.
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let want = Vec3::new(0.2 * s, 0.0, -0.8 - 0.2 * s).normalize();
        assert!(close(dir, want), "{dir:?} {want:?}");
        // The second face's three equal normals make it flat: the face normal.
        let (_, dir) = smooth.ray((10, 10), (8.5, 2.5), 0, 0.0, false).unwrap();
        assert!(close(dir, Vec3::new(0.0, 0.0, -1.0)), "{dir:?}");
    }
}
