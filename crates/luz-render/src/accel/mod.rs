//! Acceleration structures over triangle meshes, in `f32` for the cache: a
//! BVH ([`bvh`]), a uniform grid walked by a 3D-DDA ([`grid`]) and a kd-tree
//! ([`kdtree`]), all behind [`Accelerator`], and the watertight ray-triangle
//! test they share (Woop, Benthin and Wald 2013, "Watertight Ray/Triangle
//! Intersection", JCGT 2(1)).
//!
//! Triangles are two-sided; a hit is the nearest with `t_min < t < t_max`.

pub mod bvh;
pub mod grid;
pub mod kdtree;
pub(crate) mod simd;

thread_local! {
    static COUNTERS: std::cell::Cell<(u64, u64)> = const { std::cell::Cell::new((0, 0)) };
}

/// Add traversal work (nodes, primitive tests) done by this thread, for `--stats` and
/// the cost view.
#[inline]
pub fn count_work(nodes: u64, primitives: u64) {
    COUNTERS.with(|c| {
        let (a, b) = c.get();
        c.set((a + nodes, b + primitives));
    });
}

/// The work counted on this thread since the last call, and reset.
pub fn take_work() -> (u64, u64) {
    COUNTERS.with(|c| c.replace((0, 0)))
}

/// The accelerators by name (`bvh`, `grid`, `kdtree`), built over `mesh`.
pub fn build(name: &str, mesh: &TriangleMesh) -> Option<Box<dyn Accelerator>> {
    Some(match name {
        "bvh" => Box::new(bvh::TriangleBvh::build(mesh)),
        "grid" => Box::new(grid::UniformGrid::build(mesh)),
        "kdtree" => Box::new(kdtree::KdTree::build(mesh)),
        "none" => Box::new(BruteForce),
        _ => return None,
    })
}

/// No acceleration: every triangle is tested (`--accel none`).
#[derive(Debug, Default, Clone, Copy)]
pub struct BruteForce;

impl Accelerator for BruteForce {
    fn intersect(
        &self,
        mesh: &TriangleMesh,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit> {
        stats.triangles += mesh.indices.len() as u64;
        brute_force(mesh, ray)
    }
    fn memory_bytes(&self) -> usize {
        0
    }
    fn name(&self) -> &'static str {
        "none"
    }
}

/// Triangle geometry: positions and vertex indices.
#[derive(Clone, Debug, Default)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Three vertex indices per triangle.
    pub indices: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// The three corners of triangle `i`.
    #[inline]
    pub fn corners(&self, i: usize) -> [[f32; 3]; 3] {
        let [a, b, c] = self.indices[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }
    /// Bounds of triangle `i` as (min, max).
    pub fn triangle_bounds(&self, i: usize) -> ([f32; 3], [f32; 3]) {
        let [p0, p1, p2] = self.corners(i);
        let mut lo = p0;
        let mut hi = p0;
        for p in [p1, p2] {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}

/// A ray for the accelerators: origin, direction (any length) and its interval.
#[derive(Clone, Copy, Debug)]
pub struct TriRay {
    /// Origin.
    pub origin: [f32; 3],
    /// Direction.
    pub direction: [f32; 3],
    /// Lower end of the interval (exclusive).
    pub t_min: f32,
    /// Upper end of the interval (exclusive).
    pub t_max: f32,
}

/// The nearest hit: distance, triangle, barycentrics of corners 1 and 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriHit {
    /// Ray parameter.
    pub t: f32,
    /// Triangle index.
    pub triangle: u32,
    /// Barycentric weight of corner 1.
    pub u: f32,
    /// Barycentric weight of corner 2.
    pub v: f32,
}

/// Counters of one traversal, for `--stats` and the cost view.
#[derive(Clone, Copy, Debug, Default)]
pub struct TraversalStats {
    /// Nodes (or voxels) visited.
    pub nodes: u64,
    /// Triangles tested.
    pub triangles: u64,
}

/// A structure that finds the nearest triangle along a ray.
pub trait Accelerator: Send + Sync {
    /// The nearest hit in `(ray.t_min, ray.t_max)`.
    fn intersect(
        &self,
        mesh: &TriangleMesh,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit>;
    /// True when any triangle lies in `(ray.t_min, ray.t_max)` (shadow rays).
    fn occluded(&self, mesh: &TriangleMesh, ray: &TriRay, stats: &mut TraversalStats) -> bool {
        self.intersect(mesh, ray, stats).is_some()
    }
    /// Bytes used by the structure (not counting the mesh).
    fn memory_bytes(&self) -> usize;
    /// Short name (`bvh`, `grid`, `kdtree`).
    fn name(&self) -> &'static str;
}

/// Precomputed per-ray data of the watertight triangle test.
#[derive(Clone, Copy, Debug)]
pub struct WatertightRay {
    pub(super) kx: usize,
    pub(super) ky: usize,
    pub(super) kz: usize,
    pub(super) sx: f32,
    pub(super) sy: f32,
    pub(super) sz: f32,
    pub(super) origin: [f32; 3],
}

impl WatertightRay {
    /// Set up for a ray direction.
    #[inline]
    pub fn new(origin: [f32; 3], d: [f32; 3]) -> WatertightRay {
        let ad = [d[0].abs(), d[1].abs(), d[2].abs()];
        let kz = if ad[0] > ad[1] {
            if ad[0] > ad[2] {
                0
            } else {
                2
            }
        } else if ad[1] > ad[2] {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let sz = 1.0 / d[kz];
        WatertightRay {
            kx,
            ky,
            kz,
            sx: d[kx] * sz,
            sy: d[ky] * sz,
            sz,
            origin,
        }
    }

    /// Intersect one triangle; `(t, u, v)` with `t_min < t < t_max`.
    #[inline]
    pub fn hit(&self, p: [[f32; 3]; 3], t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let o = self.origin;
        let a = [p[0][0] - o[0], p[0][1] - o[1], p[0][2] - o[2]];
        let b = [p[1][0] - o[0], p[1][1] - o[1], p[1][2] - o[2]];
        let c = [p[2][0] - o[0], p[2][1] - o[1], p[2][2] - o[2]];
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            // Edge cases in double precision, so that shared edges stay watertight.
            let (cxd, cyd, bxd, byd, axd, ayd) = (
                cx as f64, cy as f64, bx as f64, by as f64, ax as f64, ay as f64,
            );
            u = (cxd * byd - cyd * bxd) as f32;
            v = (axd * cyd - ayd * cxd) as f32;
            w = (bxd * ayd - byd * axd) as f32;
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let az = self.sz * a[kz];
        let bz = self.sz * b[kz];
        let cz = self.sz * c[kz];
        let t_scaled = u * az + v * bz + w * cz;
        let inv = 1.0 / det;
        let t = t_scaled * inv;
        if !(t > t_min && t < t_max) {
            return None;
        }
        // u, v, w weight corners 0, 1 and 2.
        Some((t, v * inv, w * inv))
    }
}

/// The nearest hit by testing every triangle (the reference for the tests).
pub fn brute_force(mesh: &TriangleMesh, ray: &TriRay) -> Option<TriHit> {
    let w = WatertightRay::new(ray.origin, ray.direction);
    let mut best: Option<TriHit> = None;
    for i in 0..mesh.indices.len() {
        let tmax = best.map_or(ray.t_max, |b| b.t);
        if let Some((t, u, v)) = w.hit(mesh.corners(i), ray.t_min, tmax) {
            best = Some(TriHit {
                t,
                triangle: i as u32,
                u,
                v,
            });
        }
    }
    best
}

#[cfg(test)]
pub(crate) mod test_support {
    use super::*;

    /// A deterministic pseudo-random generator for the tests.
    pub struct Rng(pub u64);
    impl Rng {
        pub fn next_f32(&mut self) -> f32 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 40) as f32) / (1u64 << 24) as f32
        }
    }

    /// A soup of `n` small random triangles in [-1, 1]^3, plus a closed box mesh.
    pub fn soup(n: usize, seed: u64) -> TriangleMesh {
        let mut r = Rng(seed);
        let mut m = TriangleMesh::default();
        for _ in 0..n {
            let c = [
                r.next_f32() * 2.0 - 1.0,
                r.next_f32() * 2.0 - 1.0,
                r.next_f32() * 2.0 - 1.0,
            ];
            let base = m.positions.len() as u32;
            for _ in 0..3 {
                m.positions.push([
                    c[0] + (r.next_f32() - 0.5) * 0.2,
                    c[1] + (r.next_f32() - 0.5) * 0.2,
                    c[2] + (r.next_f32() - 0.5) * 0.2,
                ]);
            }
            m.indices.push([base, base + 1, base + 2]);
        }
        m
    }

    /// Random rays: origins in [-1.5, 1.5]^3 (some inside the soup), unit directions.
    pub fn rays(n: usize, seed: u64) -> Vec<TriRay> {
        let mut r = Rng(seed);
        (0..n)
            .map(|_| {
                let o = [
                    r.next_f32() * 3.0 - 1.5,
                    r.next_f32() * 3.0 - 1.5,
                    r.next_f32() * 3.0 - 1.5,
                ];
                let mut d = [r.next_f32() - 0.5, r.next_f32() - 0.5, r.next_f32() - 0.5];
                let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-6);
                d = [d[0] / l, d[1] / l, d[2] / l];
                TriRay {
                    origin: o,
                    direction: d,
                    t_min: 0.0,
                    t_max: f32::INFINITY,
                }
            })
            .collect()
    }

    /// Every accelerator must agree with brute force exactly.
    pub fn check_against_brute_force(
        accel: &dyn Accelerator,
        mesh: &TriangleMesh,
        rays: &[TriRay],
    ) {
        let mut st = TraversalStats::default();
        for (i, ray) in rays.iter().enumerate() {
            let want = brute_force(mesh, ray);
            let got = accel.intersect(mesh, ray, &mut st);
            assert_eq!(
                got.map(|h| h.t),
                want.map(|h| h.t),
                "{} ray {i}: {ray:?}",
                accel.name()
            );
            assert_eq!(
                accel.occluded(mesh, ray, &mut st),
                want.is_some(),
                "{} occluded, ray {i}",
                accel.name()
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn watertight_on_shared_edges() {
        // Two triangles sharing the diagonal of the unit square in z = 0.
        let mesh = TriangleMesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            indices: vec![[0, 1, 2], [0, 2, 3]],
        };
        for i in 0..=4096 {
            let s = i as f32 / 4096.0;
            let ray = TriRay {
                origin: [s, s, -1.0],
                direction: [0.0003, -0.0002, 1.0],
                t_min: 0.0,
                t_max: f32::INFINITY,
            };
            let inside = (0.0..=1.0).contains(&(s + 0.0003)) && (0.0..=1.0).contains(&(s - 0.0002));
            if inside {
                assert!(brute_force(&mesh, &ray).is_some(), "leak at {s}");
            }
        }
    }
}
