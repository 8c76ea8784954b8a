//! A BVH over triangles: binned SAH build over all three axes (Wald 2007,
//! "On fast construction of SAH-based bounding volume hierarchies"), subtrees
//! built in parallel with rayon, flattened depth-first into 32-byte nodes (the
//! first child follows its parent), triangles copied into leaf order for the
//! cache, and ordered traversal with a fixed stack.

use rayon::join;

use super::{Accelerator, TraversalStats, TriHit, TriRay, TriangleMesh, WatertightRay};

/// A flattened node: inner nodes keep the second child's index in `offset` and
/// `count == 0` (the split axis in `axis`); leaves keep their first triangle and count.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct Node {
    min: [f32; 3],
    offset: u32,
    max: [f32; 3],
    count: u16,
    axis: u16,
}

/// The hierarchy with its triangles in leaf order.
#[derive(Debug, Default)]
pub struct TriangleBvh {
    nodes: Vec<Node>,
    /// Corners of each triangle, in leaf order.
    triangles: Vec<[[f32; 3]; 3]>,
    /// Original index of each triangle in leaf order.
    ids: Vec<u32>,
}

const BINS: usize = 16;
const MAX_LEAF: usize = 8;
/// Cost of a triangle test relative to a traversal step.
const INTERSECTION_COST: f32 = 1.5;
/// Subtrees larger than this are built in parallel.
const PARALLEL_THRESHOLD: usize = 4096;
/// Cost of a traversal step relative to a triangle test.
const TRAVERSAL_COST: f32 = 1.0;

#[derive(Clone, Copy)]
struct Aabb {
    lo: [f32; 3],
    hi: [f32; 3],
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: [f32::INFINITY; 3],
        hi: [f32::NEG_INFINITY; 3],
    };
    #[inline]
    fn grow(&mut self, o: &Aabb) {
        for k in 0..3 {
            self.lo[k] = self.lo[k].min(o.lo[k]);
            self.hi[k] = self.hi[k].max(o.hi[k]);
        }
    }
    #[inline]
    fn grow_point(&mut self, p: [f32; 3]) {
        for (k, &c) in p.iter().enumerate() {
            self.lo[k] = self.lo[k].min(c);
            self.hi[k] = self.hi[k].max(c);
        }
    }
    #[inline]
    fn area(&self) -> f32 {
        let d = [
            self.hi[0] - self.lo[0],
            self.hi[1] - self.lo[1],
            self.hi[2] - self.lo[2],
        ];
        if d[0] < 0.0 {
            return 0.0;
        }
        2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0])
    }
}

/// A triangle reference during the build.
#[derive(Clone, Copy)]
struct Ref {
    bounds: Aabb,
    centroid: [f32; 3],
    id: u32,
}

enum BuildNode {
    Leaf {
        bounds: Aabb,
        start: usize,
        count: usize,
    },
    Inner {
        bounds: Aabb,
        axis: usize,
        children: Box<(BuildNode, BuildNode)>,
    },
}

impl TriangleBvh {
    /// Build over every triangle of `mesh` (degenerate ones included: they are never hit).
    pub fn build(mesh: &TriangleMesh) -> TriangleBvh {
        let mut refs: Vec<Ref> = (0..mesh.indices.len())
            .map(|i| {
                let (lo, hi) = mesh.triangle_bounds(i);
                Ref {
                    bounds: Aabb { lo, hi },
                    centroid: [
                        (lo[0] + hi[0]) * 0.5,
                        (lo[1] + hi[1]) * 0.5,
                        (lo[2] + hi[2]) * 0.5,
                    ],
                    id: i as u32,
                }
            })
            .collect();
        if refs.is_empty() {
            return TriangleBvh::default();
        }
        let (bounds, cb) = bounds_of(&refs);
        let root = build_node(&mut refs, 0, bounds, cb);
        let mut bvh = TriangleBvh {
            nodes: Vec::with_capacity(2 * refs.len() / 2 + 1),
            triangles: Vec::with_capacity(refs.len()),
            ids: Vec::with_capacity(refs.len()),
        };
        bvh.flatten(&root, &refs, mesh);
        bvh
    }

    fn flatten(&mut self, node: &BuildNode, refs: &[Ref], mesh: &TriangleMesh) -> usize {
        let index = self.nodes.len();
        // Boxes grow by a few ulps, so that a triangle whose hit distance rounds below
        // another's is never culled by its box (the watertight test's t has rounding too).
        let pad = |b: &Aabb| {
            let grow =
                |x: f32, dir: f32| x + dir * (x.abs() * 4.0 * f32::EPSILON + f32::MIN_POSITIVE);
            Aabb {
                lo: b.lo.map(|x| grow(x, -1.0)),
                hi: b.hi.map(|x| grow(x, 1.0)),
            }
        };
        let node = &match node {
            BuildNode::Leaf {
                bounds,
                start,
                count,
            } => BuildNode::Leaf {
                bounds: pad(bounds),
                start: *start,
                count: *count,
            },
            BuildNode::Inner {
                bounds,
                axis,
                children,
            } => {
                let b = pad(bounds);
                return self.flatten_inner(b, *axis, children, refs, mesh, index);
            }
        };
        match node {
            BuildNode::Leaf {
                bounds,
                start,
                count,
            } => {
                self.nodes.push(Node {
                    min: bounds.lo,
                    offset: self.triangles.len() as u32,
                    max: bounds.hi,
                    count: *count as u16,
                    axis: 0,
                });
                for r in &refs[*start..*start + *count] {
                    self.triangles.push(mesh.corners(r.id as usize));
                    self.ids.push(r.id);
                }
            }
            BuildNode::Inner { .. } => unreachable!("handled above"),
        }
        index
    }

    fn flatten_inner(
        &mut self,
        bounds: Aabb,
        axis: usize,
        children: &(BuildNode, BuildNode),
        refs: &[Ref],
        mesh: &TriangleMesh,
        index: usize,
    ) -> usize {
        self.nodes.push(Node {
            min: bounds.lo,
            offset: 0,
            max: bounds.hi,
            count: 0,
            axis: axis as u16,
        });
        self.flatten(&children.0, refs, mesh);
        let right = self.flatten(&children.1, refs, mesh);
        self.nodes[index].offset = right as u32;
        index
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    #[inline]
    fn traverse(&self, ray: &TriRay, any: bool, stats: &mut TraversalStats) -> Option<TriHit> {
        if self.nodes.is_empty() {
            return None;
        }
        let d = ray.direction;
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        let o = ray.origin;
        let oi = o;
        let w = WatertightRay::new(o, d);
        let mut t_max = ray.t_max;
        let mut best: Option<TriHit> = None;
        let mut stack = [0u32; 64];
        let mut sp = 0usize;
        let (mut n_nodes, mut n_tris) = (0u64, 0u64);
        let nodes = &self.nodes[..];
        slab(&nodes[0], inv, oi, ray.t_min, t_max)?;
        let mut node = 0usize;
        loop {
            let n = &nodes[node];
            n_nodes += 1;
            if n.count > 0 {
                let s = n.offset as usize;
                let e = s + n.count as usize;
                n_tris += (e - s) as u64;
                for (k, tri) in self.triangles[s..e].iter().enumerate() {
                    if let Some((t, u, v)) = w.hit(*tri, ray.t_min, t_max) {
                        t_max = t;
                        best = Some(TriHit {
                            t,
                            triangle: self.ids[s + k],
                            u,
                            v,
                        });
                        if any {
                            stats.nodes += n_nodes;
                            stats.triangles += n_tris;
                            return best;
                        }
                    }
                }
            } else {
                // Test both children; go to the nearer, keep the farther for later.
                let (a, b) = (node + 1, n.offset as usize);
                let ta = slab(&nodes[a], inv, oi, ray.t_min, t_max);
                let tb = slab(&nodes[b], inv, oi, ray.t_min, t_max);
                match (ta, tb) {
                    (Some(x), Some(y)) => {
                        let (near, far) = if x <= y { (a, b) } else { (b, a) };
                        if sp < stack.len() {
                            stack[sp] = far as u32;
                            sp += 1;
                        }
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next node that may still hold a nearer hit.
            loop {
                if sp == 0 {
                    stats.nodes += n_nodes;
                    stats.triangles += n_tris;
                    return best;
                }
                sp -= 1;
                let c = stack[sp] as usize;
                if best.is_none() || slab(&nodes[c], inv, oi, ray.t_min, t_max).is_some() {
                    node = c;
                    break;
                }
            }
        }
    }
}

#[inline(always)]
fn fmin(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn fmax(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// The entry distance of the ray into the node's box, if it enters within `(t_min, t_max)`.
#[inline(always)]
fn slab(n: &Node, inv: [f32; 3], o: [f32; 3], t_min: f32, t_max: f32) -> Option<f32> {
    let mut t0 = t_min;
    let mut t1 = t_max;
    for k in 0..3 {
        let a = (n.min[k] - o[k]) * inv[k];
        let b = (n.max[k] - o[k]) * inv[k];
        // A NaN (0 * inf: a ray in the slab's plane) loses both comparisons, so the
        // accumulated interval, the second argument, stays.
        t0 = fmax(fmin(a, b), t0);
        t1 = fmin(fmax(a, b), t1);
    }
    // Robust against rounding (Ize 2013, "Robust BVH Ray Traversal").
    (t0 <= t1 * (1.0 + 2.0 * 3.0 * f32::EPSILON)).then_some(t0)
}

fn bounds_of(refs: &[Ref]) -> (Aabb, Aabb) {
    let mut b = Aabb::EMPTY;
    let mut c = Aabb::EMPTY;
    for r in refs {
        b.grow(&r.bounds);
        c.grow_point(r.centroid);
    }
    (b, c)
}

/// Build the subtree over `refs` (which start at `start` in the final order), given
/// their bounds `bounds` and the bounds `cb` of their centroids.
fn build_node(refs: &mut [Ref], start: usize, bounds: Aabb, cb: Aabb) -> BuildNode {
    let n = refs.len();
    let leaf = || BuildNode::Leaf {
        bounds,
        start,
        count: n,
    };
    if n <= 2 {
        return leaf();
    }
    // Binned SAH over all three axes in one pass.
    let scale: [f32; 3] = std::array::from_fn(|k| {
        let extent = cb.hi[k] - cb.lo[k];
        if extent > 0.0 {
            BINS as f32 / extent
        } else {
            0.0
        }
    });

    let mut bins = [[(Aabb::EMPTY, 0u32); BINS]; 3];
    for r in refs.iter() {
        for k in 0..3 {
            let b = (((r.centroid[k] - cb.lo[k]) * scale[k]) as usize).min(BINS - 1);
            let bin = &mut bins[k][b];
            bin.0.grow(&r.bounds);
            bin.1 += 1;
        }
    }
    let mut best = (f32::INFINITY, 0usize, 0usize);
    for (k, axis_bins) in bins.iter().enumerate() {
        if scale[k] == 0.0 {
            continue;
        }
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0u32; BINS];
        let mut acc = (Aabb::EMPTY, 0u32);
        for i in (1..BINS).rev() {
            acc.0.grow(&axis_bins[i].0);
            acc.1 += axis_bins[i].1;
            right_area[i] = acc.0.area();
            right_count[i] = acc.1;
        }
        let mut left = (Aabb::EMPTY, 0u32);
        for i in 0..BINS - 1 {
            left.0.grow(&axis_bins[i].0);
            left.1 += axis_bins[i].1;
            if left.1 == 0 || right_count[i + 1] == 0 {
                continue;
            }
            let cost =
                left.0.area() * left.1 as f32 + right_area[i + 1] * right_count[i + 1] as f32;
            if cost < best.0 {
                best = (cost, k, i);
            }
        }
    }
    let area = bounds.area().max(f32::MIN_POSITIVE);
    let leaf_cost = INTERSECTION_COST * n as f32;
    let split_cost = TRAVERSAL_COST + INTERSECTION_COST * best.0 / area;
    if best.0.is_infinite() {
        // All centroids coincide: split the list in half if it is too long for a leaf.
        if n <= MAX_LEAF {
            return leaf();
        }
        let mid = n / 2;
        let (l, r) = refs.split_at(mid);
        let (lb, lc) = bounds_of(l);
        let (rb, rc) = bounds_of(r);
        return split_at(refs, start, mid, bounds, 0, [(lb, lc), (rb, rc)]);
    }
    if n <= MAX_LEAF && leaf_cost <= split_cost {
        return leaf();
    }
    let (_, axis, bin) = best;
    let (s, lo) = (scale[axis], cb.lo[axis]);
    // Partition, gathering each side's bounds and centroid bounds on the way.
    let mut side = [(Aabb::EMPTY, Aabb::EMPTY); 2];
    let mut i = 0;
    for j in 0..n {
        let b = (((refs[j].centroid[axis] - lo) * s) as usize).min(BINS - 1);
        let left = b <= bin;
        let e = &mut side[usize::from(!left)];
        e.0.grow(&refs[j].bounds);
        e.1.grow_point(refs[j].centroid);
        if left {
            refs.swap(i, j);
            i += 1;
        }
    }
    split_at(refs, start, i, bounds, axis, side)
}

fn split_at(
    refs: &mut [Ref],
    start: usize,
    mid: usize,
    bounds: Aabb,
    axis: usize,
    side: [(Aabb, Aabb); 2],
) -> BuildNode {
    let n = refs.len();
    let (l, r) = refs.split_at_mut(mid);
    let ([lb, lc], [rb, rc]) = ([side[0].0, side[0].1], [side[1].0, side[1].1]);
    let (left, right) = if n > PARALLEL_THRESHOLD {
        join(
            || build_node(l, start, lb, lc),
            || build_node(r, start + mid, rb, rc),
        )
    } else {
        (
            build_node(l, start, lb, lc),
            build_node(r, start + mid, rb, rc),
        )
    };
    BuildNode::Inner {
        bounds,
        axis,
        children: Box::new((left, right)),
    }
}

impl Accelerator for TriangleBvh {
    fn intersect(
        &self,
        _mesh: &TriangleMesh,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit> {
        self.traverse(ray, false, stats)
    }
    fn occluded(&self, _mesh: &TriangleMesh, ray: &TriRay, stats: &mut TraversalStats) -> bool {
        self.traverse(ray, true, stats).is_some()
    }
    fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.nodes.len() * std::mem::size_of::<Node>()
            + self.triangles.len() * std::mem::size_of::<[[f32; 3]; 3]>()
            + self.ids.len() * 4
    }
    fn name(&self) -> &'static str {
        "bvh"
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{check_against_brute_force, rays, soup};
    use super::*;

    fn build(mesh: &TriangleMesh) -> Box<dyn Accelerator> {
        Box::new(TriangleBvh::build(mesh))
    }

    /// The scenarios the grid and the kd-tree are held to (see grid.rs).
    #[test]
    fn shared_scenarios() {
        use super::super::grid::test_scenes::*;
        soup_random(&build);
        soup_axial(&build);
        soup_edges(&build);
        closed_from_inside(&build);
        grazing(&build);
        empty_and_tiny(&build);
        flat_and_degenerate(&build);
    }

    #[test]
    fn nearest_hit_equals_brute_force() {
        for (n, seed) in [(0usize, 1u64), (1, 2), (7, 3), (3000, 4)] {
            let mesh = soup(n, seed);
            let bvh = TriangleBvh::build(&mesh);
            check_against_brute_force(&bvh, &mesh, &rays(2000, seed + 100));
        }
    }

    #[test]
    fn axis_aligned_rays_and_coincident_centroids() {
        // Many identical triangles (all centroids equal) and rays along the axes.
        let mut mesh = TriangleMesh::default();
        for i in 0..100 {
            let z = i as f32 * 0.0;
            let b = mesh.positions.len() as u32;
            mesh.positions
                .extend([[0.0, 0.0, z], [1.0, 0.0, z], [0.0, 1.0, z]]);
            mesh.indices.push([b, b + 1, b + 2]);
        }
        let bvh = TriangleBvh::build(&mesh);
        let mut st = TraversalStats::default();
        let ray = TriRay {
            origin: [0.25, 0.25, -1.0],
            direction: [0.0, 0.0, 1.0],
            t_min: 0.0,
            t_max: f32::INFINITY,
        };
        assert_eq!(bvh.intersect(&mesh, &ray, &mut st).map(|h| h.t), Some(1.0));
        let miss = TriRay {
            origin: [0.25, -1.0, 0.5],
            direction: [0.0, 1.0, 0.0],
            ..ray
        };
        assert!(bvh.intersect(&mesh, &miss, &mut st).is_none());
    }
}
