//! POV-Ray's `sphere_sweep`: a sphere whose centre `C(u)` and radius `r(u)`
//! follow a spline through the modelling spheres, segment by segment (linear;
//! Catmull-Rom or uniform B-spline cubics over four spheres at a time).
//!
//! The surface is found as POV-Ray finds it, on the whole line of the ray:
//! the spheres at the segments' ends; each segment's closing discs (where the
//! plane of the envelope's circle at u = 0 and u = 1 lies within the sphere
//! there); and the envelope, where `F(u, t) = |O + t D - C(u)|² - r(u)²` and
//! `∂F/∂u` both vanish: with `D` a unit vector, `F = t² + 2 a(u) t + b(u)`
//! and `∂F/∂u = 2 a' t + b'`, so `t = -b' / 2a'` and
//! `b'² - 4 a a' b' + 4 a'² b = 0`, of degree 2 for linear segments and 10 for
//! cubic ones, solved on [0, 1] by Sturm sequences (POV-Ray's way) and by
//! bisecting the sign changes on a grid (the sequence, in floating point,
//! loses roots of the ill-conditioned degree-10 form). A linear root gives
//! its `t` directly (unless `a'` nearly vanishes); a cubic root gives both
//! hits of the ray with the sphere at `u` (POV-Ray's workaround for its
//! direct form), each brought onto the envelope by Newton's steps on the pair
//! `F = ∂F/∂u = 0`. Sorted, a hit is kept where the inside changes across it
//! (POV-Ray keeps them by a count of entries and exits from the hits'
//! normals, which goes wrong where a ray enters an end sphere and the tube
//! beside it at once), once where two candidates meet.
//! Hits nearer than `tolerance` are dropped.
//!
//! Inside is inside some sphere of the family: `F(u) ≤ 0` somewhere on
//! [0, 1], at an end or where `F'` vanishes. (POV-Ray's test asks for a root
//! of `F` on [0, 1], which misses points within every sphere of a short,
//! thick segment.) Normals: from the centre `C(u)` of the hit's sphere; a
//! closing disc's along the spline's tangent. The uv is the
//! place along the sweep (segments over [0, 1]) and the normal's turn about
//! y. Tessellation: rings of the envelope's circles along each segment,
//! spherical caps at the two ends and, for linear sweeps, whole spheres at
//! the inner joints; the area is that tessellation's.

use std::cell::RefCell;

use luz_math::{poly::roots_in, Bounds3, Ray, Vec3};
use luz_scene::{SphereSweepData, SweepSpline};

use super::{direction_uv, segments, triangle_area, HitSink, ShapeHit, Surface};

/// POV-Ray's small numbers: degenerate products, the slope of a linear root
/// below which the sphere at the root is intersected instead, and the
/// farthest hit.
const TINY: f64 = 1e-10;
const FLAT_SLOPE: f64 = 1e-4;
const FAR: f64 = 1e7;

/// One segment: `C(u) = Σ c[k] u^k`, `r(u) = Σ r[k] u^k` on [0, 1].
#[derive(Clone, Copy, Debug)]
struct Segment {
    c: [Vec3; 4],
    r: [f64; 4],
    bounds: Bounds3,
}

impl Segment {
    fn center(&self, u: f64) -> Vec3 {
        ((self.c[3] * u + self.c[2]) * u + self.c[1]) * u + self.c[0]
    }
    fn radius(&self, u: f64) -> f64 {
        super::cubic(&self.r, u)
    }
    fn center_slope(&self, u: f64) -> Vec3 {
        (self.c[3] * (3.0 * u) + self.c[2] * 2.0) * u + self.c[1]
    }
    fn radius_slope(&self, u: f64) -> f64 {
        super::cubic_slope(&self.r, u)
    }
}

/// A hit on the ray's line, before the boundary is picked: its distance
/// along the unit direction and what it hit (segment, u, disc).
#[derive(Clone, Copy, Debug)]
struct LineHit {
    t: f64,
    segment: u32,
    u: f64,
    disc: bool,
}

thread_local! {
    /// Per-thread scratch for one ray's hits (no allocation per ray).
    static SCRATCH: RefCell<Vec<LineHit>> = const { RefCell::new(Vec::new()) };
}

/// A sphere sweep prepared for intersection.
#[derive(Debug)]
pub struct SphereSweepGeometry {
    segments: Vec<Segment>,
    /// Linear segments (no inner joint is smooth).
    linear: bool,
    tolerance: f64,
    bounds: Bounds3,
}

/// Product of two polynomials (lowest power first) added into `out`, scaled by `k`.
fn mul_add(a: &[f64], b: &[f64], k: f64, out: &mut [f64]) {
    for (i, &x) in a.iter().enumerate() {
        if x == 0.0 {
            continue;
        }
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += k * x * y;
        }
    }
}

/// The derivative of a polynomial (lowest power first).
fn slope<const N: usize, const M: usize>(p: &[f64; N]) -> [f64; M] {
    let mut d = [0.0; M];
    for k in 1..N {
        d[k - 1] = k as f64 * p[k];
    }
    d
}

/// `p(u)`, lowest power first.
fn poly_at(p: &[f64], u: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, &c| acc * u + c)
}

/// Cells of the grid on which [`unit_roots`] looks for sign changes.
const GRID: usize = 64;

/// The real roots of `p` (lowest power first, degree at most 10) in [0, 1],
/// ascending, to `out`: the Sturm sequence's, and every sign change on a grid
/// of [`GRID`] cells found by bisection, since the sequence, in floating
/// point, can miss a root of the ill-conditioned degree-10 polynomial of a
/// cubic segment.
fn unit_roots(p: &[f64]) -> UnitRoots {
    let mut out = UnitRoots {
        v: [0.0; 10 + GRID],
        n: 0,
    };
    let mut hi = [0.0; 11];
    let n = p.len();
    for (k, &c) in p.iter().enumerate() {
        hi[n - 1 - k] = c;
    }
    for &u in roots_in(&hi[..n], -1e-9, 1.0 + 1e-9).iter() {
        if (0.0..=1.0).contains(&u) {
            out.push(u);
        }
    }
    let sturm = out.n;
    let mut a = 0.0;
    let mut fa = poly_at(p, a);
    for k in 1..=GRID {
        let b = super::fraction(k, GRID);
        let fb = poly_at(p, b);
        if (fa < 0.0) != (fb < 0.0) && fa != 0.0 && fb != 0.0 {
            let (mut lo, mut up, mut flo) = (a, b, fa);
            for _ in 0..60 {
                let mid = 0.5 * (lo + up);
                let fm = poly_at(p, mid);
                if fm == 0.0 {
                    (lo, up) = (mid, mid);
                    break;
                }
                if (fm < 0.0) == (flo < 0.0) {
                    (lo, flo) = (mid, fm);
                } else {
                    up = mid;
                }
            }
            let u = 0.5 * (lo + up);
            if !out.v[..sturm].iter().any(|r| (r - u).abs() < 1e-7) {
                out.push(u);
            }
        }
        (a, fa) = (b, fb);
    }
    out.v[..out.n].sort_by(f64::total_cmp);
    out
}

/// The roots [`unit_roots`] found (no allocation).
struct UnitRoots {
    v: [f64; 10 + GRID],
    n: usize,
}

impl UnitRoots {
    fn push(&mut self, u: f64) {
        if self.n < self.v.len() {
            self.v[self.n] = u;
            self.n += 1;
        }
    }
    fn iter(&self) -> std::slice::Iter<'_, f64> {
        self.v[..self.n].iter()
    }
}

/// Newton's steps on the envelope's pair `F(u, t) = 0`, `∂F/∂u = 0` from a
/// hit `t` of the sphere at `u` (a root of the eliminated polynomial, whose
/// rounding leaves the sphere's hit a little inside the sweep); `None` when
/// they do not settle in the segment.
fn polish(g: &Segment, o: Vec3, d: Vec3, mut u: f64, mut t: f64) -> Option<(f64, f64)> {
    let start = t;
    for _ in 0..8 {
        let w = o + d * t - g.center(u);
        let (c1, r, r1) = (g.center_slope(u), g.radius(u), g.radius_slope(u));
        let c2 = g.c[2] * 2.0 + g.c[3] * (6.0 * u);
        let r2 = 2.0 * g.r[2] + 6.0 * g.r[3] * u;
        let f = w.dot(w) - r * r;
        let fu = -2.0 * (w.dot(c1) + r * r1);
        let (f_t, fu_t) = (2.0 * d.dot(w), -2.0 * d.dot(c1));
        let fu_u = 2.0 * (c1.dot(c1) - w.dot(c2) - r1 * r1 - r * r2);
        let det = f_t * fu_u - fu * fu_t;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let dt = (f * fu_u - fu * fu) / det;
        let du = (f_t * fu - f * fu_t) / det;
        t -= dt;
        u -= du;
        if !(t.is_finite() && u.is_finite()) {
            return None;
        }
        if dt.abs() <= 1e-14 * (1.0 + t.abs()) && du.abs() <= 1e-14 {
            break;
        }
    }
    let near = (t - start).abs() <= 0.1 * (1.0 + g.radius(u).abs());
    ((-1e-9..=1.0 + 1e-9).contains(&u) && near).then_some((u.clamp(0.0, 1.0), t))
}

/// The ray's two hits with the sphere `(c, r)`, POV-Ray's way: none when the
/// origin is outside and the centre behind it, or the ray only grazes it.
fn sphere_hits(o: Vec3, d: Vec3, c: Vec3, r: f64) -> Option<(f64, f64)> {
    let oc = c - o;
    let (oc2, tc, r2) = (oc.length_squared(), oc.dot(d), r * r);
    if oc2 >= r2 && tc < TINY {
        return None;
    }
    let h2 = r2 - oc2 + tc * tc;
    (h2 > TINY).then(|| {
        let h = h2.sqrt();
        (tc - h, tc + h)
    })
}

/// Whether the whole line `o + t d` meets the box (the box's slab test).
fn line_meets(b: &Bounds3, o: Vec3, d: Vec3) -> bool {
    super::box_shape::slab_span(&Ray::new(o, d), b.min, b.max).is_some()
}

impl SphereSweepGeometry {
    /// The sweep of `d`; `None` with too few spheres for its spline.
    pub fn new(d: &SphereSweepData) -> Option<SphereSweepGeometry> {
        let s = &d.spheres;
        // Each spline's basis, lowest power first, over four spheres.
        const CATMULL_ROM: [[f64; 4]; 4] = [
            [0.0, 1.0, 0.0, 0.0],
            [-0.5, 0.0, 0.5, 0.0],
            [1.0, -2.5, 2.0, -0.5],
            [-0.5, 1.5, -1.5, 0.5],
        ];
        const B_SPLINE: [[f64; 4]; 4] = [
            [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0],
            [-0.5, 0.0, 0.5, 0.0],
            [0.5, -1.0, 0.5, 0.0],
            [-1.0 / 6.0, 0.5, -0.5, 1.0 / 6.0],
        ];
        let mut segments = Vec::new();
        let mut push = |c: [Vec3; 4], r: [f64; 4]| {
            let mut lo = Vec3::splat(f64::INFINITY);
            let mut hi = Vec3::splat(f64::NEG_INFINITY);
            for a in 0..3 {
                for sign in [-1.0, 1.0] {
                    let q = [
                        c[0][a] + sign * r[0],
                        c[1][a] + sign * r[1],
                        c[2][a] + sign * r[2],
                        c[3][a] + sign * r[3],
                    ];
                    let (l, h) = luz_scene::extent(&q);
                    lo[a] = lo[a].min(l);
                    hi[a] = hi[a].max(h);
                }
            }
            segments.push(Segment {
                c,
                r,
                bounds: Bounds3::new(lo, hi),
            });
        };
        match d.spline {
            SweepSpline::Linear => {
                if s.len() < 2 {
                    return None;
                }
                for w in s.windows(2) {
                    push(
                        [w[0].0, w[1].0 - w[0].0, Vec3::ZERO, Vec3::ZERO],
                        [w[0].1, w[1].1 - w[0].1, 0.0, 0.0],
                    );
                }
            }
            SweepSpline::CatmullRom | SweepSpline::BSpline => {
                if s.len() < 4 {
                    return None;
                }
                let m = if d.spline == SweepSpline::CatmullRom {
                    &CATMULL_ROM
                } else {
                    &B_SPLINE
                };
                for w in s.windows(4) {
                    let mut c = [Vec3::ZERO; 4];
                    let mut r = [0.0; 4];
                    for k in 0..4 {
                        for (i, sphere) in w.iter().enumerate() {
                            c[k] += sphere.0 * m[k][i];
                            r[k] += sphere.1 * m[k][i];
                        }
                    }
                    push(c, r);
                }
            }
        }
        if !segments
            .iter()
            .all(|g| g.bounds.min.is_finite() && g.bounds.max.is_finite())
        {
            return None;
        }
        let bounds = segments
            .iter()
            .fold(Bounds3::EMPTY, |b, g| b.union(&g.bounds));
        Some(SphereSweepGeometry {
            segments,
            linear: d.spline == SweepSpline::Linear,
            tolerance: d.tolerance,
            bounds,
        })
    }

    /// Every hit of the line `o + t d` (`d` a unit vector), unsorted, to `out`.
    fn line_hits(&self, o: Vec3, d: Vec3, out: &mut Vec<LineHit>) {
        let sphere = |out: &mut Vec<LineHit>, k: usize, u: f64| {
            let g = &self.segments[k];
            let (c, r) = (g.center(u), g.radius(u));
            if let Some((t0, t1)) = sphere_hits(o, d, c, r) {
                for t in [t0, t1] {
                    if t.abs() < FAR {
                        out.push(LineHit {
                            t,
                            segment: k as u32,
                            u,
                            disc: false,
                        });
                    }
                }
            }
        };
        let last = self.segments.len() - 1;
        // The spheres at the segments' starts and the last one's end.
        for k in 0..=last {
            sphere(out, k, 0.0);
        }
        sphere(out, last, 1.0);
        for (k, g) in self.segments.iter().enumerate() {
            if !line_meets(&g.bounds, o, d) {
                continue;
            }
            // The closing discs at u = 0 (facing back) and u = 1.
            for u in [0.0, 1.0] {
                let (c, r, dc, dr) = (
                    g.center(u),
                    g.radius(u),
                    g.center_slope(u),
                    g.radius_slope(u),
                );
                let along = d.dot(dc);
                if along.abs() <= TINY {
                    continue;
                }
                let t = -((o - c).dot(dc) + r * dr) / along;
                if t.abs() < FAR && (o + d * t - c).length_squared() < r * r {
                    out.push(LineHit {
                        t,
                        segment: k as u32,
                        u,
                        disc: true,
                    });
                }
            }
            // The envelope: a(u) = d·W, b(u) = W·W - r², W = o - C(u).
            let w = [o - g.c[0], -g.c[1], -g.c[2], -g.c[3]];
            let a: [f64; 4] = w.map(|x| d.dot(x));
            let mut b = [0.0; 7];
            for i in 0..4 {
                for j in 0..4 {
                    b[i + j] += w[i].dot(w[j]) - g.r[i] * g.r[j];
                }
            }
            let da: [f64; 3] = slope(&a);
            let db: [f64; 6] = slope(&b);
            let mut p = [0.0; 11];
            mul_add(&db, &db, 1.0, &mut p);
            let mut ada = [0.0; 6];
            mul_add(&a, &da, 1.0, &mut ada);
            mul_add(&ada, &db, -4.0, &mut p);
            let mut da2 = [0.0; 5];
            mul_add(&da, &da, 1.0, &mut da2);
            mul_add(&da2, &b, 4.0, &mut p);
            for &u in unit_roots(&p).iter() {
                if !(0.0..=1.0).contains(&u) {
                    continue;
                }
                let rise = 2.0 * poly_at(&da, u);
                if self.linear && rise.abs() > FLAT_SLOPE {
                    let t = -poly_at(&db, u) / rise;
                    if t.abs() < FAR {
                        out.push(LineHit {
                            t,
                            segment: k as u32,
                            u,
                            disc: false,
                        });
                    }
                } else if self.linear {
                    sphere(out, k, u);
                } else if let Some((t0, t1)) = sphere_hits(o, d, g.center(u), g.radius(u)) {
                    // Both hits, POV-Ray's way; each brought onto the envelope.
                    for t in [t0, t1] {
                        let (u, t) = polish(g, o, d, u, t).unwrap_or((u, t));
                        if t.abs() < FAR {
                            out.push(LineHit {
                                t,
                                segment: k as u32,
                                u,
                                disc: false,
                            });
                        }
                    }
                }
            }
        }
    }

    /// Keeps the sorted hits where the inside changes across them (within
    /// `eps` along the line): the union's boundary. POV-Ray counts entries
    /// and exits by the hits' normals instead, which goes wrong where a ray
    /// enters a sphere and the tube beside it at once.
    fn keep_boundary(&self, hits: &mut Vec<LineHit>, o: Vec3, d: Vec3, eps: f64) {
        hits.retain(|h| {
            let before = self.inside(o + d * (h.t - eps));
            before != self.inside(o + d * (h.t + eps))
        });
        // The same place found twice (a joint sphere and a root at its u, or
        // a closing disc's rim): one hit, a sphere's rather than a disc's.
        let mut kept = 0;
        for i in 0..hits.len() {
            if kept > 0 && hits[i].t - hits[kept - 1].t <= eps {
                if hits[kept - 1].disc && !hits[i].disc {
                    hits[kept - 1] = hits[i];
                }
                continue;
            }
            hits[kept] = hits[i];
            kept += 1;
        }
        hits.truncate(kept);
    }

    /// The outward normal of a hit at `p`.
    fn hit_normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        let Some(g) = self.segments.get(hit.index as usize / 2) else {
            return Vec3::Y;
        };
        let u = hit.uv.0;
        if hit.index % 2 == 1 {
            let dc = g.center_slope(u);
            return if u < 0.5 { -dc } else { dc };
        }
        let n = p - g.center(u);
        if g.radius(u) < 0.0 {
            -n
        } else {
            n
        }
    }

    /// The envelope's circle at `u` of segment `g`: its centre, radius and
    /// the unit tangent.
    fn ring(g: &Segment, u: f64) -> (Vec3, f64, Vec3) {
        let (c, r, dc, dr) = (
            g.center(u),
            g.radius(u).abs(),
            g.center_slope(u),
            g.radius_slope(u),
        );
        let k = dc.length();
        if k == 0.0 {
            return (c, r, Vec3::Y);
        }
        let e = dc / k;
        let off = (-r * dr / k).clamp(-r, r);
        (c + e * off, (r * r - off * off).max(0.0).sqrt(), e)
    }
}

impl Surface for SphereSweepGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let len = ray.direction.length();
        if len == 0.0 || !line_meets(&self.bounds, ray.origin, ray.direction) {
            return;
        }
        let d = ray.direction / len;
        SCRATCH.with(|s| {
            let Ok(mut list) = s.try_borrow_mut() else {
                return;
            };
            list.clear();
            self.line_hits(ray.origin, d, &mut list);
            if list.is_empty() {
                return;
            }
            list.sort_by(|a, b| a.t.total_cmp(&b.t));
            let eps = 1e-7 * (1.0 + self.bounds.diagonal().length());
            self.keep_boundary(&mut list, ray.origin, d, eps);
            for h in list.iter() {
                let t = h.t / len;
                if t > t_min && t < t_max && t > self.tolerance {
                    hits.push(ShapeHit {
                        t,
                        index: h.segment * 2 + u32::from(h.disc),
                        uv: (h.u, 0.0),
                    });
                }
            }
        });
    }

    fn inside(&self, p: Vec3) -> bool {
        self.segments.iter().any(|g| {
            if !g.bounds.contains(p) {
                return false;
            }
            // F(u) = |p - C(u)|² - r(u)².
            let w = [p - g.c[0], -g.c[1], -g.c[2], -g.c[3]];
            let mut f = [0.0; 7];
            for i in 0..4 {
                for j in 0..4 {
                    f[i + j] += w[i].dot(w[j]) - g.r[i] * g.r[j];
                }
            }
            // The least of F on [0, 1]: at an end or where F' vanishes (a
            // simple root even where F grazes zero, unlike F's own pair).
            let df: [f64; 6] = slope(&f);
            f[0] <= 0.0
                || poly_at(&f, 1.0) <= 0.0
                || unit_roots(&df).iter().any(|&u| poly_at(&f, u) <= 0.0)
        })
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        self.hit_normal(p, hit)
    }

    fn area(&self) -> Option<f64> {
        let size = self.bounds.diagonal().length() / 64.0;
        Some(self.tessellate(size).iter().map(triangle_area).sum())
    }

    fn uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let n = self.segments.len() as f64;
        let along = ((f64::from(hit.index / 2) + hit.uv.0) / n).clamp(0.0, 1.0);
        (along, direction_uv(self.hit_normal(p, hit)).0)
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::TAU;
        let mut out = Vec::new();
        let rmax = self
            .segments
            .iter()
            .flat_map(|g| [g.radius(0.0).abs(), g.radius(1.0).abs()])
            .fold(0.0, f64::max);
        let around = segments(TAU * rmax, size, 8);
        // Orient a triangle outwards from `inner`.
        let emit = |t: [Vec3; 3], inner: Vec3, out: &mut Vec<[Vec3; 3]>| {
            if triangle_area(&t) <= 0.0 {
                return;
            }
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            let mid = (t[0] + t[1] + t[2]) / 3.0;
            out.push(if n.dot(mid - inner) < 0.0 {
                [t[0], t[2], t[1]]
            } else {
                t
            });
        };
        // Rings along every segment, framed by parallel transport.
        let mut frame: Option<(Vec3, Vec3)> = None;
        let mut first_ring: Option<(Vec3, Vec3, Vec3, Vec3)> = None;
        let mut last_ring = first_ring;
        for g in &self.segments {
            let length =
                (g.center(1.0) - g.center(0.0)).length() + (g.center(0.5) - g.center(0.0)).length();
            let n = segments(length, size, if self.linear { 1 } else { 4 });
            let mut prev: Option<Vec<Vec3>> = None;
            let mut prev_center = Vec3::ZERO;
            for i in 0..=n {
                let (c, rho, e) = Self::ring(g, super::fraction(i, n));
                let (p, q) = match frame {
                    None => crate::warp::orthonormal_basis(e),
                    Some((p0, _)) => {
                        let p = (p0 - e * p0.dot(e)).normalize();
                        if p.is_finite() {
                            (p, e.cross(p))
                        } else {
                            crate::warp::orthonormal_basis(e)
                        }
                    }
                };
                frame = Some((p, q));
                let pts: Vec<Vec3> = (0..=around)
                    .map(|j| {
                        let a = TAU * super::fraction(j, around);
                        c + (p * a.cos() + q * a.sin()) * rho
                    })
                    .collect();
                if first_ring.is_none() {
                    first_ring = Some((c, e, p, q));
                }
                last_ring = Some((c, e, p, q));
                if let Some(prev) = &prev {
                    let inner = (c + prev_center) * 0.5;
                    for j in 0..around {
                        emit([prev[j], prev[j + 1], pts[j + 1]], inner, &mut out);
                        emit([prev[j], pts[j + 1], pts[j]], inner, &mut out);
                    }
                }
                prev = Some(pts);
                prev_center = c;
            }
        }
        // Caps: the spheres at the two ends beyond their rings.
        let last = self.segments.len() - 1;
        let ends = [(0, 0.0, -1.0, first_ring), (last, 1.0, 1.0, last_ring)];
        for (k, u, facing, ring) in ends {
            let Some((rc, e, p, q)) = ring else {
                continue;
            };
            let g = &self.segments[k];
            let (c, r) = (g.center(u), g.radius(u).abs());
            if r == 0.0 {
                continue;
            }
            let axis = e * facing;
            // The polar angle from the pole `c + axis r` to the ring.
            let reach = (rc - c).dot(axis).clamp(-r, r);
            let edge = (reach / r).acos();
            let steps = segments(edge * r, size, 2);
            let at = |i: usize, j: usize| {
                let phi = edge * super::fraction(i, steps);
                let a = TAU * super::fraction(j, around);
                c + (axis * phi.cos() + (p * a.cos() + q * a.sin()) * phi.sin()) * r
            };
            for i in 0..steps {
                for j in 0..around {
                    let (a, b, cc, dd) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                    emit([a, b, cc], c, &mut out);
                    emit([a, cc, dd], c, &mut out);
                }
            }
        }
        // Linear sweeps bend at their inner joints: the whole sphere there.
        if self.linear {
            for g in &self.segments[1..] {
                let (center, radius) = (g.center(0.0), g.radius(0.0).abs());
                let s = super::Sphere {
                    center: &center,
                    radius: &radius,
                };
                out.extend(s.tessellate(size));
            }
        }
        out
    }
}
