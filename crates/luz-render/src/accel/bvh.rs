//! An 8-wide BVH over triangles (a multi-branching BVH: Dammertz et al. 2008,
//! "Shallow bounding volume hierarchies for fast SIMD ray tracing of incoherent
//! rays"; Embree uses the same shape on AVX machines).
//!
//! Build: binned SAH over all three axes (Wald 2007, "On fast construction of
//! SAH-based bounding volume hierarchies"), with leaf costs counted in packets of
//! four triangles. A node is made by splitting a range up to seven times, each
//! time splitting the child of largest surface area (the collapse of a binary
//! SAH tree, done during the build); the children are then built in parallel
//! with rayon, and the tree is flattened in parallel. Deep trees fall back to
//! median splits, so the depth, and so the traversal stack, is bounded.
//!
//! Layout: 256-byte nodes (four cache lines) with the eight boxes in SoA form,
//! and leaves of one or two packets of four triangles stored SoA too, copied in
//! leaf order. Traversal tests the eight boxes at once (one AVX register per
//! row where the CPU has AVX, two SSE halves otherwise), prefetches the children
//! it will visit, goes to the nearest and keeps the others on a stack with their
//! entry distance; leaves are tested four triangles at a time with the
//! watertight test of [`WatertightRay::hit`], lane for lane the same arithmetic,
//! so the answer is bit for bit the one of [`super::brute_force`].

use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use super::simd::avx;
use super::simd::{F8x2, F4};
use super::{Accelerator, TraversalStats, TriHit, TriRay, TriangleMesh, WatertightRay};

/// A node: up to [`WIDTH`] child boxes (`bounds[2 * axis]` low and
/// `bounds[2 * axis + 1]` high sides, one lane per child) and child links.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Node {
    bounds: [[f32; WIDTH]; 6],
    /// Per child: [`EMPTY`], an inner node index, or `LEAF | (count - 1) << 27 | packet`.
    child: [u32; WIDTH],
}

/// Children per node.
const WIDTH: usize = 8;

/// An unused child slot (its box is empty, so it is never entered).
const EMPTY: u32 = u32::MAX;
/// Flag of a leaf link.
const LEAF: u32 = 1 << 31;
/// Bits of a leaf link that hold the first packet.
const PACKET_MASK: u32 = (1 << 27) - 1;

/// Four triangles, SoA: `p[corner][axis]` holds the lanes. Unused lanes are NaN,
/// which no ray hits.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
struct Packet {
    p: [[[f32; 4]; 3]; 3],
    ids: [u32; 4],
}

/// The hierarchy with its triangles in leaf order.
#[derive(Debug, Default)]
pub struct TriangleBvh {
    nodes: Vec<Node>,
    /// Trace with AVX (8 lanes in one register) rather than two SSE halves.
    avx: bool,
    packets: Vec<Packet>,
    /// The root link (a node, a leaf, or [`EMPTY`]) and the root box.
    root: u32,
    root_lo: [f32; 3],
    root_hi: [f32; 3],
}

const BINS: usize = 32;
/// Largest leaf: two packets.
const MAX_LEAF: usize = 8;
/// SAH cost of a traversal step, relative to testing one packet.
const TRAVERSAL_COST: f32 = 1.0;
/// SAH cost of testing one packet of four triangles.
const PACKET_COST: f32 = 2.0;
/// Ranges larger than this build their children in parallel.
const PARALLEL_THRESHOLD: usize = 4096;
/// Ranges larger than this are binned in parallel.
const PARALLEL_BINNING: usize = 1 << 16;
/// Below this many binary levels SAH decides; deeper, median splits bound the depth.
const SAH_DEPTH: u32 = 48;
/// Entries of the traversal stack: `WIDTH - 1` per level, with room to spare.
const STACK: usize = (WIDTH - 1) * (SAH_DEPTH as usize + 34);

/// A box during the build, in lanes x, y, z (the fourth lane is ignored).
#[derive(Clone, Copy, Debug)]
struct Aabb {
    lo: F4,
    hi: F4,
}

impl Aabb {
    #[inline(always)]
    fn empty() -> Aabb {
        Aabb {
            lo: F4::splat(f32::INFINITY),
            hi: F4::splat(f32::NEG_INFINITY),
        }
    }
    #[inline(always)]
    fn grow(&mut self, o: &Aabb) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
    }
    #[inline(always)]
    fn grow_point(&mut self, p: F4) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }
    #[inline]
    fn lo(&self) -> [f32; 3] {
        let a = self.lo.to_array();
        [a[0], a[1], a[2]]
    }
    #[inline]
    fn hi(&self) -> [f32; 3] {
        let a = self.hi.to_array();
        [a[0], a[1], a[2]]
    }
    #[inline]
    fn area(&self) -> f32 {
        let d = self.hi.sub(self.lo).to_array();
        if d[0] < 0.0 {
            return 0.0;
        }
        2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0])
    }
    /// Grown by a few ulps, so that a triangle whose computed hit distance rounds
    /// below the box's computed entry is never culled by it: (lo, hi).
    fn padded(&self) -> ([f32; 3], [f32; 3]) {
        let grow = |x: f32, dir: f32| x + dir * (x.abs() * 4.0 * f32::EPSILON + f32::MIN_POSITIVE);
        (
            self.lo().map(|x| grow(x, -1.0)),
            self.hi().map(|x| grow(x, 1.0)),
        )
    }
}

/// A triangle reference during the build: its bounds, with the triangle's index
/// in the spare lane of `lo`.
#[derive(Clone, Copy)]
#[repr(C, align(16))]
struct Ref {
    lo: [f32; 4],
    hi: [f32; 4],
}

impl Ref {
    fn new(lo: [f32; 3], hi: [f32; 3], id: u32) -> Ref {
        Ref {
            lo: [lo[0], lo[1], lo[2], f32::from_bits(id)],
            hi: [hi[0], hi[1], hi[2], 0.0],
        }
    }
    #[inline(always)]
    fn id(&self) -> u32 {
        self.lo[3].to_bits()
    }
    #[inline(always)]
    fn bounds(&self) -> Aabb {
        Aabb {
            lo: F4::load(&self.lo),
            hi: F4::load(&self.hi),
        }
    }
    /// Twice the centroid (the sum of the bounds; only compared and binned).
    #[inline(always)]
    fn center2(&self) -> F4 {
        F4::load(&self.lo).add(F4::load(&self.hi))
    }
    /// One axis of [`Ref::center2`] (the same sum, in scalar).
    #[inline(always)]
    fn center2_axis(&self, k: usize) -> f32 {
        self.lo[k] + self.hi[k]
    }
}

/// A range of references with its bounds, the bounds of its doubled centroids
/// and its depth in the binary tree.
#[derive(Clone, Copy)]
struct Range {
    start: usize,
    len: usize,
    bounds: Aabb,
    centers: Aabb,
    depth: u32,
}

/// A subtree during the build.
enum Built {
    Leaf(Range),
    /// Children, with the nodes and packets of the whole subtree.
    Inner(Box<[(Aabb, Built)]>, usize, usize),
}

impl Built {
    /// Nodes and packets of the subtree.
    fn size(&self) -> (usize, usize) {
        match self {
            Built::Leaf(r) => (0, packets(r.len)),
            Built::Inner(_, n, p) => (*n, *p),
        }
    }
}

/// Packets needed for `n` triangles.
#[inline]
fn packets(n: usize) -> usize {
    n.div_ceil(4)
}

impl TriangleBvh {
    /// Build over every triangle of `mesh` (degenerate ones included: they are never hit).
    pub fn build(mesh: &TriangleMesh) -> TriangleBvh {
        let n = mesh.indices.len();
        if n == 0 {
            return TriangleBvh {
                root: EMPTY,
                ..TriangleBvh::default()
            };
        }
        let mut refs: Vec<Ref> = (0..n)
            .into_par_iter()
            .map(|i| {
                let (lo, hi) = mesh.triangle_bounds(i);
                Ref::new(lo, hi, i as u32)
            })
            .collect();
        let (bounds, centers) = bounds_of(&refs);
        let range = Range {
            start: 0,
            len: n,
            bounds,
            centers,
            depth: 0,
        };
        let root = build_range(&mut refs, range, None);
        let (n_nodes, n_packets) = root.size();
        let empty_node = Node {
            bounds: [
                [f32::INFINITY; WIDTH],
                [f32::NEG_INFINITY; WIDTH],
                [f32::INFINITY; WIDTH],
                [f32::NEG_INFINITY; WIDTH],
                [f32::INFINITY; WIDTH],
                [f32::NEG_INFINITY; WIDTH],
            ],
            child: [EMPTY; WIDTH],
        };
        let empty_packet = Packet {
            p: [[[f32::NAN; 4]; 3]; 3],
            ids: [u32::MAX; 4],
        };
        let mut nodes = Vec::with_capacity(n_nodes);
        nodes.par_extend((0..n_nodes).into_par_iter().map(|_| empty_node));
        let mut packets = Vec::with_capacity(n_packets);
        packets.par_extend((0..n_packets).into_par_iter().map(|_| empty_packet));
        let out = Out { refs: &refs, mesh };
        let root_link = out.fill(root, &mut nodes, 0, &mut packets, 0);
        let (root_lo, root_hi) = bounds.padded();
        TriangleBvh {
            nodes,
            avx: avx_available(),
            packets,
            root: root_link,
            root_lo,
            root_hi,
        }
    }

    /// Ask the cache for the node or the packets behind `link`.
    #[inline(always)]
    fn prefetch(&self, link: u32) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            let (p, bytes) = if link & LEAF == 0 {
                (
                    self.nodes.as_ptr().wrapping_add(link as usize) as *const i8,
                    128,
                )
            } else {
                let count = ((link >> 27) & 0xF) as usize + 1;
                (
                    self.packets
                        .as_ptr()
                        .wrapping_add((link & PACKET_MASK) as usize)
                        as *const i8,
                    packets(count) * std::mem::size_of::<Packet>(),
                )
            };
            let mut off = 0;
            while off < bytes {
                // SAFETY: prefetching is a hint and never faults, whatever the address.
                unsafe { _mm_prefetch(p.wrapping_add(off), _MM_HINT_T0) };
                off += 64;
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = link;
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }
}

/// The traversal, instantiated for a lane type `$V` of [`WIDTH`] lanes.
macro_rules! traversal {
    ($name:ident, $V:ty $(, #[$attr:meta])*) => {
    $(#[$attr])*
    fn $name<const ANY: bool>(
        this: &TriangleBvh,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit> {
        if this.root == EMPTY {
            return None;
        }
        let o = ray.origin;
        let d = ray.direction;
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        // Root box, scalar.
        {
            let mut t0 = ray.t_min;
            let mut t1 = ray.t_max;
            for k in 0..3 {
                let (near, far) = if inv[k].is_sign_negative() {
                    (this.root_hi[k], this.root_lo[k])
                } else {
                    (this.root_lo[k], this.root_hi[k])
                };
                let a = (near - o[k]) * inv[k];
                let b = (far - o[k]) * inv[k];
                t0 = if a > t0 { a } else { t0 };
                t1 = if b < t1 { b } else { t1 };
            }
            // Written so that a NaN misses.
            if t0.partial_cmp(&(t1 * ROBUST)).is_none_or(|o| o.is_gt()) {
                return None;
            }
        }
        let w = WatertightRay::new(o, d);
        let tri = PacketRay::new(&w);
        // Per axis, which bounds row is the near side.
        let near: [usize; 3] =
            std::array::from_fn(|k| 2 * k + usize::from(inv[k].is_sign_negative()));
        let far: [usize; 3] = std::array::from_fn(|k| near[k] ^ 1);
        let org = [<$V>::splat(o[0]), <$V>::splat(o[1]), <$V>::splat(o[2])];
        let rinv = [<$V>::splat(inv[0]), <$V>::splat(inv[1]), <$V>::splat(inv[2])];
        let t_lo = <$V>::splat(ray.t_min);
        let mut t_max = ray.t_max;
        let mut best: Option<TriHit> = None;
        // Not zeroed: written before read (the stack pointer says how far).
        let mut stack = [std::mem::MaybeUninit::<(u32, f32)>::uninit(); STACK];
        let mut sp = 0usize;
        let (mut n_nodes, mut n_tris) = (0u64, 0u64);
        let mut link = this.root;
        'walk: loop {
            // Descend through inner nodes until a leaf.
            while link & LEAF == 0 {
                let n = &this.nodes[link as usize];
                n_nodes += 1;
                let b = &n.bounds;
                let tn0 = <$V>::load(&b[near[0]]).sub(org[0]).mul(rinv[0]);
                let tn1 = <$V>::load(&b[near[1]]).sub(org[1]).mul(rinv[1]);
                let tn2 = <$V>::load(&b[near[2]]).sub(org[2]).mul(rinv[2]);
                let tf0 = <$V>::load(&b[far[0]]).sub(org[0]).mul(rinv[0]);
                let tf1 = <$V>::load(&b[far[1]]).sub(org[1]).mul(rinv[1]);
                let tf2 = <$V>::load(&b[far[2]]).sub(org[2]).mul(rinv[2]);
                // A NaN (0 * inf: the ray in a slab's plane) keeps the accumulated bound.
                let t0 = tn2.max(tn1.max(tn0.max(t_lo)));
                let t1 = tf2.min(tf1.min(tf0.min(<$V>::splat(t_max))));
                let mut mask = t0.le(t1.mul(<$V>::splat(ROBUST))).bits();
                if mask == 0 {
                    break;
                }
                let tn = t0.to_array();
                // Fetch every child that will be visited now, so that their cache misses
                // overlap instead of following one another.
                let mut m = mask;
                while m != 0 {
                    let i = m.trailing_zeros() as usize;
                    m &= m - 1;
                    this.prefetch(n.child[i]);
                }
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    link = n.child[first];
                    continue;
                }
                // Two or more children: push all but the nearest, farthest deepest.
                let mut hits = [(0u32, 0.0f32); WIDTH];
                hits[0] = (n.child[first], tn[first]);
                let mut k = 1;
                while mask != 0 {
                    let i = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    hits[k] = (n.child[i], tn[i]);
                    k += 1;
                }
                let hits = &mut hits[..k];
                // Insertion sort, descending by entry distance.
                for i in 1..hits.len() {
                    let mut j = i;
                    while j > 0 && hits[j - 1].1 < hits[j].1 {
                        hits.swap(j - 1, j);
                        j -= 1;
                    }
                }
                let (last, rest) = hits.split_last().expect("two or more hits");
                for &h in rest {
                    stack[sp].write(h);
                    sp += 1;
                }
                link = last.0;
            }
            if link & LEAF != 0 && link != EMPTY {
                let count = ((link >> 27) & 0xF) as usize + 1;
                let first = (link & PACKET_MASK) as usize;
                n_tris += count as u64;
                for p in &this.packets[first..first + packets(count)] {
                    if let Some(h) = tri.hit(&w, p, ray.t_min, t_max, ANY) {
                        t_max = h.t;
                        best = Some(h);
                        if ANY {
                            break 'walk;
                        }
                    }
                }
            }
            // Pop the next subtree that may still hold a nearer hit.
            loop {
                if sp == 0 {
                    break 'walk;
                }
                sp -= 1;
                // SAFETY: entries below `sp` were written by the push above.
                let (l, t) = unsafe { stack[sp].assume_init() };
                if t <= t_max * ROBUST {
                    link = l;
                    break;
                }
            }
        }
        stats.nodes += n_nodes;
        stats.triangles += n_tris;
        best
    }
    };
}

traversal!(traverse_sse, F8x2, #[inline]);
#[cfg(target_arch = "x86_64")]
traversal!(traverse_avx, avx::F8, #[target_feature(enable = "avx")]);

/// True when this CPU runs AVX.
fn avx_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

impl TriangleBvh {
    #[inline]
    fn traverse<const ANY: bool>(
        &self,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit> {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is only set where the CPU has AVX.
            return unsafe { traverse_avx::<ANY>(self, ray, stats) };
        }
        traverse_sse::<ANY>(self, ray, stats)
    }
}

/// Ize's factor (2013, "Robust BVH Ray Traversal") for the far distance.
const ROBUST: f32 = 1.0 + 2.0 * 3.0 * f32::EPSILON;

/// The watertight test's per-ray values, four lanes wide.
struct PacketRay {
    kx: usize,
    ky: usize,
    kz: usize,
    sx: F4,
    sy: F4,
    sz: F4,
    o: [F4; 3],
}

impl PacketRay {
    #[inline(always)]
    fn new(w: &WatertightRay) -> PacketRay {
        PacketRay {
            kx: w.kx,
            ky: w.ky,
            kz: w.kz,
            sx: F4::splat(w.sx),
            sy: F4::splat(w.sy),
            sz: F4::splat(w.sz),
            o: [
                F4::splat(w.origin[0]),
                F4::splat(w.origin[1]),
                F4::splat(w.origin[2]),
            ],
        }
    }

    /// The nearest hit among a packet's triangles in `(t_min, t_max)` (with `any`,
    /// the first lane found), computed as [`WatertightRay::hit`] computes it.
    #[inline(always)]
    fn hit(
        &self,
        w: &WatertightRay,
        p: &Packet,
        t_min: f32,
        t_max: f32,
        any: bool,
    ) -> Option<TriHit> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let rel = |v: usize, k: usize| F4::load(&p.p[v][k]).sub(self.o[k]);
        let (a_x, a_y, a_z) = (rel(0, kx), rel(0, ky), rel(0, kz));
        let (b_x, b_y, b_z) = (rel(1, kx), rel(1, ky), rel(1, kz));
        let (c_x, c_y, c_z) = (rel(2, kx), rel(2, ky), rel(2, kz));
        let ax = a_x.sub(self.sx.mul(a_z));
        let ay = a_y.sub(self.sy.mul(a_z));
        let bx = b_x.sub(self.sx.mul(b_z));
        let by = b_y.sub(self.sy.mul(b_z));
        let cx = c_x.sub(self.sx.mul(c_z));
        let cy = c_y.sub(self.sy.mul(c_z));
        let u = cx.mul(by).sub(cy.mul(bx));
        let v = ax.mul(cy).sub(ay.mul(cx));
        let wv = bx.mul(ay).sub(by.mul(ax));
        let zero = F4::splat(0.0);
        if u.eq(zero).or(v.eq(zero)).or(wv.eq(zero)).bits() != 0 {
            // An edge or a vertex: the scalar test with its double-precision fallback.
            return scalar_packet(w, p, t_min, t_max, any);
        }
        let neg = u.lt(zero).or(v.lt(zero)).or(wv.lt(zero));
        let pos = u.gt(zero).or(v.gt(zero)).or(wv.gt(zero));
        let det = u.add(v).add(wv);
        let az = self.sz.mul(a_z);
        let bz = self.sz.mul(b_z);
        let cz = self.sz.mul(c_z);
        let t_scaled = u.mul(az).add(v.mul(bz)).add(wv.mul(cz));
        let inv = F4::splat(1.0).div(det);
        let t = t_scaled.mul(inv);
        let ok = t
            .gt(F4::splat(t_min))
            .and(t.lt(F4::splat(t_max)))
            .and_not(neg.and(pos))
            .and_not(det.eq(zero));
        let mut mask = ok.bits();
        if mask == 0 {
            return None;
        }
        let ts = t.to_array();
        let mut lane = mask.trailing_zeros() as usize;
        if !any {
            mask &= mask - 1;
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if ts[i] < ts[lane] {
                    lane = i;
                }
            }
        }
        let inv = inv.to_array();
        Some(TriHit {
            t: ts[lane],
            triangle: p.ids[lane],
            u: v.to_array()[lane] * inv[lane],
            v: wv.to_array()[lane] * inv[lane],
        })
    }
}

/// A packet tested lane by lane with the scalar watertight test.
#[cold]
fn scalar_packet(
    w: &WatertightRay,
    p: &Packet,
    t_min: f32,
    mut t_max: f32,
    any: bool,
) -> Option<TriHit> {
    let mut best = None;
    for lane in 0..4 {
        if p.ids[lane] == u32::MAX {
            continue;
        }
        let c: [[f32; 3]; 3] = std::array::from_fn(|v| std::array::from_fn(|k| p.p[v][k][lane]));
        if let Some((t, u, v)) = w.hit(c, t_min, t_max) {
            t_max = t;
            best = Some(TriHit {
                t,
                triangle: p.ids[lane],
                u,
                v,
            });
            if any {
                break;
            }
        }
    }
    best
}

/// What the flattening reads: the references in final order and the mesh.
struct Out<'a> {
    refs: &'a [Ref],
    mesh: &'a TriangleMesh,
}

impl Out<'_> {
    /// Write subtree `b` into `nodes` (whose first entry is index `node_base`) and
    /// `packets` (from `packet_base`), depth first, freeing the build tree on the way;
    /// return its link. Large subtrees are written in parallel.
    fn fill(
        &self,
        b: Built,
        nodes: &mut [Node],
        node_base: usize,
        packets: &mut [Packet],
        packet_base: usize,
    ) -> u32 {
        match b {
            Built::Leaf(r) => {
                let refs = &self.refs[r.start..r.start + r.len];
                for (p, chunk) in packets.iter_mut().zip(refs.chunks(4)) {
                    for (lane, rf) in chunk.iter().enumerate() {
                        let c = self.mesh.corners(rf.id() as usize);
                        for (v, corner) in c.iter().enumerate() {
                            for (k, &x) in corner.iter().enumerate() {
                                p.p[v][k][lane] = x;
                            }
                        }
                        p.ids[lane] = rf.id();
                    }
                }
                LEAF | ((r.len as u32 - 1) << 27) | packet_base as u32
            }
            Built::Inner(children, _, subtree_packets) => {
                let (node, mut rest_nodes) = nodes.split_first_mut().expect("a slot per node");
                let mut rest_packets = packets;
                let mut jobs = Vec::with_capacity(children.len());
                let (mut nb, mut pb) = (node_base + 1, packet_base);
                for (lane, (bounds, c)) in children.into_vec().into_iter().enumerate() {
                    let (cn, cp) = c.size();
                    let (n_here, n_rest) = std::mem::take(&mut rest_nodes).split_at_mut(cn);
                    let (p_here, p_rest) = std::mem::take(&mut rest_packets).split_at_mut(cp);
                    rest_nodes = n_rest;
                    rest_packets = p_rest;
                    let (lo, hi) = bounds.padded();
                    for k in 0..3 {
                        node.bounds[2 * k][lane] = lo[k];
                        node.bounds[2 * k + 1][lane] = hi[k];
                    }
                    jobs.push((lane, c, n_here, nb, p_here, pb));
                    nb += cn;
                    pb += cp;
                }
                let run = |(lane, c, n, nb, p, pb): (
                    usize,
                    Built,
                    &mut [Node],
                    usize,
                    &mut [Packet],
                    usize,
                )| { (lane, self.fill(c, n, nb, p, pb)) };
                let links: Vec<(usize, u32)> = if subtree_packets > PARALLEL_THRESHOLD / 4 {
                    jobs.into_par_iter().map(run).collect()
                } else {
                    jobs.into_iter().map(run).collect()
                };
                for (lane, link) in links {
                    node.child[lane] = link;
                }
                node_base as u32
            }
        }
    }
}

fn bounds_of(refs: &[Ref]) -> (Aabb, Aabb) {
    let one = |refs: &[Ref]| {
        let mut b = Aabb::empty();
        let mut c = Aabb::empty();
        for r in refs {
            b.grow(&r.bounds());
            c.grow_point(r.center2());
        }
        (b, c)
    };
    if refs.len() < PARALLEL_BINNING {
        return one(refs);
    }
    refs.par_chunks(PARALLEL_BINNING / 4).map(one).reduce(
        || (Aabb::empty(), Aabb::empty()),
        |(mut b, mut c), (b2, c2)| {
            b.grow(&b2);
            c.grow(&c2);
            (b, c)
        },
    )
}

/// How a range is split: two child ranges, or `None` for a leaf.
type Split = Option<(Range, Range)>;

/// Build the subtree of `range` (whose references are `refs`, positioned at
/// `range.start` in the final order); `first` is its split when already made.
fn build_range(refs: &mut [Ref], range: Range, first: Split) -> Built {
    let Some(first) = first.or_else(|| split(refs, range)) else {
        return Built::Leaf(range);
    };
    // Up to WIDTH children: keep splitting the largest child that splits. Each child
    // carries its split once decided (`Some(None)`: it stays a leaf).
    let mut kids: Vec<(Range, Option<Split>)> = Vec::with_capacity(WIDTH);
    kids.push((first.0, None));
    kids.push((first.1, None));
    while kids.len() < WIDTH {
        let mut pick = None;
        let mut area = -1.0f32;
        for (i, (r, decided)) in kids.iter_mut().enumerate() {
            let s = decided.get_or_insert_with(|| {
                let at = r.start - range.start;
                split(&mut refs[at..at + r.len], *r)
            });
            if s.is_some() && r.bounds.area() > area {
                area = r.bounds.area();
                pick = Some(i);
            }
        }
        let Some(i) = pick else { break };
        let (l, r) = kids[i].1.take().flatten().expect("picked a split");
        kids[i] = (l, None);
        kids.insert(i + 1, (r, None));
    }
    // Children ranges are contiguous and in order: cut the slice along them.
    let mut slices = Vec::with_capacity(WIDTH);
    let mut rest = refs;
    for (r, decided) in kids {
        let (head, tail) = rest.split_at_mut(r.len);
        slices.push((head, r, decided));
        rest = tail;
    }
    let child = |(slice, r, decided): (&mut [Ref], Range, Option<Split>)| {
        let built = match decided {
            Some(None) => Built::Leaf(r),
            Some(s) => build_range(slice, r, s),
            None => build_range(slice, r, None),
        };
        (r.bounds, built)
    };
    let children: Vec<(Aabb, Built)> = if range.len > PARALLEL_THRESHOLD {
        slices.into_par_iter().map(child).collect()
    } else {
        slices.into_iter().map(child).collect()
    };
    let (nodes, packets) = children.iter().fold((1, 0), |(n, p), (_, c)| {
        let (a, b) = c.size();
        (n + a, p + b)
    });
    Built::Inner(children.into_boxed_slice(), nodes, packets)
}

/// Decide whether `range` splits, and partition `refs` if it does.
fn split(refs: &mut [Ref], range: Range) -> Split {
    let n = refs.len();
    debug_assert_eq!(n, range.len);
    if n <= 1 {
        return None;
    }
    let child = |start: usize, len: usize, bounds: Aabb, centers: Aabb| Range {
        start,
        len,
        bounds,
        centers,
        depth: range.depth + 1,
    };
    if range.depth < SAH_DEPTH {
        if let Some(s) = sah(refs, range) {
            // One pass: move the left side first, gathering each side's centroid bounds.
            let lo = range.centers.lo.to_array()[s.axis];
            let mut centers = [Aabb::empty(), Aabb::empty()];
            let mut mid = 0;
            for j in 0..n {
                let left = bin_of(refs[j].center2_axis(s.axis), lo, s.scale, s.bins) <= s.bin;
                centers[usize::from(!left)].grow_point(refs[j].center2());
                if left {
                    refs.swap(mid, j);
                    mid += 1;
                }
            }
            debug_assert!(mid > 0 && mid < n);
            return Some((
                child(range.start, mid, s.left, centers[0]),
                child(range.start + mid, n - mid, s.right, centers[1]),
            ));
        }
        if n <= MAX_LEAF {
            return None;
        }
    } else if n <= MAX_LEAF {
        return None;
    }
    // Median along the widest centroid axis (coincident centroids: any order).
    let axis = widest(&range.centers);
    let mid = n / 2;
    refs.select_nth_unstable_by(mid, |a, b| {
        a.center2_axis(axis).total_cmp(&b.center2_axis(axis))
    });
    let (l, r) = refs.split_at(mid);
    let (lb, lc) = bounds_of(l);
    let (rb, rc) = bounds_of(r);
    Some((
        child(range.start, mid, lb, lc),
        child(range.start + mid, n - mid, rb, rc),
    ))
}

fn widest(b: &Aabb) -> usize {
    let d = b.hi.sub(b.lo).to_array();
    if d[0] >= d[1] && d[0] >= d[2] {
        0
    } else if d[1] >= d[2] {
        1
    } else {
        2
    }
}

#[inline(always)]
fn bin_of(c: f32, lo: f32, scale: f32, bins: usize) -> usize {
    (((c - lo) * scale) as usize).min(bins - 1)
}

/// Bins for a range of `n` references: fewer for small ranges, where the sweep
/// over the bins would cost more than the binning.
fn bin_count(n: usize) -> usize {
    if n >= 4096 {
        BINS
    } else if n >= 256 {
        16
    } else {
        8
    }
}

/// Per axis and bin: the bounds of the references binned there, and their number.
type Bins = [[(Aabb, u32); BINS]; 3];

/// An SAH split: the axis, the last bin on the left, the bin scale, and the bounds
/// of each side.
struct SahSplit {
    axis: usize,
    bin: usize,
    bins: usize,
    scale: f32,
    left: Aabb,
    right: Aabb,
}

/// The best SAH split of `range`, or `None` when keeping a leaf is cheaper (or no
/// split separates the centroids).
fn sah(refs: &[Ref], range: Range) -> Option<SahSplit> {
    let cb = range.centers;
    let nb = bin_count(refs.len());
    let extent = cb.hi.sub(cb.lo).to_array();
    let scale: [f32; 3] = std::array::from_fn(|k| {
        if extent[k] > 0.0 {
            nb as f32 / extent[k]
        } else {
            0.0
        }
    });
    // Bin indices of all three axes at once, as `bin_of` computes them per axis:
    // (c - lo) * scale, truncated, at most nb - 1 (and 0 for a NaN).
    let scale4 = F4::load(&[scale[0], scale[1], scale[2], 0.0]);
    let top = F4::splat((nb - 1) as f32);
    let zero = F4::splat(0.0);
    let fill = |refs: &[Ref]| {
        let mut bins: Bins = [[(Aabb::empty(), 0u32); BINS]; 3];
        for r in refs {
            let b = r.bounds();
            let i = r
                .center2()
                .sub(cb.lo)
                .mul(scale4)
                .max(zero)
                .min(top)
                .to_i32();
            for k in 0..3 {
                let bin = &mut bins[k][i[k] as usize];
                bin.0.grow(&b);
                bin.1 += 1;
            }
        }
        bins
    };
    let bins = if refs.len() < PARALLEL_BINNING {
        fill(refs)
    } else {
        refs.par_chunks(PARALLEL_BINNING / 4).map(fill).reduce(
            || [[(Aabb::empty(), 0u32); BINS]; 3],
            |mut a, b| {
                for k in 0..3 {
                    for i in 0..BINS {
                        a[k][i].0.grow(&b[k][i].0);
                        a[k][i].1 += b[k][i].1;
                    }
                }
                a
            },
        )
    };
    let mut best = (f32::INFINITY, 0usize, 0usize);
    for (k, axis_bins) in bins.iter().enumerate() {
        if scale[k] == 0.0 {
            continue;
        }
        let mut right_cost = [0.0f32; BINS];
        let mut acc = (Aabb::empty(), 0u32);
        for i in (1..nb).rev() {
            acc.0.grow(&axis_bins[i].0);
            acc.1 += axis_bins[i].1;
            right_cost[i] = if acc.1 == 0 {
                f32::INFINITY
            } else {
                acc.0.area() * packets(acc.1 as usize) as f32
            };
        }
        let mut left = (Aabb::empty(), 0u32);
        for i in 0..nb - 1 {
            left.0.grow(&axis_bins[i].0);
            left.1 += axis_bins[i].1;
            if left.1 == 0 {
                continue;
            }
            let cost = left.0.area() * packets(left.1 as usize) as f32 + right_cost[i + 1];
            if cost < best.0 {
                best = (cost, k, i);
            }
        }
    }
    if best.0.is_infinite() {
        return None;
    }
    let n = refs.len();
    let area = range.bounds.area().max(f32::MIN_POSITIVE);
    let leaf_cost = PACKET_COST * packets(n) as f32;
    let split_cost = TRAVERSAL_COST + PACKET_COST * best.0 / area;
    if n <= MAX_LEAF && leaf_cost <= split_cost {
        return None;
    }
    let (_, axis, bin) = best;
    let mut left = Aabb::empty();
    let mut right = Aabb::empty();
    for (i, b) in bins[axis][..nb].iter().enumerate() {
        if i <= bin {
            left.grow(&b.0);
        } else {
            right.grow(&b.0);
        }
    }
    Some(SahSplit {
        axis,
        bin,
        bins: nb,
        scale: scale[axis],
        left,
        right,
    })
}

impl Accelerator for TriangleBvh {
    fn intersect(
        &self,
        _mesh: &TriangleMesh,
        ray: &TriRay,
        stats: &mut TraversalStats,
    ) -> Option<TriHit> {
        self.traverse::<false>(ray, stats)
    }
    fn occluded(&self, _mesh: &TriangleMesh, ray: &TriRay, stats: &mut TraversalStats) -> bool {
        self.traverse::<true>(ray, stats).is_some()
    }
    fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.packets.capacity() * std::mem::size_of::<Packet>()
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

    #[test]
    fn layout() {
        assert_eq!(std::mem::size_of::<Node>(), 256);
        assert_eq!(std::mem::size_of::<Packet>(), 160);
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
        for (n, seed) in [(0usize, 1u64), (1, 2), (7, 3), (3000, 4), (100_000, 5)] {
            let mesh = soup(n, seed);
            let bvh = TriangleBvh::build(&mesh);
            check_against_brute_force(
                &bvh,
                &mesh,
                &rays(if n > 10_000 { 300 } else { 2000 }, seed + 100),
            );
        }
    }

    #[test]
    fn sse_and_avx_traversals_equal_brute_force() {
        use super::super::brute_force;
        let mesh = soup(5000, 77);
        let bvh = TriangleBvh::build(&mesh);
        let mut st = TraversalStats::default();
        for ray in rays(3000, 78) {
            let want = brute_force(&mesh, &ray).map(|h| (h.t, h.triangle));
            let sse = traverse_sse::<false>(&bvh, &ray, &mut st).map(|h| (h.t, h.triangle));
            assert_eq!(sse.map(|h| h.0), want.map(|h| h.0), "{ray:?}");
            assert_eq!(
                traverse_sse::<true>(&bvh, &ray, &mut st).is_some(),
                want.is_some()
            );
            #[cfg(target_arch = "x86_64")]
            if avx_available() {
                // SAFETY: AVX is present.
                let avx = unsafe { traverse_avx::<false>(&bvh, &ray, &mut st) };
                assert_eq!(avx.map(|h| (h.t, h.triangle)), sse, "{ray:?}");
                let any = unsafe { traverse_avx::<true>(&bvh, &ray, &mut st) };
                assert_eq!(any.is_some(), want.is_some());
            }
        }
    }

    #[test]
    fn axis_aligned_rays_and_coincident_centroids() {
        // Many identical triangles (all centroids equal) and rays along the axes.
        let mut mesh = TriangleMesh::default();
        for _ in 0..100 {
            let b = mesh.positions.len() as u32;
            mesh.positions
                .extend([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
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

    #[test]
    fn degenerate_splits_keep_the_depth_bounded() {
        // Triangles at exponentially spaced positions make SAH split one off at a
        // time; the median fallback must keep the stack within bounds.
        let mut mesh = TriangleMesh::default();
        for i in 0..3000 {
            let x = 1.5f32.powi(i % 60) * if i % 2 == 0 { 1.0 } else { -1.0 };
            let b = mesh.positions.len() as u32;
            mesh.positions
                .extend([[x, 0.0, 0.0], [x, 1.0, 0.0], [x, 0.0, 1.0]]);
            mesh.indices.push([b, b + 1, b + 2]);
        }
        let bvh = TriangleBvh::build(&mesh);
        check_against_brute_force(&bvh, &mesh, &rays(500, 9));
    }
}
