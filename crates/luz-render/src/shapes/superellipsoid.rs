//! POV-Ray's `superellipsoid { <E, N> }`: the points with
//! `(|x|^(2/E) + |y|^(2/E))^(E/N) + |z|^(2/N) = 1`, inside the box `[-1, 1]³`.
//! POV-Ray evaluates the `2/N`-th root of the left side (the same surface);
//! so does luz, so that the values compare.
//!
//! Intersection follows POV-Ray's method: the ray's span inside the box is
//! cut where it crosses the nine planes of symmetry (`x = 0`, `x = ±y`, …),
//! within which pieces the function has no wiggles; a sign change between
//! ends is bisected to rounding, and a piece without one is searched for a
//! dip below zero (a ray that enters and leaves within one piece).
//!
//! The uv is the parametric angles: `u` about z from +x (as `ω` in
//! `x = c(η)^N c(ω)^E, y = c(η)^N s(ω)^E, z = s(η)^N`, signed powers), `v`
//! from the south pole (`η` from -π/2). It is tessellated over that grid.
//! The area has no closed form: the shape does not emit as an area light.

use luz_math::{Bounds3, Ray, Vec3};

use super::{fraction, grid, push_if, segments, HitSink, ShapeHit, Surface};

/// A superellipsoid's exponents, borrowed from [`super::Geometry::Superellipsoid`].
#[derive(Clone, Copy)]
pub(super) struct Superellipsoid<'a> {
    /// `E` (east-west, the xy cross-section) and `N` (north-south).
    pub(super) e: &'a f64,
    pub(super) n: &'a f64,
}

/// `x^e` for `x ≥ 0`, exact for small whole powers.
#[inline]
fn power(x: f64, e: f64) -> f64 {
    match e {
        1.0 => x,
        2.0 => x * x,
        3.0 => x * x * x,
        4.0 => {
            let b = x * x;
            b * b
        }
        _ => x.powf(e),
    }
}

/// `(x^e + y^e)^(1/e)` for `x, y ≥ 0`, without overflow.
#[inline]
fn g(x: f64, y: f64, e: f64) -> f64 {
    let (big, small) = if x > y { (x, y) } else { (y, x) };
    if big == 0.0 {
        return 0.0;
    }
    let s = 1.0 + power(small / big, e);
    big * if s == 1.0 { 1.0 } else { power(s, 1.0 / e) }
}

impl Superellipsoid<'_> {
    /// The implicit function, negative inside.
    fn value(&self, p: Vec3) -> f64 {
        let (ex, ez) = (2.0 / self.e, 2.0 / self.n);
        g(g(p.x.abs(), p.y.abs(), ex), p.z.abs(), ez) - 1.0
    }

    /// The surface point at parametric angles `ω` (about z) and `η` (latitude).
    fn point(&self, omega: f64, eta: f64) -> Vec3 {
        let sp = |v: f64, e: f64| v.signum() * v.abs().powf(e);
        let (so, co) = omega.sin_cos();
        let (se, ce) = eta.sin_cos();
        let r = sp(ce, *self.n);
        Vec3::new(r * sp(co, *self.e), r * sp(so, *self.e), sp(se, *self.n))
    }
}

impl Surface for Superellipsoid<'_> {
    fn bounds(&self) -> Bounds3 {
        Bounds3::new(Vec3::splat(-1.0), Vec3::splat(1.0))
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        // The span inside the box.
        let (mut t0, mut t1) = (t_min, t_max);
        for a in 0..3 {
            let (o, d) = (ray.origin[a], ray.direction[a]);
            if d == 0.0 {
                if o.abs() > 1.0 {
                    return;
                }
                continue;
            }
            let (u, v) = ((-1.0 - o) / d, (1.0 - o) / d);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
        }
        if t0 >= t1 || !t1.is_finite() {
            return;
        }
        // Knots: the ends and the crossings of the nine planes of symmetry.
        let mut knots = [0.0f64; 11];
        let mut k = 0;
        knots[k] = t0;
        k += 1;
        let (o, d) = (ray.origin, ray.direction);
        let planes: [(f64, f64); 9] = [
            (o.x, d.x),
            (o.y, d.y),
            (o.z, d.z),
            (o.x - o.y, d.x - d.y),
            (o.x + o.y, d.x + d.y),
            (o.x - o.z, d.x - d.z),
            (o.x + o.z, d.x + d.z),
            (o.y - o.z, d.y - d.z),
            (o.y + o.z, d.y + d.z),
        ];
        for (po, pd) in planes {
            if pd != 0.0 {
                let t = -po / pd;
                if t > t0 && t < t1 {
                    knots[k] = t;
                    k += 1;
                }
            }
        }
        knots[k] = t1;
        k += 1;
        let knots = &mut knots[..k];
        knots.sort_unstable_by(f64::total_cmp);
        let f = |t: f64| self.value(ray.at(t));
        let scale = (t1 - t0).max(1e-300);
        let mut a = knots[0];
        let mut fa = f(a);
        for &b in &knots[1..] {
            if b - a <= 1e-12 * scale {
                continue;
            }
            let fb = f(b);
            if (fa < 0.0) != (fb < 0.0) {
                push_if(hits, bisect(&f, a, fa, b), t_min, t_max, 0);
            } else if fa > 0.0 {
                // A dip below zero inside the piece: two roots around its minimum.
                if let Some(m) = dip(&f, a, b) {
                    push_if(hits, bisect(&f, a, fa, m), t_min, t_max, 0);
                    push_if(hits, bisect(&f, m, f(m), b), t_min, t_max, 0);
                }
            }
            a = b;
            fa = fb;
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        self.value(p) < 0.0
    }

    fn normal(&self, p: Vec3, _hit: &ShapeHit) -> Vec3 {
        // ∇ of (|x|^a + |y|^a)^(b/a) + |z|^b, a = 2/E, b = 2/N, with each term
        // written so that no power of zero is taken to a negative exponent.
        let (a, b) = (2.0 / self.e, 2.0 / self.n);
        let (x, y, z) = (p.x.abs(), p.y.abs(), p.z.abs());
        let s = power(x, a) + power(y, a);
        let axis = |v: f64| {
            if v == 0.0 || s == 0.0 {
                0.0
            } else {
                b * s.powf(b / a - 1.0) * v.powf(a - 1.0)
            }
        };
        let nz = if z == 0.0 { 0.0 } else { b * z.powf(b - 1.0) };
        let n = Vec3::new(
            axis(x) * p.x.signum(),
            axis(y) * p.y.signum(),
            nz * p.z.signum(),
        );
        if n.length_squared() > 0.0 && n.x.is_finite() && n.y.is_finite() && n.z.is_finite() {
            return n;
        }
        // At an edge or a pole the gradient blows up or vanishes: central differences.
        let h = 1e-7;
        let d = Vec3::new(
            self.value(p + Vec3::X * h) - self.value(p - Vec3::X * h),
            self.value(p + Vec3::Y * h) - self.value(p - Vec3::Y * h),
            self.value(p + Vec3::Z * h) - self.value(p - Vec3::Z * h),
        );
        if d.length_squared() > 0.0 {
            d
        } else {
            p
        }
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        // Invert the signed powers: cos ω ∝ sign(x)|x|^(1/E), sin ω ∝ sign(y)|y|^(1/E).
        let root = |v: f64, e: f64| v.signum() * v.abs().powf(1.0 / e);
        let (cx, sy) = (root(p.x, *self.e), root(p.y, *self.e));
        let u = if cx == 0.0 && sy == 0.0 {
            0.0
        } else {
            (sy.atan2(cx) / TAU).rem_euclid(1.0)
        };
        let r = (cx * cx + sy * sy).sqrt();
        let sz = root(p.z, *self.n);
        let ce = root(r, *self.n);
        let eta = sz.atan2(ce);
        (
            if u < 1.0 { u } else { 0.0 },
            ((eta + FRAC_PI_2) / PI).clamp(0.0, 1.0),
        )
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        let nu = segments(4.0 * 2.0, size, 8);
        let nv = segments(2.0 * 2.0, size, 4);
        let at = |i: usize, j: usize| {
            let omega = TAU * fraction(i % nu, nu);
            let eta = -FRAC_PI_2 + PI * fraction(j, nv);
            self.point(omega, eta)
        };
        let mut out = Vec::with_capacity(2 * nu * nv);
        // ∂ω × ∂η points outwards.
        grid(nu, nv, false, at, &mut out);
        out
    }
}

/// The root of `f` in `(a, b)` where `f(a) = fa` and `f(b)` differ in sign,
/// by bisection to rounding.
fn bisect(f: &impl Fn(f64) -> f64, mut a: f64, fa: f64, mut b: f64) -> f64 {
    let neg = fa < 0.0;
    for _ in 0..64 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if (f(m) < 0.0) == neg {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Where `f` (positive at both ends) dips below zero in `(a, b)`, if it does:
/// golden-section search for its minimum.
fn dip(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> Option<f64> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..24 {
        if f1 < 0.0 {
            return Some(x1);
        }
        if f2 < 0.0 {
            return Some(x2);
        }
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - r * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + r * (b - a);
            f2 = f(x2);
        }
    }
    None
}
