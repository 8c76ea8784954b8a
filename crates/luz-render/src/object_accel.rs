//! Accelerators over the scene's bounded top-level objects, chosen by
//! `--accel` as the meshes' are: the BVH of [`crate::bvh`], a uniform grid
//! ([`ObjectGrid`]), a kd-tree ([`ObjectKdTree`]) or none, behind
//! [`SceneAccel`]. They work in `f64` on the objects' world bounds and only
//! propose candidates: the caller intersects the objects.
//!
//! Contract (that of [`Bvh::for_each_candidate`]): every item whose bounds the
//! ray meets within `[t_min, t_max]` is visited, where `t_max` is the smallest
//! value the visitor has returned so far (the current nearest hit); a visitor
//! returning `f64::NEG_INFINITY` (anything below `t_min`) stops the walk.
//!
//! Robustness: the grid and the kd-tree grow every item box by a margin `eps`
//! (1e-9 of the scene's scale, see [`margin`]: about four million ulps of the
//! coordinates, far below a cell) and file an item in every voxel or leaf its
//! grown box touches. A hit of an item lies in its bounds, so it lies more than
//! `eps` inside the voxels or leaves that list the item; the rounding of the
//! walks' distances is far below `eps`, so a walk never stops before a voxel
//! or node holding a nearer hit. Each ray tests an item's (grown) box at most
//! once: an exact mailbox (a per-thread stamp per item, reused from ray to ray)
//! skips items already seen in an earlier voxel or leaf.

use std::cell::Cell;

use luz_math::{Bounds3, Ray, Vec3};

use crate::accel::grid::cells_per_axis;
use crate::bvh::Bvh;

/// Cells per object of [`ObjectGrid::build`]. Objects are larger than
/// triangles compared to their spacing and are filed in every voxel their box
/// overlaps, so a denser grid mostly adds list entries and empty steps, while
/// a sparser one puts several objects in a cell, each costing a box test
/// (cheap) and possibly a full intersection (not cheap). Three, as the mesh
/// grid's [`crate::accel::grid::DEFAULT_DENSITY`] and in the middle of the
/// usual 1–8 range (Cleary and Wyvill 1988; Ize et al. 2007), leaves about one
/// object of average size per cell.
pub const GRID_DENSITY: f64 = 3.0;
/// Most cells along one axis of the grid.
const GRID_MAX_RES: usize = 512;
/// The relative margin of [`margin`].
const MARGIN: f64 = 1e-9;
/// SAH cost of stepping through a kd-tree node (pbrt-v3's KdTreeAccel).
const KD_TRAVERSAL_COST: f64 = 1.0;
/// SAH cost of one object test (pbrt-v3's `isectCost`).
const KD_INTERSECT_COST: f64 = 80.0;
/// Fraction of the cost saved by a split with an empty side (pbrt-v3's `emptyBonus`).
const KD_EMPTY_BONUS: f64 = 0.5;
/// Nodes with this many objects or fewer are leaves (pbrt-v3's `maxPrims`).
const KD_MAX_LEAF: usize = 1;
/// Deepest kd-tree whatever the object count (the traversal stack holds one
/// entry per level).
const KD_MAX_DEPTH: u32 = 60;
const KD_STACK: usize = KD_MAX_DEPTH as usize + 1;

/// The margin by which the grid and the kd-tree grow item boxes: [`MARGIN`]
/// times the larger of the bounds' extent and their distance from the origin.
pub fn margin(b: &Bounds3) -> f64 {
    let mut scale = 0.0f64;
    for a in 0..3 {
        scale = scale
            .max(b.max[a] - b.min[a])
            .max(b.min[a].abs())
            .max(b.max[a].abs());
    }
    (scale * MARGIN).max(f64::MIN_POSITIVE)
}

/// The accelerator over the scene's bounded objects.
#[derive(Debug)]
pub enum SceneAccel {
    /// Binned-SAH BVH (`bvh`, the default).
    Bvh(Bvh),
    /// Uniform grid (`grid`).
    Grid(ObjectGrid),
    /// SAH kd-tree (`kdtree`).
    KdTree(ObjectKdTree),
    /// No acceleration (`none`): every one of this many items, in index order.
    None(u32),
}

impl SceneAccel {
    /// Build the accelerator named `name` (`bvh`, `grid`, `kdtree` or `none`;
    /// any other name gives the BVH) over `bounds`, one finite box per item.
    pub fn build(name: &str, bounds: &[Bounds3]) -> SceneAccel {
        match name {
            "grid" => SceneAccel::Grid(ObjectGrid::build(bounds)),
            "kdtree" => SceneAccel::KdTree(ObjectKdTree::build(bounds)),
            "none" => SceneAccel::None(u32::try_from(bounds.len()).expect("too many objects")),
            _ => SceneAccel::Bvh(Bvh::build(bounds)),
        }
    }

    /// Visit the items the ray may hit in `[t_min, t_max]`, as
    /// [`Bvh::for_each_candidate`]: the visitor returns the current `t_max`
    /// (smaller after a hit) to prune the rest, or `f64::NEG_INFINITY` to stop.
    /// `inv_dir` is `1 / ray.direction` per component.
    #[inline]
    pub fn for_each_candidate(
        &self,
        ray: &Ray,
        inv_dir: Vec3,
        t_min: f64,
        t_max: f64,
        mut visit: impl FnMut(u32) -> f64,
    ) {
        match self {
            SceneAccel::Bvh(b) => b.for_each_candidate(ray, inv_dir, t_min, t_max, visit),
            SceneAccel::Grid(g) => g.for_each_candidate(ray, inv_dir, t_min, t_max, visit),
            SceneAccel::KdTree(k) => k.for_each_candidate(ray, inv_dir, t_min, t_max, visit),
            SceneAccel::None(n) => {
                let mut t_max = t_max;
                for i in 0..*n {
                    if !live(t_min, t_max) {
                        break;
                    }
                    t_max = visit(i).min(t_max);
                }
            }
        }
    }

    /// Visit the items in the nodes whose boxes `overlaps` accepts, as
    /// [`Bvh::for_each_overlapping`]; `visit` returns false to stop. False
    /// where this accelerator cannot answer (the grid, the kd-tree, `none`):
    /// the caller must look at every item itself.
    pub fn for_each_overlapping(
        &self,
        overlaps: impl Fn(&[f64; 3], &[f64; 3]) -> bool,
        visit: impl FnMut(u32) -> bool,
    ) -> bool {
        match self {
            SceneAccel::Bvh(b) => {
                b.for_each_overlapping(overlaps, visit);
                true
            }
            _ => false,
        }
    }

    /// Nodes (BVH, kd-tree) or cells (grid); 0 for `none`.
    pub fn node_count(&self) -> usize {
        match self {
            SceneAccel::Bvh(b) => b.node_count(),
            SceneAccel::Grid(g) => g.cell_count(),
            SceneAccel::KdTree(k) => k.node_count(),
            SceneAccel::None(_) => 0,
        }
    }

    /// Bytes used by the structure.
    pub fn memory_bytes(&self) -> usize {
        match self {
            SceneAccel::Bvh(b) => b.memory_bytes(),
            SceneAccel::Grid(g) => g.memory_bytes(),
            SceneAccel::KdTree(k) => k.memory_bytes(),
            SceneAccel::None(_) => 0,
        }
    }

    /// Short name (`bvh`, `grid`, `kdtree`, `none`).
    pub fn name(&self) -> &'static str {
        match self {
            SceneAccel::Bvh(_) => "bvh",
            SceneAccel::Grid(_) => "grid",
            SceneAccel::KdTree(_) => "kdtree",
            SceneAccel::None(_) => "none",
        }
    }
}

/// True while `[t_min, t_max]` is not empty (false when either is NaN): a
/// visitor stops a walk by returning a `t_max` below `t_min`.
#[inline(always)]
fn live(t_min: f64, t_max: f64) -> bool {
    t_max >= t_min
}

/// An item box as the walks test it: grown by the margin, as arrays.
#[derive(Clone, Copy, Debug)]
struct ItemBox {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl ItemBox {
    /// Slab test of the ray against the box within `[t_min, t_max]`. A
    /// direction component of 0 gives an infinite inverse: `0 * inf` (origin
    /// in a slab plane) is NaN, which fails both comparisons and keeps the
    /// interval, as it should for a ray that touches the slab.
    #[inline(always)]
    fn hit(&self, o: &[f64; 3], inv: &[f64; 3], t_min: f64, t_max: f64) -> bool {
        let mut t0 = t_min;
        let mut t1 = t_max;
        for a in 0..3 {
            let ta = (self.lo[a] - o[a]) * inv[a];
            let tb = (self.hi[a] - o[a]) * inv[a];
            // Ordered by the sign of the inverse, not by comparing: a NaN
            // must land where it is ignored, for -0 components too.
            let (near, far) = if inv[a] >= 0.0 { (ta, tb) } else { (tb, ta) };
            if near > t0 {
                t0 = near;
            }
            if far < t1 {
                t1 = far;
            }
        }
        t0 <= t1
    }
}

/// Grow every box by `eps`; none must be non-finite (empty boxes stay empty).
fn grown_boxes(bounds: &[Bounds3], eps: f64) -> Vec<ItemBox> {
    bounds
        .iter()
        .map(|b| {
            assert!(
                b.is_empty() || b.is_finite(),
                "object accelerators need finite bounds"
            );
            ItemBox {
                lo: [b.min.x - eps, b.min.y - eps, b.min.z - eps],
                hi: [b.max.x + eps, b.max.y + eps, b.max.z + eps],
            }
        })
        .collect()
}

/// The union of the non-empty boxes.
fn union_of(bounds: &[Bounds3]) -> Bounds3 {
    bounds
        .iter()
        .filter(|b| !b.is_empty())
        .fold(Bounds3::EMPTY, |u, b| u.union(b))
}

/// Per-ray setup shared by the walks: origin, inverse direction and the axes
/// the ray moves along, or None when the origin is not finite.
#[inline(always)]
fn ray_setup(ray: &Ray, inv_dir: Vec3) -> Option<([f64; 3], [f64; 3], [bool; 3])> {
    let o = [ray.origin.x, ray.origin.y, ray.origin.z];
    if !o.iter().all(|x| x.is_finite()) {
        return None;
    }
    let inv = [inv_dir.x, inv_dir.y, inv_dir.z];
    Some((o, inv, inv.map(f64::is_finite)))
}

/// The part of `[t_min, t_max]` of the ray inside `[lo, hi]`, if any.
#[inline(always)]
fn clip(
    o: &[f64; 3],
    inv: &[f64; 3],
    moving: &[bool; 3],
    lo: &[f64; 3],
    hi: &[f64; 3],
    t_min: f64,
    t_max: f64,
) -> Option<(f64, f64)> {
    let mut t0 = t_min;
    let mut t1 = t_max;
    for a in 0..3 {
        if moving[a] {
            let ta = (lo[a] - o[a]) * inv[a];
            let tb = (hi[a] - o[a]) * inv[a];
            let (near, far) = if inv[a] > 0.0 { (ta, tb) } else { (tb, ta) };
            t0 = t0.max(near);
            t1 = t1.min(far);
        } else if o[a] < lo[a] || o[a] > hi[a] {
            return None;
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

#[derive(Debug, Default)]
struct Stamps {
    /// The current ray's stamp.
    ray: u32,
    /// The stamp of the last ray that saw each item.
    marks: Vec<u32>,
}

thread_local! {
    static STAMPS: Cell<Stamps> = const {
        Cell::new(Stamps {
            ray: 0,
            marks: Vec::new(),
        })
    };
}

/// The per-ray mailbox of the grid and the kd-tree: one stamp per item in a
/// per-thread buffer taken for the walk and put back after it (grown only when
/// a scene with more items comes along, so no allocation per ray). A walk
/// started from inside a visitor finds the buffer taken and uses a fresh one.
struct Mailbox {
    stamps: Stamps,
}

impl Mailbox {
    /// The mailbox for a new ray over `n` items.
    #[inline]
    fn take(n: usize) -> Mailbox {
        let mut stamps = STAMPS.with(Cell::take);
        if stamps.marks.len() < n {
            stamps.marks.resize(n, 0);
        }
        stamps.ray = stamps.ray.wrapping_add(1);
        if stamps.ray == 0 {
            stamps.marks.fill(0);
            stamps.ray = 1;
        }
        Mailbox { stamps }
    }

    /// True when `item` was seen on this ray already; otherwise remember it.
    #[inline(always)]
    fn seen(&mut self, item: u32) -> bool {
        let m = &mut self.stamps.marks[item as usize];
        if *m == self.stamps.ray {
            true
        } else {
            *m = self.stamps.ray;
            false
        }
    }
}

impl Drop for Mailbox {
    fn drop(&mut self) {
        let stamps = std::mem::take(&mut self.stamps);
        // (Fails only while the thread is being torn down.)
        let _ = STAMPS.try_with(|c| c.set(stamps));
    }
}

/// A uniform grid over item boxes, walked by Amanatides and Woo's 3D-DDA ("A
/// Fast Voxel Traversal Algorithm for Ray Tracing", Eurographics 1987).
///
/// About [`GRID_DENSITY`]·N cells, as close to cubes as the scene bounds allow
/// (each axis in proportion to their extent, as the mesh grid); each voxel
/// lists, in one flat CSR layout, the items whose grown box overlaps it. A ray
/// walks the voxels from its entry into the grid (or from its origin's voxel),
/// tests the box of each item it has not seen yet and visits the item when the
/// box is hit, and stops once the current `t_max` is no greater than the
/// distance at which it leaves the voxel: a hit found in a voxel may lie in a
/// later one, since objects span voxels.
#[derive(Clone, Debug)]
pub struct ObjectGrid {
    /// Grid bounds (the items' bounds grown by the margin).
    lo: [f64; 3],
    hi: [f64; 3],
    /// Cells per axis.
    res: [usize; 3],
    /// Cell size and its inverse per axis.
    cell: [f64; 3],
    inv_cell: [f64; 3],
    /// Items of voxel `v` are `items[offsets[v]..offsets[v + 1]]`, voxel
    /// `(x, y, z)` being `x + res[0] * (y + res[1] * z)`. Empty for a grid
    /// without items.
    offsets: Vec<u32>,
    items: Vec<u32>,
    /// Item boxes grown by the margin, by item index.
    boxes: Vec<ItemBox>,
}

impl ObjectGrid {
    /// Build with [`GRID_DENSITY`] cells per item.
    pub fn build(bounds: &[Bounds3]) -> ObjectGrid {
        ObjectGrid::build_with_density(bounds, GRID_DENSITY)
    }

    /// Build with about `lambda * N` cells for `N` items (one finite box each;
    /// empty boxes are never visited).
    pub fn build_with_density(bounds: &[Bounds3], lambda: f64) -> ObjectGrid {
        assert!(bounds.len() < u32::MAX as usize, "too many objects");
        let all = union_of(bounds);
        let mut grid = ObjectGrid {
            lo: [0.0; 3],
            hi: [0.0; 3],
            res: [1; 3],
            cell: [1.0; 3],
            inv_cell: [1.0; 3],
            offsets: Vec::new(),
            items: Vec::new(),
            boxes: Vec::new(),
        };
        if all.is_empty() {
            return grid;
        }
        let eps = margin(&all);
        grid.boxes = grown_boxes(bounds, eps);
        let lo = [all.min.x - eps, all.min.y - eps, all.min.z - eps];
        let hi = [all.max.x + eps, all.max.y + eps, all.max.z + eps];
        let ext = [0, 1, 2].map(|a| hi[a] - lo[a]);
        let n = bounds.iter().filter(|b| !b.is_empty()).count();
        let res = cells_per_axis(ext, n, lambda, GRID_MAX_RES);
        grid.lo = lo;
        grid.hi = hi;
        grid.res = res;
        grid.cell = [0, 1, 2].map(|a| ext[a] / res[a] as f64);
        grid.inv_cell = [0, 1, 2].map(|a| res[a] as f64 / ext[a]);

        // Count the entries of each voxel, then fill the lists in item order.
        let cells = res[0] * res[1] * res[2];
        let mut offsets = vec![0u32; cells + 1];
        let ranges: Vec<Option<[(usize, usize); 3]>> = bounds
            .iter()
            .zip(&grid.boxes)
            .map(|(b, g)| (!b.is_empty()).then(|| grid.cell_ranges(g)))
            .collect();
        let mut total = 0usize;
        for r in ranges.iter().flatten() {
            grid.for_each_voxel(r, |v| offsets[v + 1] += 1);
            total += (r[0].1 - r[0].0 + 1) * (r[1].1 - r[1].0 + 1) * (r[2].1 - r[2].0 + 1);
            assert!(
                total < u32::MAX as usize,
                "too many voxel entries for a grid"
            );
        }
        for v in 0..cells {
            offsets[v + 1] += offsets[v];
        }
        let mut cursor: Vec<u32> = offsets[..cells].to_vec();
        let mut items = vec![0u32; total];
        for (i, r) in ranges.iter().enumerate() {
            if let Some(r) = r {
                grid.for_each_voxel(r, |v| {
                    items[cursor[v] as usize] = i as u32;
                    cursor[v] += 1;
                });
            }
        }
        grid.offsets = offsets;
        grid.items = items;
        grid
    }

    /// Cells per axis.
    pub fn resolution(&self) -> [usize; 3] {
        self.res
    }

    /// Number of cells (1 for a grid without items).
    pub fn cell_count(&self) -> usize {
        self.res[0] * self.res[1] * self.res[2]
    }

    /// Bytes used by the grid.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + 4 * (self.offsets.len() + self.items.len())
            + std::mem::size_of::<ItemBox>() * self.boxes.len()
    }

    /// The cell of coordinate `x` on axis `a`, clamped to the grid.
    #[inline(always)]
    fn cell_of(&self, a: usize, x: f64) -> usize {
        let c = ((x - self.lo[a]) * self.inv_cell[a]).floor();
        // (NaN casts to 0.)
        (c.max(0.0) as usize).min(self.res[a] - 1)
    }

    /// The voxel ranges (inclusive) a grown box overlaps.
    fn cell_ranges(&self, b: &ItemBox) -> [(usize, usize); 3] {
        [0, 1, 2].map(|a| (self.cell_of(a, b.lo[a]), self.cell_of(a, b.hi[a])))
    }

    fn for_each_voxel(&self, r: &[(usize, usize); 3], mut f: impl FnMut(usize)) {
        for z in r[2].0..=r[2].1 {
            for y in r[1].0..=r[1].1 {
                for x in r[0].0..=r[0].1 {
                    f(x + self.res[0] * (y + self.res[1] * z));
                }
            }
        }
    }

    /// Position of voxel boundary `k` on axis `a`.
    #[inline(always)]
    fn boundary(&self, a: usize, k: usize) -> f64 {
        self.lo[a] + k as f64 * self.cell[a]
    }

    /// Visit the items the ray may hit in `[t_min, t_max]` (see [`SceneAccel::for_each_candidate`]).
    pub fn for_each_candidate(
        &self,
        ray: &Ray,
        inv_dir: Vec3,
        t_min: f64,
        mut t_max: f64,
        mut visit: impl FnMut(u32) -> f64,
    ) {
        if self.items.is_empty() || !live(t_min, t_max) {
            return;
        }
        let Some((o, inv, moving)) = ray_setup(ray, inv_dir) else {
            return;
        };
        let Some((t0, t1)) = clip(&o, &inv, &moving, &self.lo, &self.hi, t_min, t_max) else {
            return;
        };
        let d = [ray.direction.x, ray.direction.y, ray.direction.z];

        // The voxel of the entry point (or of the origin, for rays starting
        // inside), the step and the distance to the next boundary per axis.
        let mut cell = [0usize; 3];
        let mut step = [0isize; 3];
        let mut t_next = [f64::INFINITY; 3];
        for a in 0..3 {
            let p = if moving[a] { o[a] + t0 * d[a] } else { o[a] };
            let c = self.cell_of(a, p);
            cell[a] = c;
            if moving[a] {
                if inv[a] > 0.0 {
                    step[a] = 1;
                    t_next[a] = (self.boundary(a, c + 1) - o[a]) * inv[a];
                } else {
                    step[a] = -1;
                    t_next[a] = (self.boundary(a, c) - o[a]) * inv[a];
                }
            }
        }
        let stride = [1, self.res[0], self.res[0] * self.res[1]];
        let mut voxel = cell[0] + stride[1] * cell[1] + stride[2] * cell[2];

        let mut mailbox = Mailbox::take(self.boxes.len());
        let mut work = 0u64;
        'walk: loop {
            work += 1;
            let (s, e) = (self.offsets[voxel], self.offsets[voxel + 1]);
            for &item in &self.items[s as usize..e as usize] {
                if mailbox.seen(item) {
                    continue;
                }
                work += 1;
                if !self.boxes[item as usize].hit(&o, &inv, t_min, t_max) {
                    continue;
                }
                t_max = visit(item).min(t_max);
                if !live(t_min, t_max) {
                    break 'walk;
                }
            }
            // Leave the voxel across the nearest boundary; a hit closer than
            // that boundary cannot be beaten by anything in later voxels.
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
            if t_max <= t_exit || t_exit >= t1 || !moving[a] {
                break;
            }
            let c = cell[a] as isize + step[a];
            if c < 0 || c >= self.res[a] as isize {
                break;
            }
            cell[a] = c as usize;
            if step[a] > 0 {
                voxel += stride[a];
                t_next[a] = (self.boundary(a, cell[a] + 1) - o[a]) * inv[a];
            } else {
                voxel -= stride[a];
                t_next[a] = (self.boundary(a, cell[a]) - o[a]) * inv[a];
            }
        }
        crate::accel::count_work(work, 0);
    }
}

/// A node of the kd-tree (16 bytes). Inner: `bits = axis`, the child below the
/// split follows the node and the one above is `index`. Leaf: `bits = 3 |
/// count << 2`, its items are `items[index..index + count]`.
#[derive(Clone, Copy, Debug)]
struct KdNode {
    split: f64,
    bits: u32,
    index: u32,
}

const KD_LEAF: u32 = 3;

/// A kd-tree over item boxes, pbrt-v3's KdTreeAccel (Pharr, Jakob and
/// Humphreys, "Physically Based Rendering", 3rd ed., 4.4): SAH splits at the
/// box edges of a node (sorted sweep on each axis, O(N log² N) in all), costs
/// `KD_TRAVERSAL_COST + KD_INTERSECT_COST * (1 - bonus) * (p_below N_below +
/// p_above N_above)` with the empty-space bonus [`KD_EMPTY_BONUS`], a leaf
/// where no split pays (three refinements that do not may be tried down a
/// path) or at depth `8 + 1.3 log2 N`. An item that straddles a split goes to
/// both sides; the mailbox visits it once per ray. Traversal: front to back
/// with a fixed stack, stopping once the current `t_max` is below the entry
/// distance of the next node.
#[derive(Clone, Debug)]
pub struct ObjectKdTree {
    nodes: Vec<KdNode>,
    /// Item lists of the leaves.
    items: Vec<u32>,
    /// Item boxes grown by the margin, by item index.
    boxes: Vec<ItemBox>,
    /// Root box (the items' grown boxes).
    lo: [f64; 3],
    hi: [f64; 3],
}

/// A box edge on one axis during the build: position, item, start (low) or end.
#[derive(Clone, Copy, Debug)]
struct Edge {
    t: f64,
    item: u32,
    start: bool,
}

struct KdBuilder<'a> {
    boxes: &'a [ItemBox],
    max_depth: u32,
    nodes: Vec<KdNode>,
    items: Vec<u32>,
}

impl ObjectKdTree {
    /// Build over `bounds` (one finite box per item; empty boxes are never visited).
    pub fn build(bounds: &[Bounds3]) -> ObjectKdTree {
        assert!(bounds.len() < (1 << 30), "too many objects for a kd-tree");
        let all = union_of(bounds);
        if all.is_empty() {
            return ObjectKdTree {
                nodes: Vec::new(),
                items: Vec::new(),
                boxes: Vec::new(),
                lo: [0.0; 3],
                hi: [0.0; 3],
            };
        }
        let eps = margin(&all);
        let boxes = grown_boxes(bounds, eps);
        let lo = [all.min.x - eps, all.min.y - eps, all.min.z - eps];
        let hi = [all.max.x + eps, all.max.y + eps, all.max.z + eps];
        let live: Vec<u32> = (0..bounds.len() as u32)
            .filter(|&i| !bounds[i as usize].is_empty())
            .collect();
        let max_depth = ((8.0 + 1.3 * (live.len() as f64).log2()).round() as u32).min(KD_MAX_DEPTH);
        let mut b = KdBuilder {
            boxes: &boxes,
            max_depth,
            nodes: Vec::with_capacity(2 * live.len()),
            items: Vec::with_capacity(2 * live.len()),
        };
        b.build_node(live, lo, hi, 0, 0);
        assert!(b.items.len() < u32::MAX as usize && b.nodes.len() < u32::MAX as usize);
        let (mut nodes, mut items) = (b.nodes, b.items);
        nodes.shrink_to_fit();
        items.shrink_to_fit();
        ObjectKdTree {
            nodes,
            items,
            boxes,
            lo,
            hi,
        }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes used by the tree.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + std::mem::size_of::<KdNode>() * self.nodes.len()
            + 4 * self.items.len()
            + std::mem::size_of::<ItemBox>() * self.boxes.len()
    }

    /// Depth of the deepest leaf (0 for a single leaf or no tree).
    pub fn depth(&self) -> usize {
        fn walk(nodes: &[KdNode], i: usize) -> usize {
            let n = nodes[i];
            if n.bits & 3 == KD_LEAF {
                0
            } else {
                1 + walk(nodes, i + 1).max(walk(nodes, n.index as usize))
            }
        }
        if self.nodes.is_empty() {
            0
        } else {
            walk(&self.nodes, 0)
        }
    }

    /// Visit the items the ray may hit in `[t_min, t_max]` (see [`SceneAccel::for_each_candidate`]).
    pub fn for_each_candidate(
        &self,
        ray: &Ray,
        inv_dir: Vec3,
        t_min: f64,
        mut t_max: f64,
        mut visit: impl FnMut(u32) -> f64,
    ) {
        if self.nodes.is_empty() || !live(t_min, t_max) {
            return;
        }
        let Some((o, inv, moving)) = ray_setup(ray, inv_dir) else {
            return;
        };
        let Some((mut t_lo, mut t_hi)) = clip(&o, &inv, &moving, &self.lo, &self.hi, t_min, t_max)
        else {
            return;
        };
        let mut mailbox = Mailbox::take(self.boxes.len());
        let mut stack = [(0u32, 0.0f64, 0.0f64); KD_STACK];
        let mut sp = 0usize;
        let mut node = 0usize;
        let mut work = 0u64;
        'walk: loop {
            // Nodes come front to back: one entered beyond the nearest hit,
            // and all after it, hold nothing nearer.
            if t_max < t_lo {
                break;
            }
            work += 1;
            let n = self.nodes[node];
            let kind = n.bits & 3;
            if kind != KD_LEAF {
                let a = kind as usize;
                let below = node + 1;
                let above = n.index as usize;
                if !moving[a] {
                    // Parallel to the plane: the side of the origin (an item
                    // touching the plane is on both sides).
                    node = if o[a] <= n.split { below } else { above };
                    continue;
                }
                let t_plane = (n.split - o[a]) * inv[a];
                let (near, far) = if inv[a] > 0.0 {
                    (below, above)
                } else {
                    (above, below)
                };
                if t_plane >= t_hi {
                    node = near;
                } else if t_plane <= t_lo {
                    node = far;
                } else {
                    stack[sp] = (far as u32, t_plane, t_hi);
                    sp += 1;
                    node = near;
                    t_hi = t_plane;
                }
                continue;
            }
            let (first, count) = (n.index as usize, (n.bits >> 2) as usize);
            for &item in &self.items[first..first + count] {
                if mailbox.seen(item) {
                    continue;
                }
                work += 1;
                if !self.boxes[item as usize].hit(&o, &inv, t_min, t_max) {
                    continue;
                }
                t_max = visit(item).min(t_max);
                if !live(t_min, t_max) {
                    break 'walk;
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            let (next, lo, hi) = stack[sp];
            node = next as usize;
            t_lo = lo;
            t_hi = hi;
        }
        crate::accel::count_work(work, 0);
    }
}

impl KdBuilder<'_> {
    fn leaf(&mut self, index: usize, items: &[u32]) {
        self.nodes[index] = KdNode {
            split: 0.0,
            bits: KD_LEAF | (items.len() as u32) << 2,
            index: self.items.len() as u32,
        };
        self.items.extend_from_slice(items);
    }

    /// Build the subtree of a node with box `[lo, hi]` holding `items`.
    fn build_node(&mut self, items: Vec<u32>, lo: [f64; 3], hi: [f64; 3], depth: u32, bad: u32) {
        let index = self.nodes.len();
        self.nodes.push(KdNode {
            split: 0.0,
            bits: KD_LEAF,
            index: 0,
        });
        let n = items.len();
        if n <= KD_MAX_LEAF || depth >= self.max_depth {
            self.leaf(index, &items);
            return;
        }
        let d = [0, 1, 2].map(|a| hi[a] - lo[a]);
        let area = d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
        if area.is_nan() || area <= 0.0 {
            self.leaf(index, &items);
            return;
        }
        let inv_area = 1.0 / area;
        let old_cost = KD_INTERSECT_COST * n as f64;
        // (axis, edge index, cost) of the cheapest split, and the edges of each axis.
        let mut best: Option<(usize, usize, f64)> = None;
        let mut edges: [Vec<Edge>; 3] = Default::default();
        for a in 0..3 {
            let e = &mut edges[a];
            e.reserve(2 * n);
            for &i in &items {
                let b = &self.boxes[i as usize];
                e.push(Edge {
                    t: b.lo[a],
                    item: i,
                    start: true,
                });
                e.push(Edge {
                    t: b.hi[a],
                    item: i,
                    start: false,
                });
            }
            // By position, starts before ends at one position.
            e.sort_unstable_by(|x, y| x.t.total_cmp(&y.t).then(y.start.cmp(&x.start)));
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let (cross, perimeter) = (d[b] * d[c], d[b] + d[c]);
            let (mut n_below, mut n_above) = (0usize, n);
            for (k, edge) in e.iter().enumerate() {
                if !edge.start {
                    n_above -= 1;
                }
                let t = edge.t;
                if t > lo[a] && t < hi[a] {
                    let p_below = (cross + (t - lo[a]) * perimeter) * inv_area;
                    let p_above = (cross + (hi[a] - t) * perimeter) * inv_area;
                    let bonus = if n_below == 0 || n_above == 0 {
                        KD_EMPTY_BONUS
                    } else {
                        0.0
                    };
                    let cost = KD_TRAVERSAL_COST
                        + KD_INTERSECT_COST
                            * (1.0 - bonus)
                            * (p_below * n_below as f64 + p_above * n_above as f64);
                    if best.is_none_or(|(_, _, c)| cost < c) {
                        best = Some((a, k, cost));
                    }
                }
                if edge.start {
                    n_below += 1;
                }
            }
        }
        let Some((axis, offset, cost)) = best else {
            self.leaf(index, &items);
            return;
        };
        let bad = bad + u32::from(cost > old_cost);
        if (cost > 4.0 * old_cost && n < 16) || bad >= 3 {
            self.leaf(index, &items);
            return;
        }
        // Below: the items starting before the split edge; above: those ending
        // after it (consistent with the counts of the sweep).
        let e = &edges[axis];
        let below: Vec<u32> = e[..offset]
            .iter()
            .filter(|x| x.start)
            .map(|x| x.item)
            .collect();
        let above: Vec<u32> = e[offset + 1..]
            .iter()
            .filter(|x| !x.start)
            .map(|x| x.item)
            .collect();
        let split = e[offset].t;
        drop(edges);
        drop(items);
        let mut hi_below = hi;
        hi_below[axis] = split;
        let mut lo_above = lo;
        lo_above[axis] = split;
        self.nodes[index] = KdNode {
            split,
            bits: axis as u32,
            index: 0,
        };
        self.build_node(below, lo, hi_below, depth + 1, bad);
        self.nodes[index].index = self.nodes.len() as u32;
        self.build_node(above, lo_above, hi, depth + 1, bad);
    }
}

/// A small deterministic generator for the tests (SplitMix64, Steele, Lea and
/// Flood 2014).
#[cfg(test)]
pub(crate) struct SplitMix(pub u64);

#[cfg(test)]
impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let z = crate::sampling::mix64(self.0);
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z
    }
    /// Uniform in `[0, 1)`.
    pub fn f(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f()
    }
    /// Uniform in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// A point uniform in the box.
    pub fn point_in(&mut self, b: &Bounds3) -> Vec3 {
        Vec3::new(
            self.range(b.min.x, b.max.x),
            self.range(b.min.y, b.max.y),
            self.range(b.min.z, b.max.z),
        )
    }
    /// A direction uniform on the sphere.
    pub fn direction(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = v.length();
            if l > 1e-3 && l <= 1.0 {
                return v / l;
            }
        }
    }
    /// 0 or -0.
    pub fn zero(&mut self) -> f64 {
        if self.below(2) == 0 {
            0.0
        } else {
            -0.0
        }
    }
    /// One of the six axis directions, its zero components of either sign.
    /// A ray (origin, direction) in the plane of one of `b`'s faces, 20 units
    /// before the box and moving within that plane (the direction's component
    /// across it is ±0).
    pub fn in_face_plane(&mut self, b: &Bounds3) -> (Vec3, Vec3) {
        let a = self.below(3);
        let mut o = self.point_in(b);
        o[a] = if self.below(2) == 0 {
            b.min[a]
        } else {
            b.max[a]
        };
        o[(a + 1) % 3] -= 20.0;
        let mut d = self.direction();
        d[a] = 0.0;
        d[(a + 1) % 3] = d[(a + 1) % 3].abs() + 0.1;
        let mut d = d.normalize();
        d[a] = self.zero();
        (o, d)
    }
    pub fn axis_direction(&mut self) -> Vec3 {
        let mut d = Vec3::new(self.zero(), self.zero(), self.zero());
        d[self.below(3)] = if self.below(2) == 0 { 1.0 } else { -1.0 };
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAMES: [&str; 4] = ["bvh", "grid", "kdtree", "none"];

    /// Random boxes: sizes from 0.01 to 8 (log-uniform), some flat, a third
    /// with corners on a lattice of 0.5 so that faces coincide.
    fn random_boxes(rng: &mut SplitMix, n: usize) -> Vec<Bounds3> {
        (0..n)
            .map(|_| {
                let c = Vec3::new(
                    rng.range(-10.0, 10.0),
                    rng.range(-10.0, 10.0),
                    rng.range(-10.0, 10.0),
                );
                let mut size = Vec3::new(
                    0.01 * 800f64.powf(rng.f()),
                    0.01 * 800f64.powf(rng.f()),
                    0.01 * 800f64.powf(rng.f()),
                );
                if rng.below(8) == 0 {
                    size[rng.below(3)] = 0.0;
                }
                let mut b = Bounds3::new(c - size * 0.5, c + size * 0.5);
                if rng.below(3) == 0 {
                    b = Bounds3::new(
                        (b.min * 2.0).map(f64::round) * 0.5,
                        (b.max * 2.0).map(f64::round) * 0.5,
                    );
                }
                b
            })
            .collect()
    }

    /// Random rays with their `(t_min, t_max)`: from anywhere, from inside a
    /// box, along the axes, in a box's face plane, along a box's edge, from a
    /// lattice point along an axis; some with a finite or raised interval.
    fn random_rays(rng: &mut SplitMix, boxes: &[Bounds3], n: usize) -> Vec<(Ray, f64, f64)> {
        (0..n)
            .map(|i| {
                let b = boxes[rng.below(boxes.len())];
                let (o, d) = match i % 6 {
                    0 => (
                        Vec3::new(
                            rng.range(-15.0, 15.0),
                            rng.range(-15.0, 15.0),
                            rng.range(-15.0, 15.0),
                        ),
                        rng.direction(),
                    ),
                    1 => (rng.point_in(&b), rng.direction()),
                    2 => (rng.point_in(&b), rng.axis_direction()),
                    // In the plane of a face, moving within it.
                    3 => rng.in_face_plane(&b),
                    4 => {
                        // Along an edge.
                        let a = rng.below(3);
                        let mut o = b.min;
                        o[(a + 1) % 3] = b.max[(a + 1) % 3];
                        o[a] -= 30.0;
                        let mut d = Vec3::new(rng.zero(), rng.zero(), rng.zero());
                        d[a] = 1.0;
                        (o, d)
                    }
                    _ => {
                        let mut o = Vec3::new(
                            rng.range(-12.0, 12.0),
                            rng.range(-12.0, 12.0),
                            rng.range(-12.0, 12.0),
                        );
                        o = (o * 2.0).map(f64::round) * 0.5;
                        (o, rng.axis_direction())
                    }
                };
                let (t_min, t_max) = match rng.below(4) {
                    0 => (0.0, rng.range(0.0, 20.0)),
                    1 => (rng.range(0.0, 10.0), f64::INFINITY),
                    _ => (1e-9, f64::INFINITY),
                };
                (Ray::new(o, d), t_min, t_max)
            })
            .collect()
    }

    /// The exact ray–box interval `[t0, t1]` (unclipped), dividing by the
    /// direction, or None.
    fn interval(b: &Bounds3, ray: &Ray) -> Option<(f64, f64)> {
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for a in 0..3 {
            let (o, d) = (ray.origin[a], ray.direction[a]);
            if d == 0.0 {
                if o < b.min[a] || o > b.max[a] {
                    return None;
                }
            } else {
                let (ta, tb) = ((b.min[a] - o) / d, (b.max[a] - o) / d);
                t0 = t0.max(ta.min(tb));
                t1 = t1.min(ta.max(tb));
            }
        }
        (t0 <= t1).then_some((t0, t1))
    }

    /// True when the segment `[t_min, t_max]` of the ray meets the box.
    fn crosses(b: &Bounds3, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        interval(b, ray).is_some_and(|(t0, t1)| t0.max(t_min) <= t1.min(t_max))
    }

    /// The box as a surface: its first boundary crossing in `(t_min, t_max)`.
    fn surface_hit(b: &Bounds3, ray: &Ray, t_min: f64, t_max: f64) -> Option<f64> {
        let (t0, t1) = interval(b, ray)?;
        [t0, t1].into_iter().find(|&t| t > t_min && t < t_max)
    }

    fn inv(ray: &Ray) -> Vec3 {
        Vec3::ONE.div_elem(ray.direction)
    }

    #[test]
    fn candidates_include_every_crossed_box_once() {
        let mut rng = SplitMix(7);
        for n in [1, 5, 60, 400] {
            let boxes = random_boxes(&mut rng, n);
            let rays = random_rays(&mut rng, &boxes, 3000);
            for name in NAMES {
                let accel = SceneAccel::build(name, &boxes);
                let mut count = vec![0u32; n];
                for (ray, t_min, t_max) in &rays {
                    count.fill(0);
                    accel.for_each_candidate(ray, inv(ray), *t_min, *t_max, |i| {
                        count[i as usize] += 1;
                        f64::INFINITY
                    });
                    for (i, b) in boxes.iter().enumerate() {
                        assert!(count[i] <= 1, "{name}: box {i} visited {} times", count[i]);
                        if crosses(b, ray, *t_min, *t_max) {
                            assert_eq!(
                                count[i], 1,
                                "{name}: box {i} {b:?} missed by {ray:?} in [{t_min}, {t_max}]"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn nearest_box_surface_equals_brute_force() {
        // The visitor shrinks t_max to each hit: a walk that stops too early
        // (at the first hit, before the voxel or node holding a nearer one)
        // returns a farther box.
        let mut rng = SplitMix(11);
        for n in [3, 40, 300] {
            let boxes = random_boxes(&mut rng, n);
            let rays = random_rays(&mut rng, &boxes, 4000);
            let accels: Vec<SceneAccel> =
                NAMES.iter().map(|m| SceneAccel::build(m, &boxes)).collect();
            for (ray, t_min, t_max) in &rays {
                let want = boxes
                    .iter()
                    .filter_map(|b| surface_hit(b, ray, *t_min, *t_max))
                    .min_by(f64::total_cmp);
                for accel in &accels {
                    let mut got: Option<f64> = None;
                    accel.for_each_candidate(ray, inv(ray), *t_min, *t_max, |i| {
                        let limit = got.unwrap_or(*t_max);
                        if let Some(t) = surface_hit(&boxes[i as usize], ray, *t_min, limit) {
                            got = Some(t);
                        }
                        got.unwrap_or(*t_max)
                    });
                    assert_eq!(got, want, "{}: {ray:?} [{t_min}, {t_max}]", accel.name());
                }
            }
        }
    }

    #[test]
    fn stop_and_empty_cases() {
        // Nothing to visit.
        let ray = Ray::new(Vec3::new(0.5, 0.5, -5.0), Vec3::Z);
        for name in NAMES {
            let a = SceneAccel::build(name, &[]);
            assert_eq!(a.name(), name);
            let _ = (a.node_count(), a.memory_bytes());
            a.for_each_candidate(&ray, inv(&ray), 0.0, f64::INFINITY, |_| panic!("{name}"));
        }
        assert_eq!(SceneAccel::build("octree", &[]).name(), "bvh");
        // A row of boxes along z.
        let boxes: Vec<Bounds3> = (0..50)
            .map(|i| {
                let z = i as f64 * 2.0;
                Bounds3::new(Vec3::new(0.0, 0.0, z), Vec3::new(1.0, 1.0, z + 1.0))
            })
            .collect();
        for name in NAMES {
            let a = SceneAccel::build(name, &boxes);
            let visits = |ray: &Ray, t_min: f64, t_max: f64, ret: f64| {
                let mut n = 0;
                a.for_each_candidate(ray, inv(ray), t_min, t_max, |_| {
                    n += 1;
                    ret
                });
                n
            };
            // NEG_INFINITY stops everything (the BVH finishes its leaf).
            let n = visits(&ray, 0.0, f64::INFINITY, f64::NEG_INFINITY);
            if name == "bvh" {
                assert!((1..=4).contains(&n), "{name}: {n}");
            } else {
                assert_eq!(n, 1, "{name}");
            }
            // An empty or NaN interval visits nothing.
            assert_eq!(visits(&ray, 5.0, 4.0, f64::INFINITY), 0, "{name}");
            assert_eq!(visits(&ray, 0.0, f64::NAN, f64::INFINITY), 0, "{name}");
            if name == "none" {
                continue;
            }
            // Parallel to the row, outside it; the other way.
            let off = Ray::new(Vec3::new(1.5, 0.5, -5.0), Vec3::Z);
            assert_eq!(visits(&off, 0.0, f64::INFINITY, f64::INFINITY), 0, "{name}");
            let back = Ray::new(Vec3::new(0.5, 0.5, -5.0), -Vec3::Z);
            assert_eq!(
                visits(&back, 0.0, f64::INFINITY, f64::INFINITY),
                0,
                "{name}"
            );
            // Grazing the row's face x = 1 and its edge x = 1, y = 1.
            let face = Ray::new(Vec3::new(1.0, 0.5, -5.0), Vec3::Z);
            assert_eq!(
                visits(&face, 0.0, f64::INFINITY, f64::INFINITY),
                50,
                "{name}"
            );
            let edge = Ray::new(Vec3::new(1.0, 1.0, 200.0), -Vec3::Z);
            assert_eq!(
                visits(&edge, 0.0, f64::INFINITY, f64::INFINITY),
                50,
                "{name}"
            );
            if name == "bvh" {
                // (The BVH visits whole leaves.)
                continue;
            }
            // A clipped interval: boxes 2 to 4 (z from 4 to 9, ray from z = -5).
            assert_eq!(visits(&ray, 9.5, 13.5, f64::INFINITY), 3, "{name}");
            // A zero direction inside a box.
            let still = Ray::new(Vec3::new(0.5, 0.5, 10.5), Vec3::ZERO);
            assert_eq!(visits(&still, 0.0, 1.0, f64::INFINITY), 1, "{name}");
        }
    }

    #[test]
    fn grid_resolution_and_kdtree_depth() {
        let mut rng = SplitMix(3);
        let boxes = random_boxes(&mut rng, 1000);
        let g = ObjectGrid::build(&boxes);
        let cells = g.cell_count() as f64;
        assert!(
            (0.5 * GRID_DENSITY * 1000.0..2.0 * GRID_DENSITY * 1000.0).contains(&cells),
            "{:?}",
            g.resolution()
        );
        // Flat scene: one cell across the thin axis.
        let flat: Vec<Bounds3> = (0..400)
            .map(|i| {
                let p = Vec3::new((i % 20) as f64, (i / 20) as f64, 0.0);
                Bounds3::new(p, p + Vec3::new(0.5, 0.5, 0.0))
            })
            .collect();
        let g = ObjectGrid::build(&flat);
        assert_eq!(g.resolution()[2], 1);
        assert!(g.resolution()[0] > 10 && g.resolution()[1] > 10);
        let k = ObjectKdTree::build(&boxes);
        let limit = (8.0 + 1.3 * 1000f64.log2()).round() as usize;
        assert!(k.depth() > 5 && k.depth() <= limit, "{}", k.depth());
        assert!(k.node_count() > 100);
        // Identical boxes cannot be split: a leaf, not a tree of depth `limit`.
        let same = vec![Bounds3::new(Vec3::ZERO, Vec3::ONE); 100];
        assert_eq!(ObjectKdTree::build(&same).depth(), 0);
    }

    #[test]
    fn mailbox_survives_nested_walks() {
        // A walk started inside a visitor gets its own stamps; the outer one
        // still visits each item once.
        let boxes: Vec<Bounds3> = (0..20)
            .map(|i| {
                Bounds3::new(
                    Vec3::new(0.0, 0.0, i as f64),
                    Vec3::new(1.0, 1.0, i as f64 + 3.0),
                )
            })
            .collect();
        let ray = Ray::new(Vec3::new(0.5, 0.5, -1.0), Vec3::Z);
        for name in ["grid", "kdtree"] {
            let a = SceneAccel::build(name, &boxes);
            let mut outer = vec![0; 20];
            a.for_each_candidate(&ray, inv(&ray), 0.0, f64::INFINITY, |i| {
                outer[i as usize] += 1;
                let mut inner = vec![0; 20];
                a.for_each_candidate(&ray, inv(&ray), 0.0, f64::INFINITY, |j| {
                    inner[j as usize] += 1;
                    f64::INFINITY
                });
                assert_eq!(inner, vec![1; 20], "{name}");
                f64::INFINITY
            });
            assert_eq!(outer, vec![1; 20], "{name}");
        }
    }
}
