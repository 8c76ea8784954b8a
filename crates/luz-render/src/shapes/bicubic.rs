//! POV-Ray's `bicubic_patch`: a bicubic Bézier surface drawn, as POV-Ray
//! draws it, as flat triangles. The patch is halved by de Casteljau's rule
//! along u and v (both while fewer than `u_steps` and `v_steps` halvings were
//! made, then along the one left) until a piece is flat enough (every control
//! point nearer than `flatness` to the plane of three of its corners, measured
//! where the patch is placed in the world, as POV-Ray measures it on its
//! transformed points) or the steps are used up. Each piece is the two
//! triangles (P00, P03, P33) and (P00, P33, P30) of its corners; patch types 0
//! and 1 make the same pieces (POV-Ray's type 0 only halves again for every
//! ray). A tree of the pieces' control-point boxes finds the triangles a ray
//! can meet.
//!
//! The normal is the blend, by the hit's barycentric coordinates, of the
//! patch's exact unit normals `∂u × ∂v` at the triangle's corners (POV-Ray's
//! smooth shading; `+x` where the patch is degenerate). The uv is the hit's
//! (u, v) blended the same way, taken through `uv_vectors` as POV-Ray maps it:
//! v runs from the first uv vector to the second, u from the first pair to the
//! last. A patch is not closed: never inside. The area is its triangles'; the
//! tessellation splits them to the size asked for.

use luz_math::{Bounds3, Ray, Transform, Vec3};
use luz_scene::{BicubicPatchData, MAX_PATCH_STEPS};

use super::{subdivide, triangle_area, HitSink, ShapeHit, Surface};

/// POV-Ray's tolerance on degenerate lengths and products.
const TINY: f64 = 1e-10;

type Patch = [[Vec3; 4]; 4];

/// A piece to build: its control points and its (u, v) range.
type Span = (Patch, (f64, f64), (f64, f64));

/// A node of the subdivision tree: the box of its control points and either
/// its children (`count` of them from `first` in `nodes`) or, with `count` 0,
/// the piece `first` in `pieces`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Bounds3,
    first: u32,
    count: u32,
}

/// A piece's corners P00, P03, P33, P30 and its (u, v) range.
#[derive(Clone, Copy, Debug)]
struct Piece {
    corners: [Vec3; 4],
    u: (f64, f64),
    v: (f64, f64),
}

impl Piece {
    /// The (u, v) of corner `k` (in the order of `corners`).
    fn corner_uv(&self, k: usize) -> (f64, f64) {
        match k {
            0 => (self.u.0, self.v.0),
            1 => (self.u.0, self.v.1),
            2 => (self.u.1, self.v.1),
            _ => (self.u.1, self.v.0),
        }
    }
}

/// The corners of triangle `tri` (0 or 1) of a piece.
const TRIANGLES: [[usize; 3]; 2] = [[0, 1, 2], [0, 2, 3]];

/// A bicubic patch prepared for intersection.
#[derive(Debug)]
pub struct BicubicGeometry {
    points: Patch,
    uv_vectors: [(f64, f64); 4],
    nodes: Vec<Node>,
    pieces: Vec<Piece>,
    bounds: Bounds3,
}

/// The halves of a cubic's control points at its middle (de Casteljau).
fn halve(p: [Vec3; 4]) -> ([Vec3; 4], [Vec3; 4]) {
    let a = (p[0] + p[1]) * 0.5;
    let m = (p[1] + p[2]) * 0.5;
    let c = (p[2] + p[3]) * 0.5;
    let b = (a + m) * 0.5;
    let d = (m + c) * 0.5;
    let e = (b + d) * 0.5;
    ([p[0], a, b, e], [e, d, c, p[3]])
}

/// The patch halved along u (the first index): the lower and upper halves.
fn split_u(p: &Patch) -> (Patch, Patch) {
    let (mut lo, mut hi) = (*p, *p);
    for j in 0..4 {
        let (a, b) = halve([p[0][j], p[1][j], p[2][j], p[3][j]]);
        for i in 0..4 {
            lo[i][j] = a[i];
            hi[i][j] = b[i];
        }
    }
    (lo, hi)
}

/// The patch halved along v (the second index).
fn split_v(p: &Patch) -> (Patch, Patch) {
    let (mut lo, mut hi) = (*p, *p);
    for i in 0..4 {
        let (a, b) = halve(p[i]);
        lo[i] = a;
        hi[i] = b;
    }
    (lo, hi)
}

/// How far the control points stray from the plane of three corners of the
/// piece (P00, P03 and P30, or P00, P33 and P30 where P00 and P03 meet);
/// `None` where the corners give no plane.
fn flatness(p: &Patch) -> Option<f64> {
    let apart = |a: Vec3, b: Vec3| (a - b).length() >= TINY;
    let (a, b, c) = if apart(p[0][0], p[0][3]) {
        (p[0][0], p[0][3], p[3][0])
    } else {
        (p[0][0], p[3][3], p[3][0])
    };
    if !apart(a, b) || !apart(b, c) {
        return None;
    }
    let (e1, e2) = (a - b, c - b);
    let n = e1.cross(e2);
    let nn = n.length_squared();
    if nn <= TINY * e1.length_squared() * e2.length_squared() {
        return None;
    }
    let n = n / nn.sqrt();
    let d = n.dot(a);
    Some(
        p.iter()
            .flatten()
            .map(|q| (n.dot(*q) - d).abs())
            .fold(0.0, f64::max),
    )
}

/// The box of a piece's control points.
fn patch_bounds(p: &Patch) -> Bounds3 {
    p.iter()
        .flatten()
        .fold(Bounds3::EMPTY, |b, q| b.include(*q))
}

/// The builder's settings and output.
struct Builder<'a> {
    u_steps: u32,
    v_steps: u32,
    flatness: f64,
    world: Option<&'a Transform>,
    nodes: Vec<Node>,
    pieces: Vec<Piece>,
}

impl Builder<'_> {
    /// Whether a piece is flat enough, measured where it is placed.
    fn flat(&self, p: &Patch) -> bool {
        let placed = match self.world {
            Some(t) => p.map(|row| row.map(|q| t.point(q))),
            None => *p,
        };
        flatness(&placed).is_some_and(|d| d < self.flatness)
    }

    /// Node `at` (already pushed) for the piece `p` over `u × v`, at `depth`.
    fn build(&mut self, at: usize, p: &Patch, u: (f64, f64), v: (f64, f64), depth: u32) {
        let more_u = depth < self.u_steps;
        let more_v = depth < self.v_steps;
        if self.flat(p) || !(more_u || more_v) {
            self.nodes[at].first = self.pieces.len() as u32;
            self.pieces.push(Piece {
                corners: [p[0][0], p[0][3], p[3][3], p[3][0]],
                u,
                v,
            });
            return;
        }
        let (um, vm) = ((u.0 + u.1) * 0.5, (v.0 + v.1) * 0.5);
        let mut children: Vec<Span> = Vec::with_capacity(4);
        if more_u && more_v {
            let (lo, hi) = split_u(p);
            let (a, b) = split_v(&lo);
            let (c, d) = split_v(&hi);
            children.push((a, (u.0, um), (v.0, vm)));
            children.push((b, (u.0, um), (vm, v.1)));
            children.push((c, (um, u.1), (v.0, vm)));
            children.push((d, (um, u.1), (vm, v.1)));
        } else if more_u {
            let (a, b) = split_u(p);
            children.push((a, (u.0, um), v));
            children.push((b, (um, u.1), v));
        } else {
            let (a, b) = split_v(p);
            children.push((a, u, (v.0, vm)));
            children.push((b, u, (vm, v.1)));
        }
        let first = self.nodes.len();
        self.nodes[at].first = first as u32;
        self.nodes[at].count = children.len() as u32;
        for (q, _, _) in &children {
            self.nodes.push(Node {
                bounds: patch_bounds(q),
                first: 0,
                count: 0,
            });
        }
        for (k, (q, cu, cv)) in children.iter().enumerate() {
            self.build(first + k, q, *cu, *cv, depth + 1);
        }
    }
}

/// Whether the ray meets the box (padded a little, since flat pieces have
/// flat boxes) within `(t_min, t_max)`.
fn meets(b: &Bounds3, o: Vec3, inv: Vec3, t_min: f64, t_max: f64) -> bool {
    let pad = 1e-9 * (1.0 + b.diagonal().length());
    let (mut t0, mut t1) = (t_min, t_max);
    for a in 0..3 {
        let (lo, hi) = (b.min[a] - pad, b.max[a] + pad);
        if inv[a].is_infinite() {
            if o[a] < lo || o[a] > hi {
                return false;
            }
            continue;
        }
        let (mut ta, mut tb) = ((lo - o[a]) * inv[a], (hi - o[a]) * inv[a]);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
        if t0 > t1 {
            return false;
        }
    }
    true
}

impl BicubicGeometry {
    /// The patch of `d`; `world` (its world_from_object, when fixed) is where
    /// the flatness is measured. `None` when a control point is not finite.
    pub fn new(d: &BicubicPatchData, world: Option<&Transform>) -> Option<BicubicGeometry> {
        if !d.points.iter().flatten().all(|p| p.is_finite()) {
            return None;
        }
        let bounds = patch_bounds(&d.points);
        let mut b = Builder {
            u_steps: d.u_steps.min(MAX_PATCH_STEPS),
            v_steps: d.v_steps.min(MAX_PATCH_STEPS),
            flatness: d.flatness,
            world,
            nodes: vec![Node {
                bounds,
                first: 0,
                count: 0,
            }],
            pieces: Vec::new(),
        };
        b.build(0, &d.points, (0.0, 1.0), (0.0, 1.0), 0);
        Some(BicubicGeometry {
            points: d.points,
            uv_vectors: d.uv_vectors,
            nodes: b.nodes,
            pieces: b.pieces,
            bounds,
        })
    }

    /// The point, ∂u and ∂v of the exact patch at (u, v).
    fn eval(&self, u: f64, v: f64) -> (Vec3, Vec3, Vec3) {
        let basis = |s: f64| {
            let r = 1.0 - s;
            (
                [r * r * r, 3.0 * s * r * r, 3.0 * s * s * r, s * s * s],
                [
                    -3.0 * r * r,
                    3.0 * r * r - 6.0 * s * r,
                    6.0 * s * r - 3.0 * s * s,
                    3.0 * s * s,
                ],
            )
        };
        let ((bu, du), (bv, dv)) = (basis(u), basis(v));
        let (mut p, mut pu, mut pv) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
        for i in 0..4 {
            for j in 0..4 {
                let q = self.points[i][j];
                p += q * (bu[i] * bv[j]);
                pu += q * (du[i] * bv[j]);
                pv += q * (bu[i] * dv[j]);
            }
        }
        (p, pu, pv)
    }

    /// The exact patch's unit normal at (u, v); `+x` where it has none.
    fn patch_normal(&self, u: f64, v: f64) -> Vec3 {
        let (_, pu, pv) = self.eval(u, v);
        let n = pu.cross(pv);
        let nn = n.length_squared();
        if nn > TINY * pu.length_squared() * pv.length_squared() && nn > 0.0 {
            n / nn.sqrt()
        } else {
            Vec3::X
        }
    }

    /// The piece and its triangle's corners for a hit.
    fn triangle(&self, hit: &ShapeHit) -> Option<(&Piece, [usize; 3])> {
        let piece = self.pieces.get(hit.index as usize / 2)?;
        Some((piece, TRIANGLES[hit.index as usize % 2]))
    }

    /// The hit's (u, v) on the patch.
    fn patch_uv(&self, hit: &ShapeHit) -> (f64, f64) {
        let Some((piece, c)) = self.triangle(hit) else {
            return (0.0, 0.0);
        };
        let (a, b) = hit.uv;
        let r = 1.0 - a - b;
        let (p0, p1, p2) = (
            piece.corner_uv(c[0]),
            piece.corner_uv(c[1]),
            piece.corner_uv(c[2]),
        );
        (
            r * p0.0 + a * p1.0 + b * p2.0,
            r * p0.1 + a * p1.1 + b * p2.1,
        )
    }

    /// The triangles of the pieces, their normals along the patch's.
    fn triangles(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        self.pieces.iter().flat_map(|p| {
            let c = p.corners;
            [[c[0], c[2], c[1]], [c[0], c[3], c[2]]]
        })
    }
}

/// The ray's hit on the triangle `v` in `(t_min, t_max)`: its distance and the
/// barycentric coordinates of `v[1]` and `v[2]` (edges included).
fn hit_triangle(o: Vec3, d: Vec3, v: [Vec3; 3], t_min: f64, t_max: f64) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
    let n = e1.cross(e2);
    let nn = n.length_squared();
    if nn <= TINY * e1.length_squared() * e2.length_squared() || nn == 0.0 {
        return None;
    }
    let n = n / nn.sqrt();
    let dn = d.dot(n);
    if dn.abs() < TINY * d.length() {
        return None;
    }
    let t = (v[0] - o).dot(n) / dn;
    if !(t > t_min && t < t_max) {
        return None;
    }
    let q = o + d * t - v[0];
    // q = a e1 + b e2, solved in the plane.
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (q1, q2) = (q.dot(e1), q.dot(e2));
    let det = d11 * d22 - d12 * d12;
    if det == 0.0 {
        return None;
    }
    let a = (q1 * d22 - q2 * d12) / det;
    let b = (q2 * d11 - q1 * d12) / det;
    (a >= 0.0 && b >= 0.0 && a + b <= 1.0).then_some((t, a, b))
}

impl Surface for BicubicGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let (o, d) = (ray.origin, ray.direction);
        let inv = Vec3::ONE.div_elem(d);
        // Depth first; at most 3 siblings wait per level.
        let mut stack = [0u32; 4 * (MAX_PATCH_STEPS as usize + 1)];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if !meets(&node.bounds, o, inv, t_min, t_max) {
                continue;
            }
            if node.count > 0 {
                for k in 0..node.count {
                    stack[top] = node.first + k;
                    top += 1;
                }
                continue;
            }
            let piece = &self.pieces[node.first as usize];
            for (tri, c) in TRIANGLES.iter().enumerate() {
                let v = c.map(|k| piece.corners[k]);
                if let Some((t, a, b)) = hit_triangle(o, d, v, t_min, t_max) {
                    hits.push(ShapeHit {
                        t,
                        index: node.first * 2 + tri as u32,
                        uv: (a, b),
                    });
                }
            }
        }
    }

    fn inside(&self, _p: Vec3) -> bool {
        false
    }

    fn normal(&self, _p: Vec3, hit: &ShapeHit) -> Vec3 {
        let Some((piece, c)) = self.triangle(hit) else {
            return Vec3::X;
        };
        let (a, b) = hit.uv;
        let w = [1.0 - a - b, a, b];
        let mut n = Vec3::ZERO;
        for (k, &corner) in c.iter().enumerate() {
            let (u, v) = piece.corner_uv(corner);
            n += self.patch_normal(u, v) * w[k];
        }
        let nn = n.length_squared();
        if nn > TINY {
            n / nn.sqrt()
        } else {
            Vec3::X
        }
    }

    fn area(&self) -> Option<f64> {
        Some(self.triangles().map(|t| triangle_area(&t)).sum())
    }

    fn uv(&self, _p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let (u, v) = self.patch_uv(hit);
        let st = &self.uv_vectors;
        let lerp =
            |a: (f64, f64), b: (f64, f64), s: f64| (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1));
        let low = lerp(st[0], st[1], v);
        let high = lerp(st[3], st[2], v);
        lerp(low, high, u)
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        let mut out = Vec::new();
        for t in self.triangles() {
            subdivide(t, size, &mut out);
        }
        out
    }
}
