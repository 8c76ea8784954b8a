//! Hierarchical radiosity (`--solver hierarchical`): Hanrahan, Salzman &
//! Aupperle's algorithm (SIGGRAPH 1991) over a hierarchy of clusters of the
//! patches (Smits, Arvo & Greenberg 1994), so that a scene of n patches needs
//! far fewer than n² form factors.
//!
//! - **The hierarchy.** A binary tree over the patches: a node whose patches
//!   face many ways is split by their normals, one that is about flat by the
//!   patches' centres along its longest side (at the median). Each node keeps
//!   its area, centre, bounding sphere and the cone of its normals.
//! - **Links.** Starting from the root linked with itself, a pair of nodes
//!   (receiver `r`, source `s`) is linked when the error of doing so is small:
//!   an upper bound of the unoccluded form factor `F_rs` (from the spheres and
//!   normal cones) times the receiver's largest albedo times the source's
//!   radiosity (Hanrahan's *BF refinement*), against `epsilon` × the mean
//!   radiosity of the scene. Otherwise the larger node is split and its
//!   children linked in turn. Pairs that cannot see each other's front sides
//!   are dropped. A link's form factor is estimated from points on the
//!   receiver (chosen by area): to a source patch exactly (Lambert's
//!   point-to-polygon formula), to a source cluster by the point-to-point
//!   kernel at a point on it; a visibility ray each through the patch BVH. A
//!   link that sees the source only in part (a shadow's edge) is split
//!   further while it matters.
//! - **Rounds.** The first links are made with a guess of the radiosities (the
//!   emission plus the ambient term), the system is solved, and the links are
//!   made again with the solution (Hanrahan's iteration), then solved again.
//! - **Solving.** Sweeps of gathering: each node gathers `Σ F_rs B_s` over its
//!   links, then push-pull: what a node gathered is pushed down to its leaves
//!   (each reflecting it with its own albedo, `B = E + ρ H`), and the leaves'
//!   radiosities are pulled up as area-weighted means.
//!
//! Units as in [`super::radiosity`]: radiosity W·m⁻², form factors
//! dimensionless, areas m².

use std::sync::atomic::{AtomicBool, Ordering};

use luz_math::Vec3;
use rayon::prelude::*;

use crate::accel::TraversalStats;
use crate::color::Rgb;
use crate::integrator::radiosity::Solution;
use crate::sampling::{mix64, SampleRng};
use crate::warp::uniform_triangle;

/// No child: the node is a patch.
const LEAF: u32 = u32::MAX;

/// Most links a solution may make (12 bytes each).
const MAX_LINKS: usize = 100_000_000;

/// A node of the hierarchy.
#[derive(Clone, Debug)]
struct Node {
    /// Its patches: `order[start..end]`.
    start: u32,
    end: u32,
    /// Children (`LEAF` for a patch).
    children: [u32; 2],
    /// Total area, m².
    area: f64,
    /// Area-weighted centre.
    centre: Vec3,
    /// Radius of a sphere about `centre` holding all its patches.
    radius: f64,
    /// Axis of the cone of its normals, and the cosine of its half-angle
    /// (−1: any direction).
    axis: Vec3,
    cone_cos: f64,
    /// The largest channel of any of its albedos.
    albedo_max: f64,
}

/// The cluster hierarchy over a solution's patches.
pub(crate) struct Hierarchy {
    nodes: Vec<Node>,
    /// Patch indices, each node's a contiguous range.
    order: Vec<u32>,
    /// Running sum of the areas along `order` (`cum[k]` = area of `order[..k]`).
    cum: Vec<f64>,
    /// The node of each patch.
    leaf_of: Vec<u32>,
}

/// A link: receiver, source, and the form factor `F_rs`.
#[derive(Clone, Copy, Debug)]
struct Link {
    r: u32,
    s: u32,
    f: f32,
}

/// What hierarchical radiosity gives back.
pub(crate) struct Outcome {
    /// Each patch's radiosity.
    pub radiosity: Vec<Rgb>,
    /// The residual after each sweep (of the last round).
    pub residuals: Vec<f64>,
    /// Links of the final round.
    pub links: usize,
    /// Nodes of the hierarchy.
    pub nodes: usize,
}

impl Hierarchy {
    /// The hierarchy over `s`'s patches.
    pub(crate) fn build(s: &Solution) -> Hierarchy {
        let n = s.patches.len();
        let centres: Vec<Vec3> = s
            .patches
            .iter()
            .map(|p| {
                let [a, b, c] = p.corners.map(|k| s.positions[k as usize]);
                (a + b + c) / 3.0
            })
            .collect();
        let mut h = Hierarchy {
            nodes: Vec::with_capacity(2 * n),
            order: (0..n as u32).collect(),
            cum: Vec::new(),
            leaf_of: vec![0; n],
        };
        if n > 0 {
            h.split(s, &centres, 0, n);
        }
        let mut cum = Vec::with_capacity(n + 1);
        let mut sum = 0.0;
        cum.push(0.0);
        for &p in &h.order {
            sum += s.patches[p as usize].area;
            cum.push(sum);
        }
        h.cum = cum;
        for (i, node) in h.nodes.iter().enumerate() {
            if node.children[0] == LEAF {
                h.leaf_of[h.order[node.start as usize] as usize] = i as u32;
            }
        }
        h
    }

    /// Make the node of `order[start..end]` (and its subtree); its index.
    fn split(&mut self, s: &Solution, centres: &[Vec3], start: usize, end: usize) -> u32 {
        let idx = self.nodes.len() as u32;
        let ps = &self.order[start..end];
        let mut area = 0.0;
        let mut centre = Vec3::ZERO;
        let mut normal_sum = Vec3::ZERO;
        let mut albedo_max = 0.0f64;
        for &p in ps {
            let q = &s.patches[p as usize];
            area += q.area;
            centre += centres[p as usize] * q.area;
            normal_sum += q.normal * q.area;
            albedo_max = albedo_max.max(q.albedo.max_channel());
        }
        let centre = if area > 0.0 {
            centre / area
        } else {
            centres[ps[0] as usize]
        };
        let mut radius = 0.0f64;
        let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for &p in ps {
            for k in s.patches[p as usize].corners {
                let v = s.positions[k as usize];
                radius = radius.max((v - centre).length());
            }
            lo = lo.min(centres[p as usize]);
            hi = hi.max(centres[p as usize]);
        }
        let len = normal_sum.length();
        let (axis, cone_cos) = if len > 1e-9 * area.max(1e-300) {
            let axis = normal_sum / len;
            let c = ps
                .iter()
                .map(|&p| s.patches[p as usize].normal.dot(axis))
                .fold(1.0f64, f64::min);
            (axis, c)
        } else {
            (Vec3::Y, -1.0)
        };
        self.nodes.push(Node {
            start: start as u32,
            end: end as u32,
            children: [LEAF; 2],
            area,
            centre,
            radius,
            axis,
            cone_cos,
            albedo_max,
        });
        if end - start <= 1 {
            return idx;
        }
        // Patches facing many ways (a box's sides, a sphere) are parted by their
        // normals first, so that the nodes below have narrow cones.
        let mid = start + (end - start) / 2;
        let ps = &mut self.order[start..end];
        if cone_cos < 0.5 {
            let spread: [f64; 3] = std::array::from_fn(|a| {
                let (mut mn, mut mx) = (f64::INFINITY, f64::NEG_INFINITY);
                for &p in ps.iter() {
                    let v = s.patches[p as usize].normal[a];
                    mn = mn.min(v);
                    mx = mx.max(v);
                }
                mx - mn
            });
            let a = (0..3)
                .max_by(|&i, &j| spread[i].total_cmp(&spread[j]))
                .unwrap_or(0);
            ps.select_nth_unstable_by(mid - start, |&p, &q| {
                let (x, y) = (
                    s.patches[p as usize].normal[a],
                    s.patches[q as usize].normal[a],
                );
                x.total_cmp(&y).then(p.cmp(&q))
            });
        } else {
            let ext = hi - lo;
            let a = if ext.x >= ext.y && ext.x >= ext.z {
                0
            } else if ext.y >= ext.z {
                1
            } else {
                2
            };
            ps.select_nth_unstable_by(mid - start, |&p, &q| {
                centres[p as usize][a]
                    .total_cmp(&centres[q as usize][a])
                    .then(p.cmp(&q))
            });
        }
        let c0 = self.split(s, centres, start, mid);
        let c1 = self.split(s, centres, mid, end);
        self.nodes[idx as usize].children = [c0, c1];
        idx
    }

    fn is_leaf(&self, i: u32) -> bool {
        self.nodes[i as usize].children[0] == LEAF
    }

    /// Bounds of the unoccluded point-to-node form factor from points of node
    /// `r` to node `s`: the largest and the smallest over `r` (the largest
    /// infinite where their spheres overlap; both 0 where neither's front
    /// side can see the other), from the spheres and the normal cones.
    fn form_factor_bounds(&self, r: u32, s: u32) -> (f64, f64) {
        let (a, b) = (&self.nodes[r as usize], &self.nodes[s as usize]);
        let d = b.centre - a.centre;
        let dist = d.length();
        let reach = a.radius + b.radius;
        if dist <= reach * 1.000_001 || dist <= 0.0 {
            return (f64::INFINITY, 0.0);
        }
        let dir = d / dist;
        let sin_beta = reach / dist;
        let (cos_r, lo_r) = cos_bounds(a.axis, a.cone_cos, dir, sin_beta);
        let (cos_s, lo_s) = cos_bounds(b.axis, b.cone_cos, -dir, sin_beta);
        if cos_r <= 0.0 || cos_s <= 0.0 {
            return (0.0, 0.0);
        }
        let (gap, far) = (dist - reach, dist + reach);
        let k = b.area / std::f64::consts::PI;
        (
            cos_r * cos_s * k / (gap * gap),
            lo_r * lo_s * k / (far * far),
        )
    }

    /// A point uniform by area on node `i`'s patches, from three numbers in
    /// [0, 1): the patch and the point.
    fn sample_point(&self, s: &Solution, i: u32, u: f64, uv: [f64; 2]) -> (u32, Vec3) {
        let n = &self.nodes[i as usize];
        let (lo, hi) = (self.cum[n.start as usize], self.cum[n.end as usize]);
        let target = lo + u * (hi - lo);
        let range = &self.cum[n.start as usize + 1..n.end as usize + 1];
        let k = range.partition_point(|&c| c <= target).min(range.len() - 1);
        let p = self.order[n.start as usize + k];
        let [a, b, c] = s.patches[p as usize]
            .corners
            .map(|v| s.positions[v as usize]);
        let (b1, b2) = uniform_triangle(uv);
        (p, a * (1.0 - b1 - b2) + b * b1 + c * b2)
    }
}

/// The largest and the smallest cosine between a normal within the cone
/// (`axis`, half-angle `α = acos(cone_cos)`) and a direction within
/// `β = asin(sin_beta)` of `dir`: `cos(θ ∓ (α + β))` for the angle `θ` between
/// `axis` and `dir`, clamped to [0, 1] (by the angle-sum rules, no
/// trigonometric calls).
fn cos_bounds(axis: Vec3, cone_cos: f64, dir: Vec3, sin_beta: f64) -> (f64, f64) {
    if cone_cos <= -1.0 + 1e-12 {
        return (1.0, 0.0);
    }
    let sin_beta = sin_beta.clamp(0.0, 1.0);
    let cos_beta = (1.0 - sin_beta * sin_beta).sqrt();
    let cos_alpha = cone_cos.clamp(-1.0, 1.0);
    // α + β ≥ π: every direction is reached.
    if cos_alpha <= -cos_beta {
        return (1.0, 0.0);
    }
    let sin_alpha = (1.0 - cos_alpha * cos_alpha).sqrt();
    // γ = α + β.
    let cos_gamma = cos_alpha * cos_beta - sin_alpha * sin_beta;
    let sin_gamma = sin_alpha * cos_beta + cos_alpha * sin_beta;
    let cos_theta = axis.dot(dir).clamp(-1.0, 1.0);
    let sin_theta = (1.0 - cos_theta * cos_theta).sqrt();
    let upper = if cos_theta >= cos_gamma {
        1.0
    } else {
        (cos_theta * cos_gamma + sin_theta * sin_gamma).max(0.0)
    };
    let lower = if cos_gamma <= 0.0 {
        0.0
    } else {
        (cos_theta * cos_gamma - sin_theta * sin_gamma).max(0.0)
    };
    (upper, lower)
}

/// The largest cosine of [`cos_bounds`].
#[cfg(test)]
fn cos_bound(axis: Vec3, cone_cos: f64, dir: Vec3, sin_beta: f64) -> f64 {
    cos_bounds(axis, cone_cos, dir, sin_beta).0
}

/// The form factor from a point `x` with unit normal `n` to a triangle, exact
/// and unoccluded (Lambert's formula: `(1/2π) Σ θ_i (u_i × u_{i+1})·n / |u_i ×
/// u_{i+1}|` over the edges, `u_i` the unit directions to the corners), the
/// triangle first clipped to the hemisphere above `x`.
fn point_to_triangle(x: Vec3, n: Vec3, tri: [Vec3; 3]) -> f64 {
    // Clip to n·(p − x) ≥ 0 (Sutherland-Hodgman): at most four corners.
    let mut poly = [Vec3::ZERO; 4];
    let mut m = 0;
    for i in 0..3 {
        let (a, b) = (tri[i] - x, tri[(i + 1) % 3] - x);
        let (da, db) = (a.dot(n), b.dot(n));
        if da >= 0.0 {
            poly[m] = a;
            m += 1;
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            if m < 4 {
                poly[m] = a + (b - a) * t;
                m += 1;
            }
        }
    }
    if m < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..m {
        let (a, b) = (poly[i], poly[(i + 1) % m]);
        let (la, lb) = (a.length(), b.length());
        if la <= 0.0 || lb <= 0.0 {
            continue;
        }
        let (ua, ub) = (a / la, b / lb);
        let c = ua.cross(ub);
        let sin = c.length();
        if sin <= 1e-15 {
            continue;
        }
        let theta = sin.atan2(ua.dot(ub));
        sum += theta * c.dot(n) / sin;
    }
    (sum.abs() / std::f64::consts::TAU).min(1.0)
}

/// What to do with a pair of nodes.
enum Decision {
    /// Nothing passes between them.
    Drop,
    /// Link them (with the form factor bound).
    Link(f64),
    /// Link these pairs instead.
    Split([(u32, u32); 4], usize),
}

/// The refinement of one round: the hierarchy, the radiosities it is judged
/// with, and the bound.
struct Refiner<'a> {
    h: &'a Hierarchy,
    s: &'a Solution,
    /// Each node's radiosity (luminance) for the oracle.
    b: &'a [f64],
    /// `epsilon` × the scene's mean radiosity.
    threshold: f64,
    /// The floor of a source's radiosity in the oracle (so that dark sources'
    /// strong couplings are still refined).
    floor: f64,
}

impl Refiner<'_> {
    /// The oracle's error of linking `r` and `s` at this level: how much the
    /// light they pass could differ over the receiver (the form factor's
    /// spread between its bounds).
    fn error(&self, r: u32, s: u32, spread: f64) -> f64 {
        spread * self.h.nodes[r as usize].albedo_max * self.b[s as usize].max(self.floor)
    }

    fn split(&self, r: u32, s: u32) -> Decision {
        let h = self.h;
        let (lr, ls) = (h.is_leaf(r), h.is_leaf(s));
        if r == s {
            let [a, b] = h.nodes[r as usize].children;
            return Decision::Split([(a, a), (a, b), (b, a), (b, b)], 4);
        }
        let split_r = if lr {
            false
        } else if ls {
            true
        } else {
            h.nodes[r as usize].area >= h.nodes[s as usize].area
        };
        if split_r {
            let [a, b] = h.nodes[r as usize].children;
            Decision::Split([(a, s), (b, s), (0, 0), (0, 0)], 2)
        } else {
            let [a, b] = h.nodes[s as usize].children;
            Decision::Split([(r, a), (r, b), (0, 0), (0, 0)], 2)
        }
    }

    fn decide(&self, r: u32, s: u32) -> Decision {
        let h = self.h;
        let (lr, ls) = (h.is_leaf(r), h.is_leaf(s));
        if r == s && lr {
            // A flat patch does not see itself.
            return Decision::Drop;
        }
        if r == s {
            return self.split(r, s);
        }
        // Patches in one plane do not see each other.
        let (a, b) = (&h.nodes[r as usize], &h.nodes[s as usize]);
        if a.cone_cos > 1.0 - 1e-9
            && b.cone_cos > 1.0 - 1e-9
            && a.axis.dot(b.axis).abs() > 1.0 - 1e-9
            && (b.centre - a.centre).dot(a.axis).abs() <= 1e-9 * (a.radius + b.radius)
        {
            return Decision::Drop;
        }
        let (bound, lower) = h.form_factor_bounds(r, s);
        if bound == 0.0 {
            return Decision::Drop;
        }
        if (lr && ls) || self.error(r, s, bound - lower) <= self.threshold {
            return Decision::Link(bound);
        }
        self.split(r, s)
    }

    /// The form factor `F_rs` from point pairs, and whether the source was
    /// seen only in part. A source that is one patch is integrated exactly
    /// from each point of the receiver (Lambert's point-to-polygon form
    /// factor), a ray to a point on it giving the visibility; for a cluster,
    /// the point-to-point kernel `cos cos A / (π r²)` is averaged (bounded,
    /// since clusters are linked only where their spheres are apart).
    fn estimate(&self, r: u32, s: u32, bound: f64, stats: &mut TraversalStats) -> (f64, bool) {
        let (h, sol) = (self.h, self.s);
        let near = bound.is_infinite();
        let a_s = h.nodes[s as usize].area;
        let one = h.is_leaf(s).then(|| {
            let q = h.order[h.nodes[s as usize].start as usize];
            let p = &sol.patches[q as usize];
            (p, p.corners.map(|v| sol.positions[v as usize]))
        });
        // A cluster's kernel varies over it: more points.
        let k: u32 = if near { 16 } else { 4 };
        let mut rng = SampleRng::from_seed(mix64((u64::from(r) << 32 | u64::from(s)) ^ 0x4852));
        let (mut sum, mut seen, mut facing) = (0.0, 0u32, 0u32);
        // Stratified along each node's patch order (which the tree keeps
        // together in space), the source's strata in another order.
        let shift = ((rng.next_f64() * f64::from(k)) as u32).min(k - 1);
        for i in 0..k {
            let j = (i * 5 + shift) % k;
            let ur = (f64::from(i) + rng.next_f64()) / f64::from(k);
            let us = (f64::from(j) + rng.next_f64()) / f64::from(k);
            let (p, x) = h.sample_point(sol, r, ur, [rng.next_f64(), rng.next_f64()]);
            let (q, y) = h.sample_point(sol, s, us, [rng.next_f64(), rng.next_f64()]);
            if p == q {
                continue;
            }
            let (pp, qq) = (&sol.patches[p as usize], &sol.patches[q as usize]);
            let v = y - x;
            let r2 = v.dot(v);
            if r2 <= 0.0 {
                continue;
            }
            let dist = r2.sqrt();
            let d = v / dist;
            let (cx, cy) = (pp.normal.dot(d), -qq.normal.dot(d));
            let f = match one {
                Some((tri, corners)) => {
                    if (x - corners[0]).dot(tri.normal) <= 0.0 {
                        0.0
                    } else {
                        point_to_triangle(x, pp.normal, corners)
                    }
                }
                // Clusters are linked only apart (their spheres do not meet),
                // so the point kernel stays bounded: no disc needed.
                None if cx > 0.0 && cy > 0.0 => cx * cy * a_s / (std::f64::consts::PI * r2),
                None => 0.0,
            };
            if f <= 0.0 {
                continue;
            }
            facing += 1;
            let o = x + pp.normal * super::radiosity::lift(pp, x);
            let e = y + qq.normal * super::radiosity::lift(qq, y);
            let w = e - o;
            let len = w.length();
            let mut ray = super::radiosity::tri_ray(o, w / len);
            ray.t_max = (len * (1.0 - 1e-4)) as f32;
            if sol.occluded(&ray, stats) {
                continue;
            }
            seen += 1;
            sum += f;
        }
        let partial = seen > 0 && seen < facing;
        (sum / f64::from(k), partial)
    }

    /// Link `r` and `s`, or their children, into `out`.
    fn refine(&self, r: u32, s: u32, out: &mut Vec<Link>, stats: &mut TraversalStats) {
        match self.decide(r, s) {
            Decision::Drop => {}
            Decision::Split(pairs, n) => {
                for &(a, b) in &pairs[..n] {
                    self.refine(a, b, out, stats);
                }
            }
            Decision::Link(bound) => {
                let (f, partial) = self.estimate(r, s, bound, stats);
                // A shadow's edge: split further while the coupling matters.
                if partial
                    && !(self.h.is_leaf(r) && self.h.is_leaf(s))
                    && self.error(r, s, bound.min(1.0)) > self.threshold
                {
                    {
                        if let Decision::Split(pairs, n) = self.split(r, s) {
                            for &(a, b) in &pairs[..n] {
                                self.refine(a, b, out, stats);
                            }
                            return;
                        }
                    }
                }
                if f > 0.0 {
                    out.push(Link { r, s, f: f as f32 });
                }
            }
        }
    }
}

/// Node radiosities (area-weighted means of their patches') from patch ones.
fn pull(h: &Hierarchy, patch_b: &[Rgb]) -> Vec<Rgb> {
    let mut b = vec![Rgb::BLACK; h.nodes.len()];
    // Children come after their parents: fill from the end.
    for i in (0..h.nodes.len()).rev() {
        let n = &h.nodes[i];
        b[i] = if n.children[0] == LEAF {
            patch_b[h.order[n.start as usize] as usize]
        } else {
            let [c0, c1] = n.children;
            let (a0, a1) = (h.nodes[c0 as usize].area, h.nodes[c1 as usize].area);
            if n.area > 0.0 {
                (b[c0 as usize] * a0 + b[c1 as usize] * a1) / n.area
            } else {
                Rgb::BLACK
            }
        };
    }
    b
}

/// Hierarchical radiosity over `s`'s patches: links at error `epsilon`, solved
/// to relative residual `tol`.
pub(crate) fn solve(
    s: &Solution,
    epsilon: f64,
    tol: f64,
    cancel: &AtomicBool,
) -> Result<Outcome, String> {
    let h = Hierarchy::build(s);
    let total_area: f64 = s.patches.iter().map(|p| p.area).sum();
    // The first guess: emission plus the ambient term of all that is emitted.
    let mut emitted = Rgb::BLACK;
    let mut mean_albedo = Rgb::BLACK;
    for p in &s.patches {
        emitted += p.emission * p.area;
        mean_albedo += p.albedo * p.area;
    }
    let (emitted, mean_albedo) = if total_area > 0.0 {
        (emitted / total_area, mean_albedo / total_area)
    } else {
        (Rgb::BLACK, Rgb::BLACK)
    };
    let ambient = Rgb::new(
        emitted.r / (1.0 - mean_albedo.r.min(0.99)),
        emitted.g / (1.0 - mean_albedo.g.min(0.99)),
        emitted.b / (1.0 - mean_albedo.b.min(0.99)),
    );
    let mut patch_b: Vec<Rgb> = s
        .patches
        .iter()
        .map(|p| p.emission + p.albedo * ambient)
        .collect();
    let mut residuals = Vec::new();
    let mut links = Vec::new();
    for _round in 0..2 {
        let node_b: Vec<f64> = pull(&h, &patch_b)
            .iter()
            .map(|c| c.luminance().max(0.0))
            .collect();
        let mean = if total_area > 0.0 {
            s.patches
                .iter()
                .zip(&patch_b)
                .map(|(p, b)| b.luminance().max(0.0) * p.area)
                .sum::<f64>()
                / total_area
        } else {
            0.0
        };
        let refiner = Refiner {
            h: &h,
            s,
            b: &node_b,
            threshold: epsilon * mean.max(1e-300),
            floor: 0.25 * mean,
        };
        links = make_links(&refiner, cancel)?;
        let (b, r) = gather(&h, s, &links, &patch_b, tol, cancel);
        patch_b = b;
        residuals = r;
        if cancel.load(Ordering::Relaxed) {
            return Err(super::radiosity::stopped("solving hierarchical radiosity"));
        }
    }
    Ok(Outcome {
        radiosity: patch_b,
        residuals,
        links: links.len(),
        nodes: h.nodes.len(),
    })
}

/// The links of one round: the pairs split breadth-first from (root, root)
/// until there are enough to share among the threads, then each refined on
/// its own (in order, so the links are the same on any thread count).
fn make_links(refiner: &Refiner, cancel: &AtomicBool) -> Result<Vec<Link>, String> {
    let mut frontier: Vec<(u32, u32)> = vec![(0, 0)];
    let mut done: Vec<(u32, u32)> = Vec::new();
    for _ in 0..24 {
        if frontier.len() >= 4096 {
            break;
        }
        let mut next = Vec::with_capacity(frontier.len() * 2);
        for &(r, s) in &frontier {
            match refiner.decide(r, s) {
                Decision::Drop => {}
                Decision::Link(_) => done.push((r, s)),
                Decision::Split(pairs, n) => next.extend_from_slice(&pairs[..n]),
            }
        }
        frontier = next;
        if frontier.is_empty() {
            break;
        }
    }
    done.extend(frontier);
    let too_many = AtomicBool::new(false);
    let parts: Vec<Vec<Link>> = done
        .par_chunks(16)
        .map(|chunk| {
            let mut out = Vec::new();
            let mut stats = TraversalStats::default();
            if cancel.load(Ordering::Relaxed) || too_many.load(Ordering::Relaxed) {
                return out;
            }
            for &(r, s) in chunk {
                refiner.refine(r, s, &mut out, &mut stats);
            }
            if out.len() > MAX_LINKS / 64 && luz_scene::budget::exceeded() {
                too_many.store(true, Ordering::Relaxed);
            }
            out
        })
        .collect();
    if cancel.load(Ordering::Relaxed) {
        return Err(super::radiosity::stopped("linking the patches"));
    }
    let total: usize = parts.iter().map(Vec::len).sum();
    if too_many.into_inner() || total > MAX_LINKS {
        return Err(format!(
            "hierarchical radiosity: more than {} links; give a larger --link-error or --patch-size",
            total.min(MAX_LINKS)
        ));
    }
    let mut links = Vec::with_capacity(total);
    for p in parts {
        links.extend(p);
    }
    Ok(links)
}

/// Solve over the links, from the radiosities `start`: sweeps of gathering
/// and push-pull until the largest change of a patch's radiosity is below
/// `tol` × the largest radiosity. The patch radiosities and the residual of
/// each sweep.
fn gather(
    h: &Hierarchy,
    s: &Solution,
    links: &[Link],
    start: &[Rgb],
    tol: f64,
    cancel: &AtomicBool,
) -> (Vec<Rgb>, Vec<f64>) {
    // The links by receiver (a node's sources in one run).
    let mut by_r: Vec<u32> = vec![0; h.nodes.len() + 1];
    for l in links {
        by_r[l.r as usize + 1] += 1;
    }
    for i in 0..h.nodes.len() {
        by_r[i + 1] += by_r[i];
    }
    let mut fill = by_r.clone();
    let mut sources: Vec<(u32, f32)> = vec![(0, 0.0); links.len()];
    for l in links {
        let k = &mut fill[l.r as usize];
        sources[*k as usize] = (l.s, l.f);
        *k += 1;
    }
    let mut patch_b = start.to_vec();
    let mut residuals = Vec::new();
    for _ in 0..1000 {
        if cancel.load(Ordering::Relaxed) {
            break;
        }
        let node_b = pull(h, &patch_b);
        // What each node gathers over its links.
        let gathered: Vec<Rgb> = (0..h.nodes.len())
            .into_par_iter()
            .with_min_len(1024)
            .map(|i| {
                let mut g = Rgb::BLACK;
                for &(j, f) in &sources[by_r[i] as usize..by_r[i + 1] as usize] {
                    g += node_b[j as usize] * f64::from(f);
                }
                g
            })
            .collect();
        // Push: each patch reflects what it and its ancestors gathered.
        let mut down = vec![Rgb::BLACK; h.nodes.len()];
        let mut change = 0.0f64;
        let mut top = 0.0f64;
        let mut new_b = patch_b.clone();
        for i in 0..h.nodes.len() {
            let n = &h.nodes[i];
            let here = down[i] + gathered[i];
            if n.children[0] == LEAF {
                let p = h.order[n.start as usize] as usize;
                let q = &s.patches[p];
                let b = q.emission + q.albedo * here;
                change = change.max((b - patch_b[p]).map(f64::abs).max_channel());
                top = top.max(b.max_channel());
                new_b[p] = b;
            } else {
                for c in n.children {
                    down[c as usize] = here;
                }
            }
        }
        patch_b = new_b;
        let r = if top > 0.0 { change / top } else { 0.0 };
        residuals.push(r);
        if r < tol {
            break;
        }
    }
    (patch_b, residuals)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lambert's point-to-polygon form factor against the closed forms: a
    /// point under the corner of a 1 × 1 square at height 1 (two triangles)
    /// sees 0.1385 of it, and a huge triangle far below the horizon nothing.
    #[test]
    fn point_to_triangle_matches_the_closed_forms() {
        // Differential area to a parallel rectangle a × b at distance c with
        // a corner above it: (1/2π)(A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²)
        // atan(A/√(1+B²))), A = a/c, B = b/c.
        let closed = |a: f64, b: f64| {
            let (sa, sb) = ((1.0 + a * a).sqrt(), (1.0 + b * b).sqrt());
            (a / sa * (b / sa).atan() + b / sb * (a / sb).atan()) / std::f64::consts::TAU
        };
        let (x, n) = (Vec3::ZERO, Vec3::Z);
        let q = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 2.0, 1.0),
            Vec3::new(0.0, 2.0, 1.0),
        ];
        let f = point_to_triangle(x, n, [q[0], q[1], q[2]])
            + point_to_triangle(x, n, [q[0], q[2], q[3]]);
        assert!(
            (f - closed(1.0, 2.0)).abs() < 1e-12,
            "{f} against {}",
            closed(1.0, 2.0)
        );
        // The same square lying half below the horizon: only the upper half counts.
        let t = [
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 1.0),
        ];
        let half = point_to_triangle(x, n, t);
        let t2 = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 1.0),
        ];
        assert!((half - point_to_triangle(x, n, t2)).abs() < 1e-12);
        let below = [
            Vec3::new(-100.0, -100.0, -1.0),
            Vec3::new(100.0, -100.0, -1.0),
            Vec3::new(0.0, 100.0, -1.0),
        ];
        assert_eq!(point_to_triangle(x, n, below), 0.0);
        // A huge triangle above covers the hemisphere: F → 1.
        let above = [
            Vec3::new(-1e6, -1e6, 1.0),
            Vec3::new(1e6, -1e6, 1.0),
            Vec3::new(0.0, 1e6, 1.0),
        ];
        assert!((point_to_triangle(x, n, above) - 1.0).abs() < 1e-4);
    }

    /// The cone bound: a normal along the direction sees it fully; one
    /// turned away by more than the cone and the spread cannot.
    #[test]
    fn cosine_bounds_cover_the_cones() {
        assert_eq!(cos_bound(Vec3::Z, 1.0, Vec3::Z, 0.0), 1.0);
        assert!(cos_bound(Vec3::Z, 1.0, -Vec3::Z, 0.1) == 0.0);
        // 60° away, no spread: cos 60°.
        let d = Vec3::new(3f64.sqrt() / 2.0, 0.0, 0.5);
        assert!((cos_bound(Vec3::Z, 1.0, d, 0.0) - 0.5).abs() < 1e-12);
        // A cone of 30° and a spread of 30° reach it fully.
        let c = cos_bound(
            Vec3::Z,
            (30f64).to_radians().cos(),
            d,
            30f64.to_radians().sin(),
        );
        assert!((c - 1.0).abs() < 1e-9, "{c}");
        // A cone of 10° and a spread of 20°: cos 30°.
        let c = cos_bound(
            Vec3::Z,
            (10f64).to_radians().cos(),
            d,
            20f64.to_radians().sin(),
        );
        assert!((c - 30f64.to_radians().cos()).abs() < 1e-9, "{c}");
        // 100° away with a cone of 5°: cos 95° < 0, nothing.
        let far = Vec3::new(100f64.to_radians().sin(), 0.0, 100f64.to_radians().cos());
        assert_eq!(cos_bound(Vec3::Z, (5f64).to_radians().cos(), far, 0.0), 0.0);
        // A cone of 170° and a spread of 20° reach every direction.
        let c = cos_bound(
            Vec3::Z,
            (170f64).to_radians().cos(),
            -Vec3::Z,
            20f64.to_radians().sin(),
        );
        assert!((c - 1.0).abs() < 1e-9, "{c}");
        // Any normal: 1.
        assert_eq!(cos_bound(Vec3::Z, -1.0, -Vec3::Z, 0.0), 1.0);
    }
}
