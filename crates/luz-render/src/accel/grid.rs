//! A uniform grid over a triangle mesh, walked by Amanatides and Woo's 3D-DDA
//! ("A Fast Voxel Traversal Algorithm for Ray Tracing", Eurographics 1987).
//!
//! About λ·N cells (λ = [`DEFAULT_DENSITY`]), as close to cubes as the bounds
//! allow; each voxel lists the triangles that overlap it (Akenine-Möller's
//! separating-axis triangle–box test) in one flat CSR layout. A ray walks the
//! voxels from its entry into the grid (or from its origin's voxel), tests
//! their triangles once each (a small per-ray mailbox on the stack) and stops
//! as soon as the nearest hit lies within the voxel being left.
//!
//! Robustness: the grid is the mesh bounds grown by a margin `eps` (a relative
//! 1e-5 of the bounds' scale, see [`robust_margin`]) and a triangle is listed in
//! every voxel it comes within `eps` of. The rounding of the walk (voxel
//! boundaries, the entry point) and of the watertight test's `t` is far below
//! `eps`, so every triangle the ray can hit before leaving a voxel is listed in
//! a voxel already visited, and the answer is the one of [`super::brute_force`].
//! (Not guaranteed: rays that lie within about 1e-7 radians of a triangle's
//! plane, where the watertight test's `t` is itself noise, and origins very far
//! from the mesh compared to its size.)

use rayon::prelude::*;

use super::{Accelerator, TraversalStats, TriHit, TriRay, TriangleMesh, WatertightRay};

/// Cells per triangle used by [`UniformGrid::build`].
pub const DEFAULT_DENSITY: f32 = 3.0;
/// Most cells along one axis.
const MAX_RES: u32 = 512;

/// A uniform grid of voxels, each with the list of triangles overlapping it.
#[derive(Clone, Debug)]
pub struct UniformGrid {
    /// Grid bounds (the mesh bounds grown by `eps`).
    lo: [f32; 3],
    hi: [f32; 3],
    /// Cells per axis.
    res: [u32; 3],
    /// Cell size and its inverse per axis.
    cell: [f32; 3],
    inv_cell: [f32; 3],
    /// Triangles of voxel `v` are `items[offsets[v]..offsets[v + 1]]`;
    /// voxel `(x, y, z)` is `x + res[0] * (y + res[1] * z)`. Empty for a grid
    /// without triangles.
    offsets: Vec<u32>,
    items: Vec<u32>,
    /// One bit per voxel, set where its list is not empty: a walk through
    /// empty space reads this (small) array instead of `offsets`.
    occupied: Vec<u64>,
}

impl UniformGrid {
    /// Build with [`DEFAULT_DENSITY`] cells per triangle.
    pub fn build(mesh: &TriangleMesh) -> UniformGrid {
        UniformGrid::build_with_density(mesh, DEFAULT_DENSITY)
    }

    /// Build with about `lambda * N` cells for `N` triangles.
    pub fn build_with_density(mesh: &TriangleMesh, lambda: f32) -> UniformGrid {
        let n = mesh.indices.len();
        assert!(n < u32::MAX as usize, "too many triangles for a grid");
        let Some((mlo, mhi)) = mesh_bounds(mesh) else {
            return UniformGrid {
                lo: [0.0; 3],
                hi: [0.0; 3],
                res: [1; 3],
                cell: [1.0; 3],
                inv_cell: [1.0; 3],
                offsets: Vec::new(),
                items: Vec::new(),
                occupied: Vec::new(),
            };
        };
        let eps = robust_margin(mlo, mhi);
        let lo = mlo.map(|x| x - eps);
        let hi = mhi.map(|x| x + eps);
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let res = resolution(ext, n, lambda);
        let cell = [0, 1, 2].map(|a| ext[a] / res[a] as f32);
        let inv_cell = [0, 1, 2].map(|a| res[a] as f32 / ext[a]);
        let mut grid = UniformGrid {
            lo,
            hi,
            res,
            cell,
            inv_cell,
            offsets: Vec::new(),
            items: Vec::new(),
            occupied: Vec::new(),
        };

        // (voxel << 32 | triangle) for every overlap, sorted: the CSR lists
        // come out grouped by voxel with ascending triangle ids.
        let chunks: Vec<Vec<u64>> = (0..n)
            .into_par_iter()
            .with_min_len(1024)
            .fold(Vec::new, |mut acc, t| {
                grid.bin_triangle(mesh, t, eps, &mut acc);
                acc
            })
            .collect();
        let mut pairs = Vec::with_capacity(chunks.iter().map(Vec::len).sum());
        for c in chunks {
            pairs.extend_from_slice(&c);
        }
        assert!(
            pairs.len() < u32::MAX as usize,
            "too many voxel entries for a grid"
        );
        pairs.par_sort_unstable();

        let cells = res.iter().map(|&r| r as usize).product::<usize>();
        let mut offsets = vec![0u32; cells + 1];
        let mut occupied = vec![0u64; cells.div_ceil(64)];
        for p in &pairs {
            let v = (p >> 32) as usize;
            offsets[v + 1] += 1;
            occupied[v / 64] |= 1 << (v % 64);
        }
        for v in 0..cells {
            offsets[v + 1] += offsets[v];
        }
        grid.items = pairs.par_iter().map(|&p| p as u32).collect();
        grid.offsets = offsets;
        grid.occupied = occupied;
        grid
    }

    /// Cells per axis.
    pub fn resolution(&self) -> [u32; 3] {
        self.res
    }

    /// Voxel range overlapped by `[x0, x1]` on axis `a`.
    #[inline]
    fn cell_range(&self, a: usize, x0: f32, x1: f32) -> (u32, u32) {
        let max = self.res[a] as i64 - 1;
        let c =
            |x: f32| (((x - self.lo[a]) * self.inv_cell[a]).floor() as i64).clamp(0, max) as u32;
        (c(x0), c(x1))
    }

    /// Push `(voxel << 32 | t)` for every voxel triangle `t` comes within `eps` of.
    fn bin_triangle(&self, mesh: &TriangleMesh, t: usize, eps: f32, out: &mut Vec<u64>) {
        let (blo, bhi) = mesh.triangle_bounds(t);
        let (x0, x1) = self.cell_range(0, blo[0] - eps, bhi[0] + eps);
        let (y0, y1) = self.cell_range(1, blo[1] - eps, bhi[1] + eps);
        let (z0, z1) = self.cell_range(2, blo[2] - eps, bhi[2] + eps);
        let [rx, ry, _] = self.res.map(u64::from);
        let key = |x: u32, y: u32, z: u32| {
            ((x as u64 + rx * (y as u64 + ry * z as u64)) << 32) | t as u64
        };
        if x0 == x1 && y0 == y1 && z0 == z1 {
            out.push(key(x0, y0, z0));
            return;
        }
        let tri = mesh.corners(t).map(|p| p.map(f64::from));
        let cell = self.cell.map(f64::from);
        let half = cell.map(|c| 0.5 * c + eps as f64);
        for z in z0..=z1 {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let center = [
                        self.lo[0] as f64 + (x as f64 + 0.5) * cell[0],
                        self.lo[1] as f64 + (y as f64 + 0.5) * cell[1],
                        self.lo[2] as f64 + (z as f64 + 0.5) * cell[2],
                    ];
                    if tri_box_overlap(center, half, &tri) {
                        out.push(key(x, y, z));
                    }
                }
            }
        }
    }

    /// The 3D-DDA walk; with `ANY`, the first hit in range.
    #[inline(always)]
    fn traverse<const ANY: bool>(
        &self,
        mesh: &TriangleMesh,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit> {
        if self.items.is_empty() {
            return None;
        }
        let o = ray.origin;
        let d = ray.direction;
        let setup = RaySetup::new(ray)?;
        let (t0, t1) = setup.clip(o, self.lo, self.hi, ray.t_min, ray.t_max)?;

        // The voxel of the entry point (or the origin, for rays starting inside),
        // the step and the distance to the next voxel boundary on each axis.
        let mut cell = [0u32; 3];
        let mut step = [0i32; 3];
        let mut t_next = [f32::INFINITY; 3];
        for a in 0..3 {
            let p = if setup.moving[a] {
                o[a] + t0 * d[a]
            } else {
                o[a]
            };
            let c = self.cell_range(a, p, p).0;
            cell[a] = c;
            if setup.moving[a] {
                if d[a] > 0.0 {
                    step[a] = 1;
                    t_next[a] = (self.boundary(a, c + 1) - o[a]) * setup.inv[a];
                } else {
                    step[a] = -1;
                    t_next[a] = (self.boundary(a, c) - o[a]) * setup.inv[a];
                }
            }
        }
        let stride = [
            1i64,
            self.res[0] as i64,
            self.res[0] as i64 * self.res[1] as i64,
        ];
        let mut voxel = cell[0] as i64 + stride[1] * cell[1] as i64 + stride[2] * cell[2] as i64;

        let w = WatertightRay::new(o, d);
        let mut mailbox = Mailbox::new();
        let mut best: Option<TriHit> = None;
        loop {
            stats.nodes += 1;
            let v = voxel as usize;
            let (start, end) = if self.occupied[v / 64] & (1 << (v % 64)) != 0 {
                (self.offsets[v] as usize, self.offsets[v + 1] as usize)
            } else {
                (0, 0)
            };
            for &tri in &self.items[start..end] {
                if mailbox.seen(tri) {
                    continue;
                }
                stats.triangles += 1;
                let limit = best.map_or(ray.t_max, |b| b.t);
                if let Some((t, u, v)) = w.hit(mesh.corners(tri as usize), ray.t_min, limit) {
                    best = Some(TriHit {
                        t,
                        triangle: tri,
                        u,
                        v,
                    });
                    if ANY {
                        return best;
                    }
                }
            }
            // Leave the voxel across the nearest boundary.
            let a = if t_next[0] < t_next[1] {
                if t_next[0] < t_next[2] {
                    0
                } else {
                    2
                }
            } else if t_next[1] < t_next[2] {
                1
            } else {
                2
            };
            let t_exit = t_next[a];
            if let Some(b) = best {
                if b.t <= t_exit {
                    return best;
                }
            }
            if t_exit >= t1 || step[a] == 0 {
                return best;
            }
            let c = cell[a] as i64 + step[a] as i64;
            if c < 0 || c >= self.res[a] as i64 {
                return best;
            }
            cell[a] = c as u32;
            voxel += step[a] as i64 * stride[a];
            let k = if step[a] > 0 { cell[a] + 1 } else { cell[a] };
            t_next[a] = (self.boundary(a, k) - o[a]) * setup.inv[a];
        }
    }

    /// Position of voxel boundary `k` on axis `a`.
    #[inline(always)]
    fn boundary(&self, a: usize, k: u32) -> f32 {
        self.lo[a] + k as f32 * self.cell[a]
    }
}

impl Accelerator for UniformGrid {
    fn intersect(
        &self,
        mesh: &TriangleMesh,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit> {
        self.traverse::<false>(mesh, ray, stats)
    }

    fn occluded(&self, mesh: &TriangleMesh, ray: &TriRay, stats: &mut TraversalStats) -> bool {
        self.traverse::<true>(mesh, ray, stats).is_some()
    }

    fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + 4 * (self.offsets.len() + self.items.len())
            + 8 * self.occupied.len()
    }

    fn name(&self) -> &'static str {
        "grid"
    }
}

/// Cells per axis for `n` triangles in bounds of extent `ext`: the shared
/// heuristic [`cells_per_axis`] with at most `MAX_RES` cells per axis.
fn resolution(ext: [f32; 3], n: usize, lambda: f32) -> [u32; 3] {
    cells_per_axis(ext.map(f64::from), n, f64::from(lambda), MAX_RES as usize).map(|c| c as u32)
}

/// Cells per axis for `n` items in bounds of extent `ext`: about `lambda * n`
/// cells, cube-like, each axis in `[1, max_res]`. Axes too thin for one
/// cube-like cell get one cell and the density goes to the others. (Used by the
/// triangle grid here and the object grid of `object_accel`.)
pub(crate) fn cells_per_axis(ext: [f64; 3], n: usize, lambda: f64, max_res: usize) -> [usize; 3] {
    let target = (lambda.max(0.0) * n as f64).max(1.0);
    let mut active = [true; 3];
    let mut per_unit = 0.0;
    loop {
        let k = active.iter().filter(|&&x| x).count();
        if k == 0 {
            break;
        }
        let volume: f64 = (0..3).filter(|&a| active[a]).map(|a| ext[a]).product();
        per_unit = (target / volume).powf(1.0 / k as f64);
        let mut changed = false;
        for a in 0..3 {
            if active[a] && ext[a] * per_unit < 1.0 {
                active[a] = false;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    [0, 1, 2].map(|a| {
        if active[a] {
            ((ext[a] * per_unit).round() as usize).clamp(1, max_res)
        } else {
            1
        }
    })
}

/// Bounds of the triangles' corners (None without triangles).
pub(super) fn mesh_bounds(mesh: &TriangleMesh) -> Option<([f32; 3], [f32; 3])> {
    if mesh.indices.is_empty() {
        return None;
    }
    let b = (0..mesh.indices.len())
        .into_par_iter()
        .with_min_len(4096)
        .fold(
            || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            |(mut lo, mut hi), t| {
                let (a, b) = mesh.triangle_bounds(t);
                for k in 0..3 {
                    lo[k] = lo[k].min(a[k]);
                    hi[k] = hi[k].max(b[k]);
                }
                (lo, hi)
            },
        )
        .reduce(
            || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            |(a, b), (c, d)| {
                (
                    [0, 1, 2].map(|k| a[k].min(c[k])),
                    [0, 1, 2].map(|k| b[k].max(d[k])),
                )
            },
        );
    Some(b)
}

/// The margin by which the accelerators grow their bounds and the regions a
/// triangle is filed under: 1e-5 of the larger of the bounds' extent and their
/// distance from the origin (about 170 ulps of the coordinates), far more than
/// the rounding of a traversal or of the watertight test's `t`, far less than a
/// cell.
pub(super) fn robust_margin(lo: [f32; 3], hi: [f32; 3]) -> f32 {
    let mut scale = 0.0f32;
    for a in 0..3 {
        scale = scale.max(hi[a] - lo[a]).max(lo[a].abs()).max(hi[a].abs());
    }
    (scale * 1e-5).max(1e-30)
}

/// Per-ray data of the box walks: inverse direction, and which axes it moves along.
#[derive(Clone, Copy, Debug)]
pub(super) struct RaySetup {
    /// `1 / direction`.
    pub inv: [f32; 3],
    /// False where the direction component is 0 (or so small its inverse overflows).
    pub moving: [bool; 3],
}

impl RaySetup {
    /// None for rays that cannot hit anything (non-finite origin or direction,
    /// zero direction: `brute_force` finds nothing for them either).
    #[inline(always)]
    pub fn new(ray: &TriRay) -> Option<RaySetup> {
        let o = ray.origin;
        let d = ray.direction;
        if !(o.iter().all(|x| x.is_finite()) && d.iter().all(|x| x.is_finite())) {
            return None;
        }
        let inv = d.map(|x| 1.0 / x);
        let moving = inv.map(f32::is_finite);
        if moving == [false; 3] {
            return None;
        }
        Some(RaySetup { inv, moving })
    }

    /// The part of `(t_min, t_max)` of the ray from `o` inside the box
    /// `[lo, hi]` (slab test), if any.
    #[inline(always)]
    pub fn clip(
        &self,
        o: [f32; 3],
        lo: [f32; 3],
        hi: [f32; 3],
        t_min: f32,
        t_max: f32,
    ) -> Option<(f32, f32)> {
        let mut t0 = t_min;
        let mut t1 = t_max;
        for a in 0..3 {
            if self.moving[a] {
                // `o` and `inv` are finite: no NaN here.
                let ta = (lo[a] - o[a]) * self.inv[a];
                let tb = (hi[a] - o[a]) * self.inv[a];
                let (near, far) = if self.inv[a] >= 0.0 {
                    (ta, tb)
                } else {
                    (tb, ta)
                };
                if near > t0 {
                    t0 = near;
                }
                if far < t1 {
                    t1 = far;
                }
            } else if o[a] < lo[a] || o[a] > hi[a] {
                return None;
            }
        }
        if t0 <= t1 {
            Some((t0, t1))
        } else {
            None
        }
    }
}

/// A small direct-mapped cache of the triangles a ray has tested, so that a
/// triangle listed in several voxels (or leaves) is tested once. A collision
/// only costs a repeated test, which cannot change the answer: the search
/// interval only shrinks.
pub(super) struct Mailbox {
    slots: [u32; MAILBOX_SLOTS],
}

const MAILBOX_SLOTS: usize = 64;

impl Mailbox {
    /// Empty.
    #[inline(always)]
    pub fn new() -> Mailbox {
        Mailbox {
            slots: [u32::MAX; MAILBOX_SLOTS],
        }
    }

    /// True when `id` was tested already; otherwise remember it.
    #[inline(always)]
    pub fn seen(&mut self, id: u32) -> bool {
        let s = &mut self.slots[id as usize & (MAILBOX_SLOTS - 1)];
        if *s == id {
            true
        } else {
            *s = id;
            false
        }
    }
}

/// Akenine-Möller's triangle–box overlap test ("Fast 3D Triangle-Box Overlap
/// Testing", 2001) by separating axes: the box's normals, the triangle's normal
/// and the nine cross products of their edges. Conservative by the caller's
/// margin (it passes a grown box).
pub(super) fn tri_box_overlap(center: [f64; 3], half: [f64; 3], tri: &[[f64; 3]; 3]) -> bool {
    let v = tri.map(|p| [p[0] - center[0], p[1] - center[1], p[2] - center[2]]);
    // Box normals: the triangle's bounds against the box.
    for a in 0..3 {
        let mn = v[0][a].min(v[1][a]).min(v[2][a]);
        let mx = v[0][a].max(v[1][a]).max(v[2][a]);
        if mn > half[a] || mx < -half[a] {
            return false;
        }
    }
    let e = [sub(v[1], v[0]), sub(v[2], v[1]), sub(v[0], v[2])];
    // Edge cross products: axis = unit_a x edge.
    for edge in &e {
        for a in 0..3 {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            // unit_a x edge has component b = -edge[c], component c = edge[b].
            let axis_b = -edge[c];
            let axis_c = edge[b];
            let p = v.map(|q| axis_b * q[b] + axis_c * q[c]);
            let r = half[b] * axis_b.abs() + half[c] * axis_c.abs();
            let mn = p[0].min(p[1]).min(p[2]);
            let mx = p[0].max(p[1]).max(p[2]);
            if mn > r || mx < -r {
                return false;
            }
        }
    }
    // Triangle normal: the plane against the box.
    let n = cross(e[0], e[1]);
    let dist = n[0] * v[0][0] + n[1] * v[0][1] + n[2] * v[0][2];
    let r = half[0] * n[0].abs() + half[1] * n[1].abs() + half[2] * n[2].abs();
    dist.abs() <= r
}

#[inline(always)]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Meshes, rays and scenarios shared by the tests of the grid and the kd-tree.
#[cfg(test)]
pub(super) mod test_scenes {
    use std::collections::HashMap;
    use std::time::Instant;

    use super::super::test_support::{check_against_brute_force, rays, soup, Rng};
    use super::super::*;

    /// A builder under test.
    pub type Build<'a> = &'a dyn Fn(&TriangleMesh) -> Box<dyn Accelerator>;

    /// The surface of [-1, 1]^3 as an `n` x `n` lattice of quads per face, with
    /// shared vertices (so closed and watertight), optionally rotated.
    pub fn cube(n: i32, rotate: bool) -> TriangleMesh {
        let mut m = TriangleMesh::default();
        let mut ids: HashMap<[i32; 3], u32> = HashMap::new();
        let (s1, c1) = 0.7f64.sin_cos();
        let (s2, c2) = 0.3f64.sin_cos();
        let mut vertex = |p: [i32; 3], m: &mut TriangleMesh| -> u32 {
            *ids.entry(p).or_insert_with(|| {
                let q = p.map(|k| 2.0 * k as f64 / n as f64 - 1.0);
                let q = if rotate {
                    // About z, then about x.
                    let r = [c1 * q[0] - s1 * q[1], s1 * q[0] + c1 * q[1], q[2]];
                    [r[0], c2 * r[1] - s2 * r[2], s2 * r[1] + c2 * r[2]]
                } else {
                    q
                };
                m.positions.push(q.map(|x| x as f32));
                (m.positions.len() - 1) as u32
            })
        };
        for a in 0..3 {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            for side in [0, n] {
                for i in 0..n {
                    for j in 0..n {
                        let at = |di: i32, dj: i32| {
                            let mut p = [0; 3];
                            p[a] = side;
                            p[b] = i + di;
                            p[c] = j + dj;
                            p
                        };
                        let q = [at(0, 0), at(1, 0), at(1, 1), at(0, 1)].map(|p| vertex(p, &mut m));
                        m.indices.push([q[0], q[1], q[2]]);
                        m.indices.push([q[0], q[2], q[3]]);
                    }
                }
            }
        }
        m
    }

    /// A UV sphere of radius `r` about the origin: `slices` around, `stacks`
    /// from pole to pole, shared vertices (closed and watertight).
    pub fn uv_sphere(slices: u32, stacks: u32, r: f32) -> TriangleMesh {
        let mut m = TriangleMesh::default();
        m.positions.push([0.0, 0.0, r]);
        for i in 1..stacks {
            let th = std::f64::consts::PI * i as f64 / stacks as f64;
            for j in 0..slices {
                let ph = 2.0 * std::f64::consts::PI * j as f64 / slices as f64;
                let r = r as f64;
                m.positions.push([
                    (r * th.sin() * ph.cos()) as f32,
                    (r * th.sin() * ph.sin()) as f32,
                    (r * th.cos()) as f32,
                ]);
            }
        }
        m.positions.push([0.0, 0.0, -r]);
        let south = m.positions.len() as u32 - 1;
        let ring = |i: u32, j: u32| 1 + (i - 1) * slices + j % slices;
        for j in 0..slices {
            m.indices.push([0, ring(1, j), ring(1, j + 1)]);
            m.indices
                .push([south, ring(stacks - 1, j + 1), ring(stacks - 1, j)]);
        }
        for i in 1..stacks - 1 {
            for j in 0..slices {
                let (a, b, c, d) = (
                    ring(i, j),
                    ring(i, j + 1),
                    ring(i + 1, j + 1),
                    ring(i + 1, j),
                );
                m.indices.push([a, d, c]);
                m.indices.push([a, c, b]);
            }
        }
        m
    }

    fn normalize(d: [f32; 3]) -> [f32; 3] {
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        d.map(|x| x / l)
    }

    fn ray(origin: [f32; 3], direction: [f32; 3]) -> TriRay {
        TriRay {
            origin,
            direction,
            t_min: 0.0,
            t_max: f32::INFINITY,
        }
    }

    /// Directions along the axes and in the coordinate planes (components exactly 0).
    const AXIAL: [[f32; 3]; 12] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [0.6, 0.8, 0.0],
        [-0.6, 0.0, 0.8],
        [0.0, -0.8, -0.6],
        [0.0, 0.3, 0.7],
        [-0.5, -0.5, 0.0],
        [0.0, 0.0, -3.5],
    ];

    /// Rays along axes and coordinate planes from random origins in
    /// [-1.5, 1.5]^3; every other origin snapped to a multiple of 1/8 (on cell
    /// and lattice boundaries).
    pub fn axial_rays(n: usize, seed: u64) -> Vec<TriRay> {
        let mut r = Rng(seed);
        (0..n)
            .map(|i| {
                let mut o = [0.0f32; 3].map(|_| r.next_f32() * 3.0 - 1.5);
                if i % 2 == 0 {
                    o = o.map(|x| (x * 8.0).round() / 8.0);
                }
                ray(o, AXIAL[i % AXIAL.len()])
            })
            .collect()
    }

    /// Rays through points on the edges and corners of the mesh's triangles,
    /// from random directions, plus rays along edges.
    pub fn edge_rays(mesh: &TriangleMesh, n: usize, seed: u64) -> Vec<TriRay> {
        let mut r = Rng(seed);
        let m = mesh.indices.len();
        (0..n)
            .map(|i| {
                let t = ((r.next_f32() * m as f32) as usize).min(m - 1);
                let p = mesh.corners(t);
                let e = (i / 3) % 3;
                let (a, b) = (p[e], p[(e + 1) % 3]);
                let s = match i % 3 {
                    0 => 0.0,
                    1 => r.next_f32(),
                    _ => 0.5,
                };
                let q = [0, 1, 2].map(|k| a[k] + s * (b[k] - a[k]));
                let d = if i % 5 == 4 {
                    // Along the edge.
                    normalize([b[0] - a[0], b[1] - a[1], b[2] - a[2]])
                } else {
                    normalize([r.next_f32() - 0.5, r.next_f32() - 0.5, r.next_f32() - 0.5])
                };
                ray([0, 1, 2].map(|k| q[k] - 2.0 * d[k]), d)
            })
            .collect()
    }

    /// Random rays with random finite or infinite intervals, some starting
    /// behind their origin.
    pub fn interval_rays(n: usize, seed: u64) -> Vec<TriRay> {
        let mut r = Rng(seed ^ 0x5555);
        rays(n, seed)
            .into_iter()
            .enumerate()
            .map(|(i, mut ray)| {
                ray.t_min = match i % 4 {
                    0 => 0.0,
                    1 => r.next_f32() * 1.5,
                    2 => -r.next_f32(),
                    _ => f32::NEG_INFINITY,
                };
                ray.t_max = if i % 3 == 0 {
                    f32::INFINITY
                } else {
                    ray.t_min.max(0.0) + r.next_f32() * 2.0
                };
                ray
            })
            .collect()
    }

    /// Random rays from origins inside [-c, c]^3.
    fn inside_rays(n: usize, seed: u64, c: f32) -> Vec<TriRay> {
        let mut v = rays(n, seed);
        for r in &mut v {
            r.origin = r.origin.map(|x| x / 1.5 * c);
        }
        v
    }

    fn check(build: Build, mesh: &TriangleMesh, rays: &[TriRay]) {
        let accel = build(mesh);
        check_against_brute_force(accel.as_ref(), mesh, rays);
    }

    pub fn soup_random(build: Build) {
        let mesh = soup(4000, 1);
        check(build, &mesh, &rays(3000, 2));
        check(build, &mesh, &interval_rays(2000, 3));
    }

    pub fn soup_axial(build: Build) {
        let mesh = soup(3000, 4);
        check(build, &mesh, &axial_rays(3000, 5));
    }

    pub fn soup_edges(build: Build) {
        let mesh = soup(3000, 6);
        check(build, &mesh, &edge_rays(&mesh, 3000, 7));
    }

    /// Closed meshes: no ray from inside escapes.
    pub fn closed_from_inside(build: Build) {
        let meshes = [
            (cube(8, false), 0.95),
            (cube(6, true), 0.55),
            (uv_sphere(48, 24, 1.0), 0.55),
        ];
        for (mesh, c) in &meshes {
            let accel = build(mesh);
            let mut rays = inside_rays(2000, 8, *c);
            rays.extend(axial_rays(1200, 9).into_iter().map(|mut r| {
                r.origin = r.origin.map(|x| x / 1.5 * c);
                r
            }));
            check_against_brute_force(accel.as_ref(), mesh, &rays);
            let mut st = TraversalStats::default();
            for (i, r) in rays.iter().enumerate() {
                assert!(
                    accel.intersect(mesh, r, &mut st).is_some(),
                    "{} ray {i} escaped: {r:?}",
                    accel.name()
                );
            }
        }
    }

    /// Rays through the cube's lattice vertices and edges, along its edges and
    /// in its face planes.
    pub fn grazing(build: Build) {
        let n = 8;
        for mesh in [cube(n, false), cube(n, true)] {
            let mut rays = edge_rays(&mesh, 2000, 10);
            for i in -n..=n {
                for j in -n..=n {
                    let u = i as f32 / n as f32;
                    let v = j as f32 / n as f32;
                    // Through lattice vertices and edge midpoints, along an axis.
                    rays.push(ray([u, v, -3.0], [0.0, 0.0, 1.0]));
                    rays.push(ray([u + 0.5 / n as f32, v, 3.0], [0.0, 0.0, -1.0]));
                    // In the face planes (z = -1, y = 1), along and across edges.
                    rays.push(ray([-3.0, u, -1.0], [1.0, 0.0, 0.0]));
                    rays.push(ray([u, 1.0, -3.0], normalize([0.0, 0.0, 1.0])));
                    rays.push(ray([-3.0, u, -1.0], normalize([1.0, v, 0.0])));
                    // Through vertices, obliquely.
                    rays.push(ray([u - 2.0, v - 1.0, -3.0], normalize([2.0, 1.0, 2.0])));
                }
            }
            check(build, &mesh, &rays);
        }
    }

    pub fn empty_and_tiny(build: Build) {
        let empty = TriangleMesh::default();
        check(build, &empty, &rays(200, 11));
        let accel = build(&empty);
        assert!(accel.memory_bytes() > 0);

        // One triangle, in a coordinate plane (flat bounds) and tilted.
        for p in [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[0.1, -0.2, 0.3], [0.9, 0.4, -0.5], [-0.3, 0.8, 0.6]],
        ] {
            let mesh = TriangleMesh {
                positions: p.to_vec(),
                indices: vec![[0, 1, 2]],
            };
            let mut rays = rays(1000, 12);
            rays.extend(axial_rays(1000, 13));
            rays.extend(edge_rays(&mesh, 600, 14));
            // Aimed at the triangle.
            let mut r = Rng(15);
            for _ in 0..500 {
                let (u, v) = (r.next_f32(), r.next_f32());
                let (u, v) = if u + v > 1.0 {
                    (1.0 - u, 1.0 - v)
                } else {
                    (u, v)
                };
                let q =
                    [0, 1, 2].map(|k| p[0][k] + u * (p[1][k] - p[0][k]) + v * (p[2][k] - p[0][k]));
                let d = normalize([r.next_f32() - 0.5, r.next_f32() - 0.5, r.next_f32() - 0.5]);
                rays.push(ray([0, 1, 2].map(|k| q[k] - 1.5 * d[k]), d));
            }
            check(build, &mesh, &rays);
            let accel = build(&mesh);
            let hits = rays
                .iter()
                .filter(|r| {
                    accel
                        .intersect(&mesh, r, &mut TraversalStats::default())
                        .is_some()
                })
                .count();
            assert!(hits > 400, "{hits}");
        }
    }

    /// All triangles in one plane; degenerate and non-finite rays.
    pub fn flat_and_degenerate(build: Build) {
        let mut mesh = soup(2000, 16);
        for p in &mut mesh.positions {
            p[1] = 0.25;
        }
        let mut rays = rays(2000, 17);
        rays.extend(axial_rays(1000, 18));
        check(build, &mesh, &rays);
        let mesh = soup(500, 19);
        let accel = build(&mesh);
        let mut st = TraversalStats::default();
        for d in [[0.0, 0.0, 0.0], [f32::NAN, 0.0, 1.0], [1e-40, 0.0, -0.0]] {
            let r = ray([0.1, 0.2, 0.3], d);
            assert_eq!(accel.intersect(&mesh, &r, &mut st), None);
            assert_eq!(brute_force(&mesh, &r), None);
        }
    }

    /// Counters move, and a ray tests far fewer triangles than there are.
    pub fn stats(build: Build) {
        let mesh = soup(5000, 20);
        let accel = build(&mesh);
        let mut st = TraversalStats::default();
        let rays = rays(1000, 21);
        for r in &rays {
            accel.intersect(&mesh, r, &mut st);
        }
        assert!(st.nodes > 0);
        assert!(
            st.triangles > 0 && st.triangles < 200 * rays.len() as u64,
            "{st:?}"
        );
    }

    /// Many seeds of the scenarios above (run with --release -- --ignored).
    pub fn stress(build: Build) {
        for seed in 0..40u64 {
            let s = 1000 + 7 * seed;
            let mut meshes = vec![
                soup(5000 + 3000 * (seed as usize % 5), s),
                cube(4 + seed as i32 % 13, seed % 2 == 1),
            ];
            meshes.push(uv_sphere(20 + seed as u32 * 5, 10 + seed as u32 * 3, 1.0));
            for mesh in &meshes {
                let accel = build(mesh);
                let mut rs = rays(4000, s + 1);
                rs.extend(axial_rays(4000, s + 2));
                rs.extend(edge_rays(mesh, 4000, s + 3));
                rs.extend(interval_rays(2000, s + 4));
                check_against_brute_force(accel.as_ref(), mesh, &rs);
            }
        }
    }

    /// Build times, memory and trace throughput on a 100k soup and a ~1M UV sphere.
    pub fn bench(build: Build) {
        let meshes = [
            ("soup 100k", soup(100_000, 22)),
            ("uv sphere 1M", uv_sphere(1000, 500, 1.0)),
        ];
        for (label, mesh) in &meshes {
            let t = Instant::now();
            let accel = build(mesh);
            let build_s = t.elapsed().as_secs_f64();
            let name = accel.name();
            println!(
                "{name} {label}: {} triangles, build {:.3} s, memory {:.1} MB",
                mesh.indices.len(),
                build_s,
                accel.memory_bytes() as f64 / 1e6
            );
            check_against_brute_force(accel.as_ref(), mesh, &rays(200, 23));
            // Random rays (origins in [-1.5, 1.5]^3) and camera rays from outside.
            let random = rays(1_000_000, 24);
            let mut r = Rng(25);
            let camera: Vec<TriRay> = (0..1_000_000)
                .map(|_| {
                    let tgt = [r.next_f32() * 2.4 - 1.2, r.next_f32() * 2.4 - 1.2, 0.0];
                    let o = [0.3, 0.2, -4.0];
                    ray(o, normalize([tgt[0] - o[0], tgt[1] - o[1], tgt[2] - o[2]]))
                })
                .collect();
            for (kind, rays) in [("random", &random), ("camera", &camera)] {
                let mut st = TraversalStats::default();
                let t = Instant::now();
                let mut hits = 0usize;
                for ray in rays.iter() {
                    hits += accel.intersect(mesh, ray, &mut st).is_some() as usize;
                }
                let s = t.elapsed().as_secs_f64();
                let t = Instant::now();
                let mut occ = 0usize;
                for ray in rays.iter() {
                    occ += accel.occluded(mesh, ray, &mut TraversalStats::default()) as usize;
                }
                let so = t.elapsed().as_secs_f64();
                assert_eq!(hits, occ);
                let n = rays.len() as f64;
                println!(
                    "  {kind}: intersect {:.2} Mrays/s ({:.0} ns/ray), occluded {:.2} Mrays/s, 1 thread; \
                     {:.1} nodes, {:.1} triangles per ray; {:.0}% hit",
                    n / s / 1e6,
                    s / n * 1e9,
                    n / so / 1e6,
                    st.nodes as f64 / n,
                    st.triangles as f64 / n,
                    100.0 * hits as f64 / n
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_scenes::*;
    use super::*;

    fn build(mesh: &TriangleMesh) -> Box<dyn Accelerator> {
        Box::new(UniformGrid::build(mesh))
    }

    #[test]
    fn soup_random_rays() {
        soup_random(&build);
    }

    #[test]
    fn soup_axial_rays() {
        soup_axial(&build);
    }

    #[test]
    fn soup_edge_rays() {
        soup_edges(&build);
    }

    #[test]
    fn closed_meshes_from_inside() {
        closed_from_inside(&build);
    }

    #[test]
    fn grazing_rays() {
        grazing(&build);
    }

    #[test]
    fn empty_and_one_triangle() {
        empty_and_tiny(&build);
    }

    #[test]
    fn flat_mesh_and_degenerate_rays() {
        flat_and_degenerate(&build);
    }

    #[test]
    fn counts_stats() {
        stats(&build);
    }

    #[test]
    fn densities() {
        let mesh = super::super::test_support::soup(3000, 30);
        let rays = super::super::test_support::rays(1500, 31);
        for lambda in [0.01, 0.5, 8.0, 40.0] {
            let g = UniformGrid::build_with_density(&mesh, lambda);
            super::super::test_support::check_against_brute_force(&g, &mesh, &rays);
        }
    }

    /// Vertices and rays on voxel boundaries, where the walk's rounding and
    /// the filing of triangles must agree.
    #[test]
    fn voxel_boundaries() {
        use super::super::test_support::{check_against_brute_force, soup, Rng};
        let mut mesh = soup(3000, 32);
        let g = UniformGrid::build(&mesh);
        let (lo, hi) = mesh_bounds(&mesh).unwrap();
        let snap = |a: usize, x: f32| {
            let k = ((x - g.lo[a]) * g.inv_cell[a]).round() as u32;
            let b = g.boundary(a, k);
            if b > lo[a] && b < hi[a] {
                b
            } else {
                x
            }
        };
        for (i, p) in mesh.positions.iter_mut().enumerate() {
            if i % 3 != 0 {
                *p = [0, 1, 2].map(|a| snap(a, p[a]));
            }
        }
        let g = UniformGrid::build(&mesh);
        assert_eq!(mesh_bounds(&mesh), Some((lo, hi)));
        let mut r = Rng(33);
        let mut rays = Vec::new();
        for i in 0..4000 {
            let a = i % 3;
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let mut o = [0.0; 3];
            o[a] = if i % 2 == 0 { -3.0 } else { 3.0 };
            o[b] = g.boundary(b, (r.next_f32() * g.res[b] as f32) as u32);
            o[c] = g.boundary(c, (r.next_f32() * g.res[c] as f32) as u32);
            let mut d = [0.0; 3];
            d[a] = -o[a].signum();
            if i % 4 == 1 {
                // Obliquely through a boundary corner.
                d[b] = 0.3;
                o[b] -= 0.3 * 3.0;
            }
            rays.push(TriRay {
                origin: o,
                direction: d,
                t_min: 0.0,
                t_max: f32::INFINITY,
            });
        }
        check_against_brute_force(&g, &mesh, &rays);
    }

    #[test]
    fn resolution_follows_extent() {
        assert_eq!(resolution([1.0, 1.0, 1.0], 1000, 3.0), [14, 14, 14]);
        let r = resolution([4.0, 1.0, 1.0], 1000, 3.0);
        assert!(r[0] > 3 * r[1] && r[1] == r[2], "{r:?}");
        // Flat: the thin axis gets one cell, the density goes to the others.
        let r = resolution([1.0, 1e-6, 1.0], 1000, 3.0);
        assert_eq!(r[1], 1);
        assert!((r[0] * r[2]).abs_diff(3000) < 200, "{r:?}");
        assert_eq!(resolution([1.0, 1.0, 1.0], 1 << 30, 3.0), [512; 3]);
        assert_eq!(resolution([1.0, 1.0, 1.0], 1, 3.0), [1; 3]);
    }

    #[test]
    fn triangle_box_overlap() {
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(tri_box_overlap([0.2, 0.2, 0.0], [0.1; 3], &tri));
        // Inside the bounds of the triangle but beyond its hypotenuse.
        assert!(!tri_box_overlap([0.8, 0.8, 0.0], [0.1; 3], &tri));
        assert!(!tri_box_overlap([0.2, 0.2, 0.5], [0.1; 3], &tri));
        assert!(tri_box_overlap([0.6, 0.6, 0.0], [0.1001; 3], &tri));
    }

    #[test]
    #[ignore]
    fn stress_grid() {
        stress(&build);
        for lambda in [0.2, 10.0] {
            stress(&|m| Box::new(UniformGrid::build_with_density(m, lambda)));
        }
    }

    #[test]
    #[ignore]
    fn bench_grid() {
        bench(&build);
    }
}
