//! A kd-tree over a triangle mesh: SAH splits with "perfect splits" (Wald and
//! Havran 2006, "On building fast kd-trees for ray tracing, and on doing that
//! in O(N log² N)"), 8-byte flattened nodes, and pbrt-v3's front-to-back
//! traversal with a fixed stack (KdTreeAccel).
//!
//! Build: a node's triangles carry the bounds of their part inside the node's
//! box (the triangle clipped to the box, so a straddling triangle only claims
//! the space it covers). Split candidates are those bounds' ends, swept in
//! sorted order for small nodes and counted in bins for large ones; costs are
//! `TRAVERSAL_COST + INTERSECT_COST * (A_l N_l + A_r N_r) / A`, less
//! `EMPTY_BONUS` when one side is empty, and a node stays a leaf when that does
//! not beat `INTERSECT_COST * N` or at depth `8 + 1.3 log2 N`.
//!
//! Robustness as for the grid (see [`super::grid`]): the bounds are grown by
//! a margin `eps`, a triangle goes to every child whose box it comes within
//! `eps` of, so that the traversal's rounding never loses a hit and the answer
//! is the one of [`super::brute_force`].

use super::grid::{mesh_bounds, robust_margin, Mailbox, RaySetup};
use super::{Accelerator, TraversalStats, TriHit, TriRay, TriangleMesh, WatertightRay};

/// SAH cost of stepping through an inner node.
const TRAVERSAL_COST: f32 = 1.0;
/// SAH cost of one triangle test.
const INTERSECT_COST: f32 = 1.5;
/// Fraction of the cost saved by a split with an empty side.
const EMPTY_BONUS: f32 = 0.2;
/// Nodes with more triangles choose their split from bins.
const EXACT_MAX: usize = 256;
/// Bins per axis for large nodes.
const BINS: usize = 64;
/// Nodes with more triangles build their children in parallel.
const PARALLEL_MIN: usize = 2048;
/// Deepest tree (the traversal stack holds one entry per level).
const MAX_DEPTH: u32 = 60;
const STACK: usize = MAX_DEPTH as usize + 1;

/// A flattened node of 8 bytes. Inner: `bits = above << 2 | axis` with the
/// split position in `split`; the child below the split follows the node, the
/// one above is at index `above`. Leaf: `bits = count << 2 | 3`, and `split`'s
/// bits hold the triangle (one triangle) or the offset of the list in `items`.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct KdNode {
    split: f32,
    bits: u32,
}

const LEAF: u32 = 3;

/// A kd-tree over a mesh's triangles.
#[derive(Clone, Debug)]
pub struct KdTree {
    nodes: Vec<KdNode>,
    /// Triangle lists of the leaves with more than one triangle.
    items: Vec<u32>,
    /// Root box, grown by the margin.
    lo: [f32; 3],
    hi: [f32; 3],
}

/// A triangle in a node during the build, with the bounds of its part within
/// the node's box (grown by the margin).
#[derive(Clone, Copy, Debug)]
struct Ref {
    tri: u32,
    lo: [f32; 3],
    hi: [f32; 3],
}

struct Ctx<'a> {
    mesh: &'a TriangleMesh,
    eps: f32,
    max_depth: u32,
}

impl KdTree {
    /// Build over all triangles of `mesh`.
    pub fn build(mesh: &TriangleMesh) -> KdTree {
        let n = mesh.indices.len();
        assert!(n < (1 << 30), "too many triangles for a kd-tree");
        let Some((lo, hi)) = mesh_bounds(mesh) else {
            return KdTree {
                nodes: Vec::new(),
                items: Vec::new(),
                lo: [0.0; 3],
                hi: [0.0; 3],
            };
        };
        let eps = robust_margin(lo, hi);
        let ctx = Ctx {
            mesh,
            eps,
            max_depth: ((8.0 + 1.3 * (n as f64).log2()).round() as u32).min(MAX_DEPTH),
        };
        let refs: Vec<Ref> = (0..n)
            .map(|t| {
                let (lo, hi) = mesh.triangle_bounds(t);
                Ref {
                    tri: t as u32,
                    lo,
                    hi,
                }
            })
            .collect();
        let mut out = Sub::default();
        build_into(&ctx, refs, lo, hi, 0, &mut out);
        assert!(out.nodes.len() < (1 << 30) && out.items.len() <= u32::MAX as usize);
        out.nodes.shrink_to_fit();
        out.items.shrink_to_fit();
        KdTree {
            nodes: out.nodes,
            items: out.items,
            lo: lo.map(|x| x - eps),
            hi: hi.map(|x| x + eps),
        }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Front-to-back traversal; with `ANY`, the first hit in range.
    #[inline(always)]
    fn traverse<const ANY: bool>(
        &self,
        mesh: &TriangleMesh,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit> {
        if self.nodes.is_empty() {
            return None;
        }
        let o = ray.origin;
        let setup = RaySetup::new(ray)?;
        let (mut t_lo, mut t_hi) = setup.clip(o, self.lo, self.hi, ray.t_min, ray.t_max)?;
        let w = WatertightRay::new(o, ray.direction);
        let mut mailbox = Mailbox::new();
        let mut stack = [(0u32, 0.0f32, 0.0f32); STACK];
        let mut sp = 0usize;
        let mut node = 0usize;
        let mut best: Option<TriHit> = None;
        loop {
            stats.nodes += 1;
            let n = self.nodes[node];
            let kind = n.bits & 3;
            if kind != LEAF {
                let a = kind as usize;
                let below = node + 1;
                let above = (n.bits >> 2) as usize;
                if !setup.moving[a] {
                    // Parallel to the plane: the side of the origin (a triangle
                    // touching the plane is on both sides).
                    node = if o[a] <= n.split { below } else { above };
                    continue;
                }
                let t_plane = (n.split - o[a]) * setup.inv[a];
                let (near, far) = if setup.inv[a] > 0.0 {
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

            let count = (n.bits >> 2) as usize;
            let first = n.split.to_bits();
            let tris = if count == 1 {
                std::slice::from_ref(&first)
            } else {
                &self.items[first as usize..first as usize + count]
            };
            for &tri in tris {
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
            // Nodes still on the stack lie beyond this leaf.
            if best.is_some_and(|b| b.t <= t_hi) || sp == 0 {
                return best;
            }
            sp -= 1;
            let (next, lo, hi) = stack[sp];
            node = next as usize;
            t_lo = lo;
            t_hi = hi;
        }
    }
}

impl Accelerator for KdTree {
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
            + std::mem::size_of::<KdNode>() * self.nodes.len()
            + std::mem::size_of::<u32>() * self.items.len()
    }

    fn name(&self) -> &'static str {
        "kdtree"
    }
}

/// Nodes and leaf lists of a subtree, in depth-first order, child and list
/// offsets relative to its start.
#[derive(Default)]
struct Sub {
    nodes: Vec<KdNode>,
    items: Vec<u32>,
}

impl Sub {
    fn push_leaf(&mut self, refs: &[Ref]) {
        let count = refs.len() as u32;
        let first = match refs {
            [] => 0,
            [r] => r.tri,
            _ => {
                self.items.extend(refs.iter().map(|r| r.tri));
                (self.items.len() - refs.len()) as u32
            }
        };
        self.nodes.push(KdNode {
            split: f32::from_bits(first),
            bits: count << 2 | LEAF,
        });
    }

    /// Append a subtree built on its own.
    fn append(&mut self, sub: Sub) {
        let (base_nodes, base_items) = (self.nodes.len() as u32, self.items.len() as u32);
        self.nodes.extend(sub.nodes.into_iter().map(|mut n| {
            if n.bits & 3 != LEAF {
                n.bits += base_nodes << 2;
            } else if n.bits >> 2 >= 2 {
                n.split = f32::from_bits(n.split.to_bits() + base_items);
            }
            n
        }));
        self.items.extend_from_slice(&sub.items);
    }
}

/// Build the subtree of a node with box `[lo, hi]` onto `out`.
fn build_into(ctx: &Ctx, refs: Vec<Ref>, lo: [f32; 3], hi: [f32; 3], depth: u32, out: &mut Sub) {
    let n = refs.len();
    let split = if n <= 1 || depth >= ctx.max_depth {
        None
    } else {
        find_split(ctx, &refs, lo, hi).filter(|&(_, _, cost)| cost < INTERSECT_COST * n as f32)
    };
    let Some((axis, split, _)) = split else {
        out.push_leaf(&refs);
        return;
    };
    let (below, above) = partition(ctx, refs, lo, hi, axis, split);
    let mut hi_below = hi;
    hi_below[axis] = split;
    let mut lo_above = lo;
    lo_above[axis] = split;
    let me = out.nodes.len();
    out.nodes.push(KdNode { split, bits: 0 });
    if n >= PARALLEL_MIN {
        let (b, a) = rayon::join(
            || {
                let mut s = Sub::default();
                build_into(ctx, below, lo, hi_below, depth + 1, &mut s);
                s
            },
            || {
                let mut s = Sub::default();
                build_into(ctx, above, lo_above, hi, depth + 1, &mut s);
                s
            },
        );
        out.append(b);
        out.nodes[me].bits = (out.nodes.len() as u32) << 2 | axis as u32;
        out.append(a);
    } else {
        build_into(ctx, below, lo, hi_below, depth + 1, out);
        out.nodes[me].bits = (out.nodes.len() as u32) << 2 | axis as u32;
        build_into(ctx, above, lo_above, hi, depth + 1, out);
    }
}

/// A ref's extent on an axis as the split sees it: grown by the margin. A ref
/// goes below a split `s` when its low end is below `s`, above when its high
/// end is above.
#[inline(always)]
fn ends(r: &Ref, a: usize, eps: f32) -> (f32, f32) {
    (r.lo[a] - eps, r.hi[a] + eps)
}

/// The cheapest split of a node: (axis, position, SAH cost).
fn find_split(ctx: &Ctx, refs: &[Ref], lo: [f32; 3], hi: [f32; 3]) -> Option<(usize, f32, f32)> {
    let n = refs.len();
    let ext = [0, 1, 2].map(|a| hi[a] - lo[a]);
    let area = ext[0] * ext[1] + ext[1] * ext[2] + ext[2] * ext[0];
    // (Bounds are finite: the mesh's positions are.)
    if area <= 0.0 {
        return None;
    }
    let inv_area = 1.0 / area;
    let mut best: Option<(usize, f32, f32)> = None;
    let (mut starts, mut stops) = if n <= EXACT_MAX {
        (Vec::with_capacity(n), Vec::with_capacity(n))
    } else {
        (Vec::new(), Vec::new())
    };
    for a in 0..3 {
        if ext[a] <= 0.0 {
            continue;
        }
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let cross = ext[b] * ext[c];
        let perimeter = ext[b] + ext[c];
        let mut consider = |s: f32, nl: usize, nr: usize| {
            if !(s > lo[a] && s < hi[a]) {
                return;
            }
            let area_l = cross + (s - lo[a]) * perimeter;
            let area_r = cross + (hi[a] - s) * perimeter;
            let bonus = if nl == 0 || nr == 0 {
                1.0 - EMPTY_BONUS
            } else {
                1.0
            };
            let cost = TRAVERSAL_COST
                + INTERSECT_COST * bonus * (area_l * nl as f32 + area_r * nr as f32) * inv_area;
            if best.is_none_or(|(_, _, c)| cost < c) {
                best = Some((a, s, cost));
            }
        };
        if n <= EXACT_MAX {
            // Sweep the sorted low and high ends together; at one position,
            // the refs ending there are not above it, those starting there
            // are not below.
            starts.clear();
            stops.clear();
            for r in refs {
                let (l, h) = ends(r, a, ctx.eps);
                starts.push(sort_key(l));
                stops.push(sort_key(h));
            }
            starts.sort_unstable();
            stops.sort_unstable();
            let (mut i, mut j) = (0, 0);
            while i < n || j < n {
                let key = starts
                    .get(i)
                    .copied()
                    .unwrap_or(u32::MAX)
                    .min(stops.get(j).copied().unwrap_or(u32::MAX));
                while j < n && stops[j] == key {
                    j += 1;
                }
                consider(from_sort_key(key), i, n - j);
                while i < n && starts[i] == key {
                    i += 1;
                }
            }
        } else {
            let mut starts = [0usize; BINS];
            let mut stops = [0usize; BINS];
            let scale = BINS as f32 / ext[a];
            let bin = |x: f32| (((x - lo[a]) * scale) as i64).clamp(0, BINS as i64 - 1) as usize;
            for r in refs {
                let (l, h) = ends(r, a, ctx.eps);
                starts[bin(l)] += 1;
                stops[bin(h)] += 1;
            }
            let (mut nl, mut gone) = (0, 0);
            for k in 1..BINS {
                nl += starts[k - 1];
                gone += stops[k - 1];
                consider(lo[a] + k as f32 * (ext[a] / BINS as f32), nl, n - gone);
            }
        }
    }
    best
}

/// An order-preserving map of `f32` to `u32` (-0 as +0).
#[inline(always)]
fn sort_key(x: f32) -> u32 {
    let b = (x + 0.0).to_bits();
    if b >> 31 == 1 {
        !b
    } else {
        b | 0x8000_0000
    }
}

#[inline(always)]
fn from_sort_key(k: u32) -> f32 {
    f32::from_bits(if k >> 31 == 1 { k & 0x7fff_ffff } else { !k })
}

/// Split a node's refs at `s` on `axis`. Refs that straddle the split are
/// clipped to each child's box (grown by the margin) and dropped from a child
/// they miss.
fn partition(
    ctx: &Ctx,
    mut refs: Vec<Ref>,
    lo: [f32; 3],
    hi: [f32; 3],
    axis: usize,
    s: f32,
) -> (Vec<Ref>, Vec<Ref>) {
    let eps = ctx.eps as f64;
    let node_lo = lo.map(|x| x as f64 - eps);
    let node_hi = hi.map(|x| x as f64 + eps);
    // The refs below stay in `refs`, compacted in place; those above are copied.
    let n_above = refs.iter().filter(|r| ends(r, axis, ctx.eps).1 > s).count();
    let mut above = Vec::with_capacity(n_above);
    let mut kept = 0;
    for i in 0..refs.len() {
        let r = refs[i];
        let (l, h) = ends(&r, axis, ctx.eps);
        match (l < s, h > s) {
            (true, false) => {
                refs[kept] = r;
                kept += 1;
            }
            (false, true) => above.push(r),
            _ => {
                let (b, a) = clip_split(
                    ctx.mesh.corners(r.tri as usize),
                    node_lo,
                    node_hi,
                    axis,
                    s,
                    eps,
                );
                if let Some((lo, hi)) = b {
                    refs[kept] = Ref { tri: r.tri, lo, hi };
                    kept += 1;
                }
                if let Some((lo, hi)) = a {
                    above.push(Ref { tri: r.tri, lo, hi });
                }
            }
        }
    }
    refs.truncate(kept);
    (refs, above)
}

/// A box as (min, max).
type Bounds = ([f32; 3], [f32; 3]);

/// Bounds of the parts of a triangle inside the box `[lo, hi]` below
/// `s + eps` and above `s - eps` on `axis` (Sutherland–Hodgman in `f64`),
/// rounded outwards to `f32`; None for a part that is empty.
fn clip_split(
    tri: [[f32; 3]; 3],
    lo: [f64; 3],
    hi: [f64; 3],
    axis: usize,
    s: f32,
    eps: f64,
) -> (Option<Bounds>, Option<Bounds>) {
    let mut poly = Poly::new(tri);
    for a in 0..3 {
        poly.clip(a, lo[a], false);
        poly.clip(a, hi[a], true);
    }
    let (mut hi_below, mut lo_above) = (hi, lo);
    hi_below[axis] = s as f64 + eps;
    lo_above[axis] = s as f64 - eps;
    let below = {
        let mut p = poly.clone();
        p.clip(axis, hi_below[axis], true);
        p.bounds(lo, hi_below)
    };
    poly.clip(axis, lo_above[axis], false);
    (below, poly.bounds(lo_above, hi))
}

/// Bounds of the part of a triangle inside a box, as [`clip_split`].
#[cfg(test)]
fn clip_bounds(tri: [[f32; 3]; 3], lo: [f64; 3], hi: [f64; 3]) -> Option<Bounds> {
    let mut poly = Poly::new(tri);
    for a in 0..3 {
        poly.clip(a, lo[a], false);
        poly.clip(a, hi[a], true);
    }
    poly.bounds(lo, hi)
}

/// A convex polygon: a triangle clipped by planes. Each plane adds at most
/// one corner (10 after 7 planes); should rounding make more, a clip is
/// skipped, which leaves a larger polygon and, clamped to the box, larger
/// bounds: safe.
#[derive(Clone)]
struct Poly {
    p: [[f64; 3]; POLY_MAX],
    len: usize,
}

const POLY_MAX: usize = 24;

impl Poly {
    fn new(tri: [[f32; 3]; 3]) -> Poly {
        let mut p = [[0.0; 3]; POLY_MAX];
        for (q, t) in p.iter_mut().zip(tri) {
            *q = t.map(f64::from);
        }
        Poly { p, len: 3 }
    }

    /// Keep the part with `x[a] <= plane` (`keep_below`) or `x[a] >= plane`.
    #[inline]
    fn clip(&mut self, a: usize, plane: f64, keep_below: bool) {
        let len = self.len;
        if 2 * len > POLY_MAX {
            return;
        }
        let inside = |p: &[f64; 3]| {
            if keep_below {
                p[a] <= plane
            } else {
                p[a] >= plane
            }
        };
        let n_in = self.p[..len].iter().filter(|p| inside(p)).count();
        if n_in == len {
            return;
        }
        if n_in == 0 {
            self.len = 0;
            return;
        }
        let mut out = [[0.0f64; 3]; POLY_MAX];
        let mut m = 0;
        for i in 0..len {
            let p = self.p[i];
            let q = self.p[if i + 1 == len { 0 } else { i + 1 }];
            let (pin, qin) = (inside(&p), inside(&q));
            if pin {
                out[m] = p;
                m += 1;
            }
            if pin != qin {
                let t = (plane - p[a]) / (q[a] - p[a]);
                let mut x = [0, 1, 2].map(|k| p[k] + t * (q[k] - p[k]));
                x[a] = plane;
                out[m] = x;
                m += 1;
            }
        }
        self.p = out;
        self.len = m;
    }

    /// Bounds (clamped to the box), rounded outwards; None when empty.
    fn bounds(&self, lo: [f64; 3], hi: [f64; 3]) -> Option<Bounds> {
        if self.len == 0 {
            return None;
        }
        let mut blo = [f64::INFINITY; 3];
        let mut bhi = [f64::NEG_INFINITY; 3];
        for p in &self.p[..self.len] {
            for k in 0..3 {
                blo[k] = blo[k].min(p[k]);
                bhi[k] = bhi[k].max(p[k]);
            }
        }
        Some((
            [0, 1, 2].map(|k| round_down(blo[k].max(lo[k]))),
            [0, 1, 2].map(|k| round_up(bhi[k].min(hi[k]))),
        ))
    }
}

#[inline(always)]
fn round_down(x: f64) -> f32 {
    let y = x as f32;
    if y as f64 > x {
        y.next_down()
    } else {
        y
    }
}

#[inline(always)]
fn round_up(x: f64) -> f32 {
    let y = x as f32;
    if (y as f64) < x {
        y.next_up()
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::super::grid::test_scenes::*;
    use super::super::test_support::{check_against_brute_force, rays, soup};
    use super::*;

    fn build(mesh: &TriangleMesh) -> Box<dyn Accelerator> {
        Box::new(KdTree::build(mesh))
    }

    #[test]
    fn node_is_8_bytes() {
        assert_eq!(std::mem::size_of::<KdNode>(), 8);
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

    /// Many copies of one triangle and many triangles meeting at a point.
    #[test]
    fn coincident_triangles() {
        let mut mesh = TriangleMesh::default();
        for i in 0..300 {
            let base = mesh.positions.len() as u32;
            let a = i as f32 * 0.021;
            mesh.positions
                .extend([[0.0, 0.0, 0.0], [a.cos(), a.sin(), 0.3], [0.2, 0.1, 0.9]]);
            mesh.indices.push([base, base + 1, base + 2]);
            mesh.indices.push([base, base + 1, base + 2]);
        }
        let tree = KdTree::build(&mesh);
        check_against_brute_force(&tree, &mesh, &rays(2000, 40));
    }

    /// Rays in the split planes and through points on them.
    #[test]
    fn rays_on_split_planes() {
        use super::super::test_support::Rng;
        let mesh = soup(4000, 42);
        let tree = KdTree::build(&mesh);
        let planes: Vec<(usize, f32)> = tree
            .nodes
            .iter()
            .filter(|n| n.bits & 3 != LEAF)
            .map(|n| ((n.bits & 3) as usize, n.split))
            .collect();
        let mut r = Rng(43);
        let mut rays = Vec::new();
        for i in 0..4000 {
            let (a, s) = planes[(r.next_f32() * planes.len() as f32) as usize % planes.len()];
            let mut o = [0.0f32; 3].map(|_| r.next_f32() * 2.4 - 1.2);
            o[a] = s;
            let mut d = [r.next_f32() - 0.5, r.next_f32() - 0.5, r.next_f32() - 0.5];
            if i % 2 == 0 {
                d[a] = 0.0;
            }
            if i % 6 == 0 {
                d[(a + 1) % 3] = 0.0;
            }
            rays.push(TriRay {
                origin: o,
                direction: d,
                t_min: 0.0,
                t_max: f32::INFINITY,
            });
        }
        check_against_brute_force(&tree, &mesh, &rays);
    }

    #[test]
    fn sort_keys_keep_order() {
        let xs = [
            f32::NEG_INFINITY,
            -3.5,
            -1e-30,
            -0.0,
            0.0,
            1e-30,
            2.0,
            f32::INFINITY,
        ];
        for w in xs.windows(2) {
            assert!(sort_key(w[0]) <= sort_key(w[1]));
            assert_eq!(from_sort_key(sort_key(w[1])), w[1]);
        }
    }

    #[test]
    fn clipping_is_tight() {
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        // The box [0.5, 1]^2 holds just the corner (0.5, 0.5) of the triangle.
        let (lo, hi) = clip_bounds(tri, [0.5, 0.5, -1.0], [1.0, 1.0, 1.0]).unwrap();
        assert_eq!((lo, hi), ([0.5, 0.5, 0.0], [0.5, 0.5, 0.0]));
        assert!(clip_bounds(tri, [0.6, 0.6, -1.0], [1.0, 1.0, 1.0]).is_none());
        let (lo, hi) = clip_bounds(tri, [-1.0, 0.25, -1.0], [0.5, 2.0, 1.0]).unwrap();
        assert_eq!((lo, hi), ([0.0, 0.25, 0.0], [0.5, 1.0, 0.0]));
    }

    #[test]
    fn tree_is_reasonable() {
        let mesh = soup(20_000, 41);
        let tree = KdTree::build(&mesh);
        let leaves = tree.nodes.iter().filter(|n| n.bits & 3 == LEAF).count();
        assert!(leaves > 1000, "{leaves} leaves");
        assert!(
            tree.items.len() < 20 * mesh.indices.len(),
            "{} references",
            tree.items.len()
        );
    }

    #[test]
    #[ignore]
    fn stress_kdtree() {
        stress(&build);
    }

    #[test]
    #[ignore]
    fn bench_kdtree() {
        bench(&build);
    }
}
