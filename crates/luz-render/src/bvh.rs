//! A bounding volume hierarchy over items given by their bounds: binned SAH
//! build (Wald 2007, "On fast construction of SAH-based bounding volume
//! hierarchies"), flattened depth-first nodes, ordered traversal with a fixed
//! stack. Used for the scene's objects and inside each mesh.

use luz_math::{Bounds3, Ray, Vec3};

/// A flattened node: an inner node's first child follows it, the second is at `offset`;
/// a leaf covers `count` items from `offset` in the item order.
#[derive(Clone, Copy, Debug)]
struct Node {
    min: [f64; 3],
    max: [f64; 3],
    offset: u32,
    count: u16,
    axis: u8,
}

/// The hierarchy.
#[derive(Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Item indices in leaf order.
    pub items: Vec<u32>,
}

const BINS: usize = 16;
const MAX_LEAF: usize = 4;

impl Bvh {
    /// Build over `bounds` (one box per item; all must be finite).
    pub fn build(bounds: &[Bounds3]) -> Bvh {
        let mut refs: Vec<(u32, Bounds3, Vec3)> = bounds
            .iter()
            .enumerate()
            .map(|(i, b)| (i as u32, *b, b.centroid()))
            .collect();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * bounds.len().max(1)),
            items: Vec::with_capacity(bounds.len()),
        };
        if !refs.is_empty() {
            bvh.build_recursive(&mut refs);
        }
        bvh
    }

    /// Bounds of everything.
    pub fn bounds(&self) -> Bounds3 {
        self.nodes.first().map_or(Bounds3::EMPTY, |n| Bounds3 {
            min: Vec3::new(n.min[0], n.min[1], n.min[2]),
            max: Vec3::new(n.max[0], n.max[1], n.max[2]),
        })
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes used by the nodes and the item list.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + std::mem::size_of::<Node>() * self.nodes.len()
            + std::mem::size_of::<u32>() * self.items.len()
    }

    fn build_recursive(&mut self, refs: &mut [(u32, Bounds3, Vec3)]) -> usize {
        let bounds = refs.iter().fold(Bounds3::EMPTY, |b, r| b.union(&r.1));
        let index = self.nodes.len();
        self.nodes.push(Node {
            min: [bounds.min.x, bounds.min.y, bounds.min.z],
            max: [bounds.max.x, bounds.max.y, bounds.max.z],
            offset: 0,
            count: 0,
            axis: 0,
        });
        let make_leaf = |bvh: &mut Bvh, refs: &[(u32, Bounds3, Vec3)]| {
            bvh.nodes[index].offset = bvh.items.len() as u32;
            bvh.nodes[index].count = refs.len() as u16;
            bvh.items.extend(refs.iter().map(|r| r.0));
        };
        if refs.len() <= MAX_LEAF {
            make_leaf(self, refs);
            return index;
        }
        let cb = refs.iter().fold(Bounds3::EMPTY, |b, r| b.include(r.2));
        let axis = cb.diagonal().max_dimension();
        let (lo, hi) = (cb.min[axis], cb.max[axis]);
        let mid = if hi - lo <= 0.0 {
            // All centroids equal: split in the middle of the list.
            refs.len() / 2
        } else {
            // Binned SAH.
            let mut bins = [(Bounds3::EMPTY, 0usize); BINS];
            let scale = BINS as f64 / (hi - lo);
            let bin_of = |c: f64| (((c - lo) * scale) as usize).min(BINS - 1);
            for r in refs.iter() {
                let b = &mut bins[bin_of(r.2[axis])];
                b.0 = b.0.union(&r.1);
                b.1 += 1;
            }
            let mut best = (f64::INFINITY, 0usize);
            let mut right_area = [0.0; BINS];
            let mut right_count = [0usize; BINS];
            let mut acc = (Bounds3::EMPTY, 0usize);
            for i in (1..BINS).rev() {
                acc.0 = acc.0.union(&bins[i].0);
                acc.1 += bins[i].1;
                right_area[i] = acc.0.surface_area();
                right_count[i] = acc.1;
            }
            let mut left = (Bounds3::EMPTY, 0usize);
            for i in 0..BINS - 1 {
                left.0 = left.0.union(&bins[i].0);
                left.1 += bins[i].1;
                if left.1 == 0 || right_count[i + 1] == 0 {
                    continue;
                }
                let cost = left.0.surface_area() * left.1 as f64
                    + right_area[i + 1] * right_count[i + 1] as f64;
                if cost < best.0 {
                    best = (cost, i);
                }
            }
            let leaf_cost = bounds.surface_area() * refs.len() as f64;
            if refs.len() <= 16 && best.0 >= leaf_cost {
                make_leaf(self, refs);
                return index;
            }
            let split = best.1;
            let mut i = 0;
            for j in 0..refs.len() {
                if bin_of(refs[j].2[axis]) <= split {
                    refs.swap(i, j);
                    i += 1;
                }
            }
            if i == 0 || i == refs.len() {
                refs.len() / 2
            } else {
                i
            }
        };
        if mid == refs.len() / 2 && (hi - lo) <= 0.0 && refs.len() > u16::MAX as usize {
            // Degenerate but huge: still split.
        }
        let (l, r) = refs.split_at_mut(mid);
        self.build_recursive(l);
        let right = self.build_recursive(r);
        self.nodes[index].offset = right as u32;
        self.nodes[index].axis = axis as u8;
        index
    }

    /// Visit items whose leaf boxes the ray enters, nearest nodes first. The
    /// visitor returns the current `t_max` (smaller after a hit) to prune the rest.
    #[inline]
    pub fn for_each_candidate(
        &self,
        ray: &Ray,
        inv_dir: Vec3,
        t_min: f64,
        mut t_max: f64,
        mut visit: impl FnMut(u32) -> f64,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let neg = [inv_dir.x < 0.0, inv_dir.y < 0.0, inv_dir.z < 0.0];
        let mut stack = [0u32; 64];
        // Where a tree deeper than the stack puts the rest (more recent than
        // all of the stack, so taken first): never allocated for the usual trees.
        let mut spill: Vec<u32> = Vec::new();
        let mut sp = 0usize;
        let mut node = 0usize;
        let mut visited = 0u64;
        loop {
            let n = &self.nodes[node];
            visited += 1;
            if slab(n, ray, inv_dir, t_min, t_max) {
                if n.count > 0 {
                    let s = n.offset as usize;
                    for &item in &self.items[s..s + n.count as usize] {
                        t_max = visit(item).min(t_max);
                    }
                } else {
                    // Near child first.
                    let (near, far) = if neg[n.axis as usize] {
                        (n.offset as usize, node as u32 + 1)
                    } else {
                        (node + 1, n.offset)
                    };
                    if sp < stack.len() {
                        stack[sp] = far;
                        sp += 1;
                    } else {
                        spill.push(far);
                    }
                    node = near;
                    continue;
                }
            }
            if let Some(far) = spill.pop() {
                node = far as usize;
                continue;
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
        crate::accel::count_work(visited, 0);
    }
}

impl Bvh {
    /// Visit the items of the leaves whose boxes `overlaps` (given a node's
    /// lower and upper corners) accepts, descending only into accepted nodes;
    /// `visit` returns false to stop.
    pub fn for_each_overlapping(
        &self,
        overlaps: impl Fn(&[f64; 3], &[f64; 3]) -> bool,
        mut visit: impl FnMut(u32) -> bool,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 64];
        // As in `for_each_candidate`: a deeper tree spills into a list.
        let mut spill: Vec<u32> = Vec::new();
        let mut sp = 0usize;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if overlaps(&n.min, &n.max) {
                if n.count > 0 {
                    let s = n.offset as usize;
                    for &item in &self.items[s..s + n.count as usize] {
                        if !visit(item) {
                            return;
                        }
                    }
                } else {
                    if sp < stack.len() {
                        stack[sp] = n.offset;
                        sp += 1;
                    } else {
                        spill.push(n.offset);
                    }
                    node += 1;
                    continue;
                }
            }
            if let Some(far) = spill.pop() {
                node = far as usize;
                continue;
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
    }

    /// Visit the items whose leaf boxes hold the point `p` (in leaf order).
    pub fn for_each_containing(&self, p: Vec3, mut visit: impl FnMut(u32)) {
        self.for_each_overlapping(
            |lo, hi| (0..3).all(|a| lo[a] <= p[a] && p[a] <= hi[a]),
            |i| {
                visit(i);
                true
            },
        )
    }
}

#[inline]
fn slab(n: &Node, ray: &Ray, inv: Vec3, t_min: f64, t_max: f64) -> bool {
    let mut t0 = t_min;
    let mut t1 = t_max;
    for a in 0..3 {
        let o = ray.origin[a];
        let i = inv[a];
        let ta = (n.min[a] - o) * i;
        let tb = (n.max[a] - o) * i;
        // Ordered by the sign of the inverse: NaN from 0 * inf (ray in a slab
        // plane) then fails both tests and keeps the interval, for a -0
        // component too (comparing `ta > tb` would make an infinite `ta` the near end).
        let (ta, tb) = if i >= 0.0 { (ta, tb) } else { (tb, ta) };
        if ta > t0 {
            t0 = ta;
        }
        if tb < t1 {
            t1 = tb;
        }
    }
    t0 <= t1 * (1.0 + 2.0 * f64::EPSILON * 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tree_deeper_than_the_stack_still_finds_every_box() {
        // Boxes at x = 2^i: the binned split peels off a few at a time, so
        // the tree is far deeper than the traversal stack.
        let b: Vec<Bounds3> = (0..300)
            .map(|i| {
                let x = 2f64.powi(i);
                Bounds3::new(Vec3::new(x, -1.0, -1.0), Vec3::new(x * 1.5, 1.0, 1.0))
            })
            .collect();
        let bvh = Bvh::build(&b);
        let ray = Ray::new(Vec3::new(0.0, 0.0, 0.0), Vec3::X);
        let inv = Vec3::ONE.div_elem(ray.direction);
        let mut seen = Vec::new();
        bvh.for_each_candidate(&ray, inv, 0.0, f64::INFINITY, |i| {
            seen.push(i);
            f64::INFINITY
        });
        seen.sort_unstable();
        assert_eq!(seen, (0..300).collect::<Vec<u32>>());
        let mut all = Vec::new();
        bvh.for_each_overlapping(
            |_, _| true,
            |i| {
                all.push(i);
                true
            },
        );
        all.sort_unstable();
        assert_eq!(all, (0..300).collect::<Vec<u32>>());
        let mut holding = Vec::new();
        bvh.for_each_containing(Vec3::new(2f64.powi(250) * 1.2, 0.0, 0.0), |i| {
            holding.push(i)
        });
        // The items of the leaf whose box holds the point (a leaf holds at
        // most 16): box 250's among them.
        assert!(
            holding.contains(&250) && holding.len() <= MAX_LEAF,
            "{holding:?}"
        );
    }

    #[test]
    fn finds_every_box_a_ray_crosses() {
        // 1000 unit boxes on a line; a ray along it sees all, a parallel ray outside none.
        let b: Vec<Bounds3> = (0..1000)
            .map(|i| {
                Bounds3::new(
                    Vec3::new(i as f64 * 2.0, 0.0, 0.0),
                    Vec3::new(i as f64 * 2.0 + 1.0, 1.0, 1.0),
                )
            })
            .collect();
        let bvh = Bvh::build(&b);
        let ray = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::X);
        let mut seen = Vec::new();
        bvh.for_each_candidate(
            &ray,
            Vec3::ONE.div_elem(ray.direction),
            0.0,
            f64::INFINITY,
            |i| {
                seen.push(i);
                f64::INFINITY
            },
        );
        seen.sort();
        assert_eq!(seen, (0..1000).collect::<Vec<u32>>());
        let ray = Ray::new(Vec3::new(-1.0, 2.5, 0.5), Vec3::X);
        let mut n = 0;
        bvh.for_each_candidate(
            &ray,
            Vec3::ONE.div_elem(ray.direction),
            0.0,
            f64::INFINITY,
            |_| {
                n += 1;
                f64::INFINITY
            },
        );
        assert_eq!(n, 0);
    }

    #[test]
    fn rays_in_a_face_plane_with_negative_zero_components() {
        // Along the face x = 1 of a unit box, direction (-0, -0, -1): 1 / -0 is
        // -inf, (1 - 1) * -inf is NaN, and the box must still be found.
        let b = [Bounds3::new(Vec3::ZERO, Vec3::ONE)];
        let bvh = Bvh::build(&b);
        for o in [Vec3::new(1.0, 0.5, 5.0), Vec3::new(0.0, 1.0, 5.0)] {
            let ray = Ray::new(o, -Vec3::Z);
            let mut n = 0;
            bvh.for_each_candidate(
                &ray,
                Vec3::ONE.div_elem(ray.direction),
                0.0,
                f64::INFINITY,
                |_| {
                    n += 1;
                    f64::INFINITY
                },
            );
            assert_eq!(n, 1, "{o:?}");
        }
    }
}
