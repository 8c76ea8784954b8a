//! The photon map (Jensen, *Realistic Image Synthesis Using Photon Mapping*,
//! 2001): compact photons in a left-balanced kd-tree stored in heap order, and
//! the k-nearest-neighbour search the radiance estimate needs.
//!
//! - **A photon** is 20 bytes: its position (three `f32`), its power in Ward's
//!   shared-exponent RGBE (four bytes; W per photon, relative error below
//!   1/128 of the largest channel), the direction it came from quantised to
//!   256 × 256 (θ, φ) steps, the axis its node splits and the bounces it made.
//! - **The tree** is left-balanced (a complete binary tree: every level full
//!   but the last, which fills from the left), so it needs no pointers: node
//!   `i` has children `2i + 1` and `2i + 2`. Each node's photon is the median
//!   of its subtree along the axis where the subtree's bounds are widest.
//! - **The search** for the k nearest photons within a radius keeps a max-heap
//!   of the best found, visits the near side of each split first and the far
//!   side only when the splitting plane is nearer than the k-th distance so far.
//!   The caller owns the heap, so a search allocates nothing.

/// One stored photon (20 bytes).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Photon {
    /// Where it landed.
    pub position: [f32; 3],
    /// Its power, W (Ward's RGBE: three mantissas and a shared exponent).
    pub power: [u8; 4],
    /// The direction it came from: polar angle and azimuth, 256 steps each.
    pub theta: u8,
    /// See `theta`.
    pub phi: u8,
    /// The axis its node splits (0, 1, 2), set by the tree.
    pub axis: u8,
    /// Bounces it made between the light and here (255 or more: 255).
    pub bounces: u8,
}

impl Photon {
    /// A photon at `position` with `power` (W per channel) arriving along the
    /// unit vector `incoming` (pointing towards where it came from).
    pub fn new(position: [f32; 3], power: [f32; 3], incoming: [f32; 3]) -> Photon {
        let (theta, phi) = encode_direction(incoming);
        Photon {
            position,
            power: encode_rgbe(power),
            theta,
            phi,
            axis: 0,
            bounces: 0,
        }
    }

    /// The same photon, after `bounces` bounces.
    pub fn with_bounces(self, bounces: u32) -> Photon {
        Photon {
            bounces: bounces.min(255) as u8,
            ..self
        }
    }

    /// Its power, W per channel.
    pub fn power(&self) -> [f32; 3] {
        decode_rgbe(self.power)
    }

    /// The unit direction it came from.
    pub fn incoming(&self) -> [f32; 3] {
        decode_direction(self.theta, self.phi)
    }

    /// Where it landed, as the renderer's vector.
    pub fn point(&self) -> luz_math::Vec3 {
        let [x, y, z] = self.position;
        luz_math::Vec3::new(f64::from(x), f64::from(y), f64::from(z))
    }

    /// [`Photon::incoming`] as the renderer's vector.
    pub fn incoming_dir(&self) -> luz_math::Vec3 {
        let [x, y, z] = self.incoming();
        luz_math::Vec3::new(f64::from(x), f64::from(y), f64::from(z))
    }

    /// [`Photon::power`] as a colour (W per channel).
    pub fn flux(&self) -> crate::color::Rgb {
        let [r, g, b] = self.power();
        crate::color::Rgb::new(f64::from(r), f64::from(g), f64::from(b))
    }
}

/// Ward's RGBE: the largest channel's binary exponent shared by three 8-bit
/// mantissas (non-negative values; negative and NaN channels become 0).
pub fn encode_rgbe(c: [f32; 3]) -> [u8; 4] {
    let c = c.map(|x| if x.is_finite() && x > 0.0 { x } else { 0.0 });
    let m = c[0].max(c[1]).max(c[2]);
    if m < 1e-32 {
        return [0; 4];
    }
    // m = f · 2^e with f in [0.5, 1).
    let e = m.log2().floor() as i32 + 1;
    let e = e.clamp(-127, 127);
    let scale = 256.0 / 2f32.powi(e);
    let q = |x: f32| (x * scale).min(255.0) as u8;
    [q(c[0]), q(c[1]), q(c[2]), (e + 128) as u8]
}

/// `2^k` as `powi` gives it: from the bits of an `f64` for the normal range
/// (a gather decodes a hundred photons: no loop of multiplies), by `powi`
/// itself below it (where it underflows to 0 through `1 / 2^-k`).
#[inline]
fn exp2(k: i32) -> f32 {
    if (-126..=127).contains(&k) {
        f64::from_bits(((k + 1023) as u64) << 52) as f32
    } else {
        2f32.powi(k)
    }
}

/// The colour of an RGBE value (each mantissa at the middle of its step).
pub fn decode_rgbe(v: [u8; 4]) -> [f32; 3] {
    if v[3] == 0 {
        return [0.0; 3];
    }
    let f = exp2(i32::from(v[3]) - 128 - 8);
    let d = |m: u8| {
        if m == 0 {
            0.0
        } else {
            (f32::from(m) + 0.5) * f
        }
    };
    [d(v[0]), d(v[1]), d(v[2])]
}

/// A unit vector as (θ, φ) in 256 steps each: θ = acos(z) over [0, π], φ = atan2(y, x)
/// over [0, 2π).
pub fn encode_direction(d: [f32; 3]) -> (u8, u8) {
    let z = d[2].clamp(-1.0, 1.0);
    let theta = (z.acos() * (256.0 / std::f32::consts::PI)).min(255.0) as u8;
    let mut phi = d[1].atan2(d[0]);
    if phi < 0.0 {
        phi += std::f32::consts::TAU;
    }
    let phi = ((phi * (256.0 / std::f32::consts::TAU)) as u32 % 256) as u8;
    (theta, phi)
}

/// The unit vector at the middle of a (θ, φ) step (from tables of the 256
/// steps' sines and cosines, as Jensen's photon maps do).
#[inline]
pub fn decode_direction(theta: u8, phi: u8) -> [f32; 3] {
    let t = direction_tables();
    let (st, ct) = t.theta[usize::from(theta)];
    let (sp, cp) = t.phi[usize::from(phi)];
    [st * cp, st * sp, ct]
}

/// The sines and cosines of the 256 polar and azimuth steps' middles.
struct DirectionTables {
    theta: [(f32, f32); 256],
    phi: [(f32, f32); 256],
}

fn direction_tables() -> &'static DirectionTables {
    static TABLES: std::sync::OnceLock<DirectionTables> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let mut t = DirectionTables {
            theta: [(0.0, 0.0); 256],
            phi: [(0.0, 0.0); 256],
        };
        for i in 0..256 {
            let a = (i as f32 + 0.5) * (std::f32::consts::PI / 256.0);
            let b = (i as f32 + 0.5) * (std::f32::consts::TAU / 256.0);
            t.theta[i] = a.sin_cos();
            t.phi[i] = b.sin_cos();
        }
        t
    })
}

/// The photons of a map in a left-balanced kd-tree, heap order.
#[derive(Clone, Debug, Default)]
pub struct PhotonMap {
    photons: Vec<Photon>,
    /// Each node's position and split axis (its bits 0, 1, 2), 16 bytes
    /// aligned: what the search reads.
    nodes: Vec<Node>,
}

/// A node as the search reads it: `[x, y, z, axis]`.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(16))]
struct Node([f32; 4]);

/// The nearest photons a search found: (squared distance, index into
/// [`PhotonMap::photons`]), a max-heap on the distance while searching.
#[derive(Clone, Debug, Default)]
pub struct Nearest {
    /// The photons found: a max-heap on the distance (the farthest first)
    /// when `k` were found, otherwise in no particular order.
    pub found: Vec<(f32, u32)>,
}

impl Nearest {
    /// An empty result with room for `k` photons.
    pub fn with_capacity(k: usize) -> Nearest {
        Nearest {
            found: Vec::with_capacity(k),
        }
    }

    /// The squared distance of the farthest photon found.
    pub fn farthest(&self) -> Option<f32> {
        self.found.iter().map(|e| e.0).reduce(f32::max)
    }

    /// Add a photon: unordered until `k` are there (then made a heap at once),
    /// afterwards in place of the farthest when nearer.
    #[inline]
    fn push(&mut self, k: usize, d2: f32, i: u32) {
        let h = &mut self.found;
        if h.len() < k {
            h.push((d2, i));
            if h.len() == k {
                self.heapify();
            }
        } else if d2 < h[0].0 {
            h[0] = (d2, i);
            sift_down(h, 0);
        }
    }

    /// Make `found` a max-heap on the distance.
    fn heapify(&mut self) {
        let n = self.found.len();
        for p in (0..n / 2).rev() {
            sift_down(&mut self.found, p);
        }
    }
}

/// Restore the max-heap below `p`: the element there sinks, each larger
/// child moving up into the hole it leaves. The larger child is chosen
/// without a branch (which one it is, is as likely as not); only the test
/// for where the element stops branches. The heap is the one swapping
/// down would give (a tie between the children goes to the left one).
#[inline]
fn sift_down(h: &mut [(f32, u32)], mut p: usize) {
    let n = h.len();
    let x = h[p];
    loop {
        let l = 2 * p + 1;
        if l >= n {
            break;
        }
        let r = l + 1;
        let c = l + usize::from(r < n && h[r.min(n - 1)].0 > h[l].0);
        if h[c].0 <= x.0 {
            break;
        }
        h[p] = h[c];
        p = c;
    }
    h[p] = x;
}

/// The number of nodes in the left subtree of a left-balanced tree of `n`.
fn left_size(n: usize) -> usize {
    if n <= 1 {
        return 0;
    }
    // Levels full above the last: 2^h − 1 nodes; the last holds the rest.
    let h = usize::BITS - 1 - n.leading_zeros();
    let full = (1usize << h) - 1;
    let last = n - full;
    let half = 1usize << (h - 1);
    (half - 1) + last.min(half)
}

impl PhotonMap {
    /// The map of `photons`, balanced.
    pub fn build(mut photons: Vec<Photon>) -> PhotonMap {
        let n = photons.len();
        let mut heap = vec![
            Photon {
                position: [0.0; 3],
                power: [0; 4],
                theta: 0,
                phi: 0,
                axis: 0,
                bounces: 0,
            };
            n
        ];
        if n > 0 {
            balance(&mut photons, &mut heap, 0);
        }
        let nodes = heap
            .iter()
            .map(|p| {
                Node([
                    p.position[0],
                    p.position[1],
                    p.position[2],
                    f32::from_bits(u32::from(p.axis)),
                ])
            })
            .collect();
        PhotonMap {
            photons: heap,
            nodes,
        }
    }

    /// The photons in heap order.
    pub fn photons(&self) -> &[Photon] {
        &self.photons
    }

    /// How many photons the map holds.
    pub fn len(&self) -> usize {
        self.photons.len()
    }

    /// Whether the map holds none.
    pub fn is_empty(&self) -> bool {
        self.photons.is_empty()
    }

    /// The `k` photons nearest to `p` within `sqrt(max_d2)`, into `out` (its
    /// previous contents dropped); the farthest first.
    ///
    /// Without a radius (`max_d2` infinite) and for large `k`, a pilot search
    /// for the 8 nearest first guesses the k-th distance (as if the photons
    /// lay evenly on a surface, doubled), so that the heap is not filled with
    /// far photons while the bound is still infinite; where the guess holds
    /// fewer than `k`, the search is done again. The result is the same either
    /// way. With a radius, even a loose one, the pilot costs more than it
    /// saves: on caustics.pov's gathers (radius about 80 photon spacings) and
    /// on `--method photon`'s, searching at once was 5 % faster in all
    /// (random queries on a box without a radius: 30 % fewer a second).
    pub fn nearest(&self, p: [f32; 3], k: usize, max_d2: f32, out: &mut Nearest) {
        const PILOT: usize = 8;
        if max_d2 == f32::INFINITY && k > 2 * PILOT && self.photons.len() > 4 * k {
            self.search(p, PILOT, max_d2, out);
            if out.found.len() < PILOT {
                // Every photon within the radius is there already.
                return;
            }
            let guess = out.found[0].0 * (k as f32 / PILOT as f32) * 2.0;
            if guess < max_d2 {
                self.search(p, k, guess, out);
                if out.found.len() == k {
                    return;
                }
            }
        }
        self.search(p, k, max_d2, out);
    }

    /// Every photon within `sqrt(r2)` of `p`, with its squared distance, in
    /// the tree's order (progressive photon mapping's range query).
    pub fn within(&self, p: [f32; 3], r2: f32, mut visit: impl FnMut(&Photon, f32)) {
        self.walk(p, r2, |i, d2| {
            visit(&self.photons[i as usize], d2);
            r2
        });
    }

    /// The traversal both searches share: down the near side of each split
    /// first, far sides kept on a stack with the squared distance to their
    /// plane and visited only while that is below the bound. `visit(node, d2)`
    /// sees every node nearer than the bound and returns the bound from then
    /// on (a k-nearest search shrinks it).
    #[inline(always)]
    fn walk(&self, p: [f32; 3], mut bound: f32, mut visit: impl FnMut(u32, f32) -> f32) {
        let n = self.photons.len();
        // A left-balanced tree of 2^32 photons is 32 deep: one far side per level.
        let mut stack = [(0u32, 0f32); 64];
        let mut top = 0;
        let mut i = 0usize;
        loop {
            // Down the near sides, leaving the far ones on the stack.
            while i < n {
                self.prefetch_grandchildren(i);
                let node = &self.nodes[i].0;
                let a = node[3].to_bits() as usize;
                let delta = p[a] - node[a];
                let d = [p[0] - node[0], p[1] - node[1], p[2] - node[2]];
                let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                if d2 < bound {
                    bound = visit(i as u32, d2);
                }
                let (near, far) = if delta < 0.0 {
                    (2 * i + 1, 2 * i + 2)
                } else {
                    (2 * i + 2, 2 * i + 1)
                };
                if far < n && delta * delta < bound {
                    stack[top] = (far as u32, delta * delta);
                    top += 1;
                }
                i = near;
            }
            // The nearest far side whose plane is still within the bound.
            loop {
                if top == 0 {
                    return;
                }
                top -= 1;
                let (f, plane) = stack[top];
                if plane < bound {
                    i = f as usize;
                    break;
                }
            }
        }
    }

    /// Ask for the cache lines of node `i`'s four grandchildren (contiguous in
    /// heap order), which the descent reaches two steps on.
    #[inline(always)]
    fn prefetch_grandchildren(&self, i: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            let g = 4 * i + 3;
            if g + 3 < self.nodes.len() {
                // SAFETY: both addresses lie inside `nodes`; a prefetch reads nothing.
                unsafe {
                    use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
                    let base = self.nodes.as_ptr();
                    _mm_prefetch::<_MM_HINT_T0>(base.add(g) as *const i8);
                    _mm_prefetch::<_MM_HINT_T0>(base.add(g + 3) as *const i8);
                }
            }
        }
    }

    /// [`PhotonMap::nearest`]'s search proper.
    fn search(&self, p: [f32; 3], k: usize, max_d2: f32, out: &mut Nearest) {
        out.found.clear();
        if k == 0 || self.photons.is_empty() {
            return;
        }
        self.walk(p, max_d2, |i, d2| {
            out.push(k, d2, i);
            if out.found.len() == k {
                out.found[0].0
            } else {
                max_d2
            }
        });
    }
}

/// Put the left-balanced tree of `items` at heap slot `slot` of `heap`.
fn balance(items: &mut [Photon], heap: &mut [Photon], slot: usize) {
    let n = items.len();
    if n == 0 {
        return;
    }
    if n == 1 {
        heap[slot] = items[0];
        return;
    }
    // Split along the axis where the items spread widest.
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for ph in items.iter() {
        for a in 0..3 {
            lo[a] = lo[a].min(ph.position[a]);
            hi[a] = hi[a].max(ph.position[a]);
        }
    }
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    };
    let m = left_size(n);
    items.select_nth_unstable_by(m, |x, y| x.position[axis].total_cmp(&y.position[axis]));
    let mut median = items[m];
    median.axis = axis as u8;
    heap[slot] = median;
    let (left, rest) = items.split_at_mut(m);
    balance(left, heap, 2 * slot + 1);
    balance(&mut rest[1..], heap, 2 * slot + 2);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The decoder's power of two is `powi`'s, bit for bit, over every
    /// exponent an RGBE byte gives.
    #[test]
    fn exp2_is_powi() {
        for k in -136..=127 {
            assert_eq!(exp2(k).to_bits(), 2f32.powi(k).to_bits(), "2^{k}");
        }
    }
    use crate::sampling::SampleRng;

    fn points(n: usize, plane: bool, seed: u64) -> Vec<Photon> {
        let mut rng = SampleRng::from_seed(seed);
        (0..n)
            .map(|_| {
                let mut p = [0.0f32; 3];
                for v in &mut p {
                    *v = rng.next_f64() as f32 * 10.0 - 5.0;
                }
                if plane {
                    p[1] = 0.25;
                }
                Photon::new(p, [1.0, 0.5, 0.25], [0.0, 1.0, 0.0])
            })
            .collect()
    }

    /// The tree is a permutation of the photons in which every node splits
    /// its subtree at its own coordinate.
    #[test]
    fn the_tree_is_a_balanced_permutation() {
        for n in [0usize, 1, 2, 3, 7, 8, 100, 1000] {
            let ps = points(n, false, n as u64);
            let map = PhotonMap::build(ps.clone());
            assert_eq!(map.len(), n);
            let mut a: Vec<[u32; 3]> = ps.iter().map(|p| p.position.map(f32::to_bits)).collect();
            let mut b: Vec<[u32; 3]> = map
                .photons()
                .iter()
                .map(|p| p.position.map(f32::to_bits))
                .collect();
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b, "n = {n}");
            // Every descendant lies on its side of each ancestor's plane.
            fn check(map: &PhotonMap, i: usize, lo: [f32; 3], hi: [f32; 3]) {
                let n = map.len();
                if i >= n {
                    return;
                }
                let p = &map.photons()[i];
                for a in 0..3 {
                    assert!(p.position[a] >= lo[a] && p.position[a] <= hi[a]);
                }
                let a = p.axis as usize;
                let (mut l_hi, mut r_lo) = (hi, lo);
                l_hi[a] = p.position[a];
                r_lo[a] = p.position[a];
                check(map, 2 * i + 1, lo, l_hi);
                check(map, 2 * i + 2, r_lo, hi);
            }
            check(&map, 0, [f32::NEG_INFINITY; 3], [f32::INFINITY; 3]);
        }
    }

    /// k nearest by the tree = by brute force, for k = 1, 10, 100, in a cube
    /// and on a plane (all on one height: ties along that axis), with and
    /// without a radius.
    #[test]
    fn k_nearest_equals_brute_force() {
        for plane in [false, true] {
            let ps = points(5000, plane, 42 + u64::from(plane));
            let map = PhotonMap::build(ps.clone());
            let mut rng = SampleRng::from_seed(7);
            let mut out = Nearest::default();
            for q in 0..200 {
                let p = [0, 1, 2].map(|_| rng.next_f64() as f32 * 12.0 - 6.0);
                for k in [1usize, 10, 100] {
                    for max_d2 in [f32::INFINITY, 1.5] {
                        map.nearest(p, k, max_d2, &mut out);
                        let mut got: Vec<f32> = out.found.iter().map(|e| e.0).collect();
                        got.sort_by(f32::total_cmp);
                        let mut all: Vec<f32> = ps
                            .iter()
                            .map(|ph| {
                                let d = [0, 1, 2].map(|a| p[a] - ph.position[a]);
                                d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
                            })
                            .filter(|&d2| d2 < max_d2)
                            .collect();
                        all.sort_by(f32::total_cmp);
                        all.truncate(k);
                        assert_eq!(
                            got, all,
                            "query {q}, k {k}, radius² {max_d2}, plane {plane}"
                        );
                        // The farthest is known, full or not; a full result is a
                        // max-heap, the farthest first.
                        assert_eq!(out.farthest(), got.last().copied());
                        if out.found.len() == k {
                            assert_eq!(out.found[0].0, got[k - 1]);
                        }
                        // The indices point at photons at those distances.
                        for &(d2, i) in &out.found {
                            let ph = &map.photons()[i as usize];
                            let d = [0, 1, 2].map(|a| p[a] - ph.position[a]);
                            assert_eq!(d2, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                        }
                    }
                }
            }
        }
    }

    /// Where the pilot search's guess of the k-th distance holds too few
    /// photons (a query beside a dense cluster with a sparse halo), the search
    /// is done again within the whole radius: still the brute-force answer.
    #[test]
    fn k_nearest_is_exact_where_the_pilot_guess_is_short() {
        let mut ps = Vec::new();
        let mut rng = SampleRng::from_seed(11);
        // 400 photons within 0.01 of the origin, 2000 spread over a unit cube.
        for i in 0..2400 {
            let s = if i < 400 { 0.01 } else { 1.0 };
            let p = [0, 1, 2].map(|_| ((rng.next_f64() * 2.0 - 1.0) * s) as f32);
            ps.push(Photon::new(p, [1.0; 3], [0.0, 0.0, 1.0]));
        }
        let map = PhotonMap::build(ps.clone());
        let mut out = Nearest::default();
        for p in [[0.0f32, 0.0, 0.0], [0.02, 0.0, 0.0], [0.05, 0.05, 0.0]] {
            for k in [50usize, 450] {
                map.nearest(p, k, f32::INFINITY, &mut out);
                let mut got: Vec<f32> = out.found.iter().map(|e| e.0).collect();
                got.sort_by(f32::total_cmp);
                let mut all: Vec<f32> = ps
                    .iter()
                    .map(|ph| {
                        let d = [0, 1, 2].map(|a| p[a] - ph.position[a]);
                        d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
                    })
                    .collect();
                all.sort_by(f32::total_cmp);
                all.truncate(k);
                assert_eq!(got, all, "query {p:?}, k {k}");
            }
        }
    }

    /// The range query finds exactly the photons within the radius.
    #[test]
    fn range_query_equals_brute_force() {
        let ps = points(3000, false, 5);
        let map = PhotonMap::build(ps.clone());
        let mut rng = SampleRng::from_seed(9);
        for _ in 0..100 {
            let p = [0, 1, 2].map(|_| rng.next_f64() as f32 * 12.0 - 6.0);
            let r2 = 2.0f32;
            let mut got = Vec::new();
            map.within(p, r2, |_, d2| got.push(d2));
            got.sort_by(f32::total_cmp);
            let mut all: Vec<f32> = ps
                .iter()
                .map(|ph| {
                    let d = [0, 1, 2].map(|a| p[a] - ph.position[a]);
                    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
                })
                .filter(|&d2| d2 < r2)
                .collect();
            all.sort_by(f32::total_cmp);
            assert_eq!(got, all);
        }
    }

    /// RGBE keeps each channel within a step of 1/256 of the largest's power
    /// of two; the direction within its quantisation step.
    #[test]
    fn compact_photons_round_trip() {
        assert_eq!(std::mem::size_of::<Photon>(), 20);
        let mut rng = SampleRng::from_seed(3);
        for _ in 0..10_000 {
            let c = [0, 1, 2].map(|_| (rng.next_f64() * 1000.0).powi(2) as f32 * 1e-4);
            let d = decode_rgbe(encode_rgbe(c));
            let m = c[0].max(c[1]).max(c[2]);
            for a in 0..3 {
                assert!((d[a] - c[a]).abs() <= m / 128.0 + 1e-30, "{c:?} -> {d:?}");
            }
            let z = rng.next_f64() as f32 * 2.0 - 1.0;
            let phi = rng.next_f64() as f32 * std::f32::consts::TAU;
            let s = (1.0 - z * z).max(0.0).sqrt();
            let v = [s * phi.cos(), s * phi.sin(), z];
            let (t, p) = encode_direction(v);
            let w = decode_direction(t, p);
            let cos = v[0] * w[0] + v[1] * w[1] + v[2] * w[2];
            // Half a step of θ and of φ (π/256 and 2π/256 wide) at most.
            assert!(
                cos > (0.5f32 * 0.0123 + 0.5 * 0.0246).cos() - 1e-4,
                "{v:?} -> {w:?}"
            );
        }
        assert_eq!(decode_rgbe(encode_rgbe([0.0, -1.0, f32::NAN])), [0.0; 3]);
    }
}
