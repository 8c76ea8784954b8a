//! POV-Ray's `julia_fractal`: the filled Julia set of `z ← f(z) + c` for
//! four-dimensional `z` (quaternions, or hypercomplex numbers with a choice
//! of functions), cut by a hyperplane of 4D space: an object-space point
//! `(x, y, z)` stands for the 4D point `(x, y, z, w)` on the slice, and is
//! inside when that point stays within the escape radius for
//! `max_iteration` steps.
//!
//! Everything follows POV-Ray 3.7's method and arithmetic, operation for
//! operation, because a fractal's boundary amplifies the least rounding
//! difference: the ray (made unit length) is clipped to the bounding sphere
//! and marched from it, each step the larger of `1 / precision` and a
//! distance estimate (for quaternions the estimator `|z| log|z| / |z'|`,
//! for hypercomplex numbers a first-order step from the gradient); where the
//! inside test changes between two marched points the crossing is bisected
//! down to 1e-7 and the hit is reported at the point on the inside side.
//! The normal is the gradient of the last iterate's norm by the chain rule
//! along the iterates of that point, as POV-Ray computes it (it is computed
//! when the hit is found and carried in the hit). POV-Ray's quirks are
//! kept, since its images show them: hypercomplex `cube` iterates `z²`
//! (with another step size), the inside test of the hypercomplex functions
//! reads `y` for `z`, the chain rule of `reciprocal` and the functions starts
//! from `z` rather than `f'(z)` (and the functions' goes on by `f`, not
//! `f'`), and the normal leaves out how the slice ties `w` to `x, y, z`. A lone object reports only the first crossing along a ray (as
//! POV-Ray does outside CSG); every crossing is listed for CSG, each at its
//! own distance (POV-Ray's depth lags behind the march after the first, while
//! its points do not), those the march finds past the bounding sphere left
//! out. The uv is the direction from the centre by its angles; the area is
//! not known and the surface is not tessellated.

use std::cell::RefCell;

use luz_math::{Bounds3, Ray, Vec3};
use luz_scene::julia::{Algebra, JuliaFunction};
use luz_scene::JuliaData;

use super::{direction_uv, HitSink, ShapeHit, Surface};

/// How close the march and the bisection get to a crossing (POV-Ray's
/// fractal tolerance).
const TOLERANCE: f64 = 1e-7;
/// The least slope the hypercomplex step estimate trusts.
const SLOPE_TOLERANCE: f64 = 1e-8;
/// POV-Ray's `EPSILON`, for the bounding sphere and the slice checks.
const EPSILON: f64 = 1e-10;

/// A point of 4D space, `[x, y, z, w]`.
type Q = [f64; 4];

/// A complex number.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Cx {
    re: f64,
    im: f64,
}

const CX_ZERO: Cx = Cx { re: 0.0, im: 0.0 };

fn cx(re: f64, im: f64) -> Cx {
    Cx { re, im }
}

fn cmul(a: Cx, b: Cx) -> Cx {
    cx(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re)
}

/// `a / b`; `None` when `b` is 0.
fn cdiv(a: Cx, b: Cx) -> Option<Cx> {
    let m = b.re * b.re + b.im * b.im;
    if m == 0.0 {
        return None;
    }
    let (p, q) = (b.re / m, -b.im / m);
    Some(cx(a.re * p - a.im * q, a.re * q + a.im * p))
}

fn cln(a: Cx) -> Cx {
    let m = (a.re * a.re + a.im * a.im).sqrt();
    cx(m.ln(), a.im.atan2(a.re))
}

fn csqrt(a: Cx) -> Cx {
    if a.re == 0.0 && a.im == 0.0 {
        return CX_ZERO;
    }
    let m = (a.re * a.re + a.im * a.im).sqrt().sqrt();
    let h = a.im.atan2(a.re) / 2.0;
    cx(m * h.cos(), m * h.sin())
}

/// `atanh`, `None` at ±1 (where POV-Ray leaves its result unwritten).
fn catanh(a: Cx) -> Option<Cx> {
    if a.re == 0.0 {
        Some(cx(0.0, a.im.atan()))
    } else if a.re.abs() == 1.0 && a.im == 0.0 {
        None
    } else if a.re.abs() < 1.0 && a.im == 0.0 {
        Some(cx(((1.0 + a.re) / (1.0 - a.re)).ln() / 2.0, 0.0))
    } else {
        let q = cdiv(cx(1.0 + a.re, a.im), cx(1.0 - a.re, -a.im))?;
        let l = cln(q);
        Some(cx(0.5 * l.re, 0.5 * l.im))
    }
}

fn catan(a: Cx) -> Option<Cx> {
    if a.re == 0.0 && a.im == 0.0 {
        Some(CX_ZERO)
    } else if a.re != 0.0 && a.im == 0.0 {
        Some(cx(a.re.atan(), 0.0))
    } else if a.re == 0.0 {
        // Through atanh of the real number im, which keeps its argument
        // where it is undefined.
        let r = cx(a.im, 0.0);
        let r = catanh(r).unwrap_or(r);
        Some(cx(-r.im, r.re))
    } else {
        let iz = cx(-a.im, a.re);
        let q = cdiv(cx(1.0 - iz.re, -iz.im), cx(1.0 + iz.re, iz.im))?;
        let l = cln(q);
        Some(cx(-l.im * 0.5, 0.5 * l.re))
    }
}

/// The complex function of a hypercomplex `julia_fractal`; `None` where
/// POV-Ray leaves the value unwritten (a pole).
fn complex_function(f: JuliaFunction, a: Cx) -> Option<Cx> {
    use JuliaFunction as F;
    Some(match f {
        F::Exp => {
            let e = a.re.exp();
            cx(e * a.im.cos(), e * a.im.sin())
        }
        F::Ln => cln(a),
        F::Sin => cx(a.re.sin() * a.im.cosh(), a.re.cos() * a.im.sinh()),
        F::Cos => cx(a.re.cos() * a.im.cosh(), -a.re.sin() * a.im.sinh()),
        F::Sinh => cx(a.re.sinh() * a.im.cos(), a.re.cosh() * a.im.sin()),
        F::Cosh => cx(a.re.cosh() * a.im.cos(), a.re.sinh() * a.im.sin()),
        F::Tan | F::Tanh => {
            let (x, y) = (2.0 * a.re, 2.0 * a.im);
            if f == F::Tan {
                let d = x.cos() + y.cosh();
                if d == 0.0 {
                    return None;
                }
                cx(x.sin() / d, y.sinh() / d)
            } else {
                let d = x.cosh() + y.cos();
                if d == 0.0 {
                    return None;
                }
                cx(x.sinh() / d, y.sin() / d)
            }
        }
        F::Asin => {
            // -i ln(i z + sqrt(1 - z²))
            let s = cmul(a, a);
            let r = csqrt(cx(1.0 - s.re, -s.im));
            let l = cln(cx(r.re + -a.im, r.im + a.re));
            cx(l.im, -l.re)
        }
        F::Acos => {
            // -i ln(z + sqrt(z² - 1))
            let s = cmul(a, a);
            let r = csqrt(cx(s.re - 1.0, s.im));
            let l = cln(cx(r.re + a.re, r.im + a.im));
            cx(l.im, -l.re)
        }
        F::Asinh => {
            let s = cmul(a, a);
            let r = csqrt(cx(s.re + 1.0, s.im));
            cln(cx(r.re + a.re, r.im + a.im))
        }
        F::Acosh => {
            let s = cmul(a, a);
            let r = csqrt(cx(s.re - 1.0, s.im));
            cln(cx(a.re + r.re, a.im + r.im))
        }
        F::Atan => return catan(a),
        F::Atanh => return catanh(a),
        F::Pwr(er, ei) => {
            if a.re == 0.0 && a.im == 0.0 {
                return Some(CX_ZERO);
            }
            let t = cmul(cln(a), cx(er, ei));
            let e = if t.re < -690.0 { 0.0 } else { t.re.exp() };
            cx(e * t.im.cos(), e * t.im.sin())
        }
        F::Sqr | F::Cube | F::Reciprocal => unreachable!("not a complex function"),
    })
}

/// The hypercomplex product.
#[inline]
fn hmul(a: Q, b: Q) -> Q {
    let [x1, y1, z1, w1] = a;
    let [x2, y2, z2, w2] = b;
    [
        x1 * x2 - y1 * y2 - z1 * z2 + w1 * w2,
        y1 * x2 + x1 * y2 - w1 * z2 - z1 * w2,
        z1 * x2 - w1 * y2 + x1 * z2 - y1 * w2,
        w1 * x2 + z1 * y2 + y1 * z2 + x1 * w2,
    ]
}

/// The hypercomplex square.
#[inline]
fn hsqr(q: Q) -> Q {
    let [x, y, z, w] = q;
    [
        x * x - y * y - z * z + w * w,
        2.0 * (x * y - z * w),
        2.0 * (z * x - w * y),
        2.0 * (w * x + z * y),
    ]
}

/// The hypercomplex reciprocal into `out`; `out` is left as it was (and
/// false returned) where `q` has none.
#[inline]
fn hreciprocal(q: Q, out: &mut Q) -> bool {
    let [x, y, z, w] = q;
    let det = ((x - w) * (x - w) + (y + z) * (y + z)) * ((x + w) * (x + w) + (y - z) * (y - z));
    if det == 0.0 {
        return false;
    }
    let m = x * x + y * y + z * z + w * w;
    let k = x * w - y * z;
    *out = [
        (x * m - 2.0 * w * k) / det,
        (-y * m - 2.0 * z * k) / det,
        (-z * m - 2.0 * y * k) / det,
        (w * m - 2.0 * x * k) / det,
    ];
    true
}

#[inline]
fn norm4(q: Q) -> f64 {
    q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]
}

/// What is iterated: the algebra and the function together.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    QuaternionSqr,
    QuaternionCube,
    HypercomplexSqr,
    /// POV-Ray's hypercomplex `cube`: z² again, its gradient without the
    /// factor 2 per step.
    HypercomplexCube,
    HypercomplexReciprocal,
    HypercomplexFunction(JuliaFunction),
}

/// A julia_fractal prepared for intersection.
#[derive(Debug)]
pub struct JuliaGeometry {
    kind: Kind,
    c: Q,
    /// The unit slice normal.
    slice: Q,
    slice_distance: f64,
    iterations: usize,
    /// The least march step, `1 / precision`.
    step: f64,
    /// The squared norm past which a point has escaped.
    exit: f64,
    radius: f64,
    radius2: f64,
}

thread_local! {
    /// Per-thread iterates of the last point iterated (POV-Ray's iteration
    /// stack): grown to the longest fractal once, never per ray.
    static ITERATES: RefCell<Vec<Q>> = const { RefCell::new(Vec::new()) };
}

/// `ShapeHit::index` of a hit whose normal is carried in its uv: 1 + 2 ×
/// the normal's largest axis + 1 when that component is negative; `uv` holds
/// the other two components (next axes in turn) over its magnitude.
fn encode_normal(n: Vec3) -> (u32, (f64, f64)) {
    let a = [n.x, n.y, n.z];
    let k = (0..3)
        .max_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))
        .unwrap_or(0);
    let m = a[k].abs();
    if !(m > 0.0 && m.is_finite()) || a.iter().any(|v| !v.is_finite()) {
        return (0, (0.0, 0.0));
    }
    (
        1 + 2 * k as u32 + u32::from(a[k] < 0.0),
        (a[(k + 1) % 3] / m, a[(k + 2) % 3] / m),
    )
}

fn decode_normal(index: u32, uv: (f64, f64)) -> Option<Vec3> {
    if !(1..=6).contains(&index) {
        return None;
    }
    let k = ((index - 1) / 2) as usize;
    let mut a = [0.0; 3];
    a[k] = if (index - 1) % 2 == 1 { -1.0 } else { 1.0 };
    a[(k + 1) % 3] = uv.0;
    a[(k + 2) % 3] = uv.1;
    Some(Vec3::new(a[0], a[1], a[2]))
}

impl JuliaGeometry {
    /// The fractal of `d`; `None` for a slice whose normal or `t` component
    /// is zero, or a quaternion function other than `sqr` and `cube`.
    pub fn new(d: &JuliaData) -> Option<JuliaGeometry> {
        let kind = match (d.algebra, d.function) {
            (Algebra::Quaternion, JuliaFunction::Sqr) => Kind::QuaternionSqr,
            (Algebra::Quaternion, JuliaFunction::Cube) => Kind::QuaternionCube,
            (Algebra::Quaternion, _) => return None,
            (Algebra::Hypercomplex, JuliaFunction::Sqr) => Kind::HypercomplexSqr,
            (Algebra::Hypercomplex, JuliaFunction::Cube) => Kind::HypercomplexCube,
            (Algebra::Hypercomplex, JuliaFunction::Reciprocal) => Kind::HypercomplexReciprocal,
            (Algebra::Hypercomplex, f) => Kind::HypercomplexFunction(f),
        };
        let s = d.slice;
        let p = s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3];
        if !(p.abs() >= EPSILON && s[3].abs() >= EPSILON) {
            return None;
        }
        let inv = 1.0 / p.sqrt();
        let slice = s.map(|v| v * inv);
        let radius = d.bounding_radius();
        let exit = match d.algebra {
            Algebra::Quaternion => radius * radius + TOLERANCE,
            Algebra::Hypercomplex => 16.0,
        };
        Some(JuliaGeometry {
            kind,
            c: d.parameter,
            slice,
            slice_distance: d.slice_distance,
            iterations: d.max_iteration.max(1) as usize,
            step: 1.0 / d.precision.max(1.0),
            exit,
            radius,
            radius2: radius * radius,
        })
    }

    /// The 4D point of the object-space point `(x, y, z)`.
    #[inline]
    fn lift(&self, x: f64, y: f64, z: f64) -> Q {
        let s = &self.slice;
        let w = (self.slice_distance - s[0] * x - s[1] * y - s[2] * z) / s[3];
        [x, y, z, w]
    }

    /// Runs `f` with this thread's iterate stack, long enough for this fractal.
    fn with_iterates<R>(&self, f: impl FnOnce(&mut [Q]) -> R) -> R {
        let n = self.iterations + 1;
        ITERATES.with(|cell| match cell.try_borrow_mut() {
            Ok(mut v) => {
                if v.len() < n {
                    v.resize(n, [0.0; 4]);
                }
                f(&mut v[..])
            }
            Err(_) => f(&mut vec![[0.0; 4]; n]),
        })
    }

    /// Iterates from `start`, keeping the iterates in `st`; the step at
    /// which the point escaped, or `None` when it stayed bounded.
    #[inline]
    fn run(&self, start: Q, st: &mut [Q]) -> Option<usize> {
        // One loop per kind, so that the kind is not looked at every step.
        match self.kind {
            Kind::QuaternionSqr => self.run_as(Kind::QuaternionSqr, start, st),
            Kind::QuaternionCube => self.run_as(Kind::QuaternionCube, start, st),
            Kind::HypercomplexSqr => self.run_as(Kind::HypercomplexSqr, start, st),
            Kind::HypercomplexCube => self.run_as(Kind::HypercomplexCube, start, st),
            Kind::HypercomplexReciprocal => self.run_as(Kind::HypercomplexReciprocal, start, st),
            Kind::HypercomplexFunction(f) => self.run_as(Kind::HypercomplexFunction(f), start, st),
        }
    }

    #[inline(always)]
    fn run_as(&self, kind: Kind, start: Q, st: &mut [Q]) -> Option<usize> {
        let (first, rest) = st[..=self.iterations]
            .split_first_mut()
            .expect("room for the start");
        let mut q = start;
        *first = q;
        let mut r = [0.0; 4];
        for (i, slot) in rest.iter_mut().enumerate() {
            if escape_norm(kind, q) > self.exit {
                return Some(i + 1);
            }
            q = map(kind, &self.c, q, &mut r);
            *slot = q;
        }
        None
    }

    /// POV-Ray's inside test of the object-space point `p`.
    fn iterate(&self, p: Vec3, st: &mut [Q]) -> bool {
        // The hypercomplex functions' inside test reads y where z belongs
        // (also for w), as POV-Ray 3.7's does.
        let z = if matches!(self.kind, Kind::HypercomplexFunction(_)) {
            p.y
        } else {
            p.z
        };
        self.run(self.lift(p.x, p.y, z), st).is_none()
    }

    /// The inside test along the march: whether `p` stays bounded, and how
    /// far the march may step from it along the unit `dir`.
    fn iterate_with_distance(&self, p: Vec3, dir: Vec3, st: &mut [Q]) -> (bool, f64) {
        let Some(i) = self.run(self.lift(p.x, p.y, p.z), st) else {
            return (true, self.step);
        };
        let norm = escape_norm(self.kind, st[i - 1]);
        match self.kind {
            Kind::QuaternionSqr | Kind::QuaternionCube => {
                // |z| log|z| / |z'|, z' the product of the iterates.
                let cube = self.kind == Kind::QuaternionCube;
                let base = if cube { 3.0 } else { 2.0 };
                let [mut x, mut y, mut z, mut w] = st[0];
                let mut pow = 1.0 / base;
                for s in &st[1..i] {
                    let [sx, sy, sz, sw] = *s;
                    let (nx, ny, nz, nw) = if cube {
                        (
                            x * sx - y * sy - z * sz - w * sw,
                            x * sy + y * sx - z * sw + w * sz,
                            x * sz + y * sw + z * sx - w * sy,
                            x * sw - y * sz + z * sy + w * sx,
                        )
                    } else {
                        (
                            x * sx - y * sy - z * sz - w * sw,
                            x * sy + y * sx + w * sz - z * sw,
                            x * sz + z * sx + y * sw - w * sy,
                            x * sw + w * sx + z * sy - y * sz,
                        )
                    };
                    (x, y, z, w) = (nx, ny, nz, nw);
                    pow /= base;
                }
                let d = pow * (norm / (x * x + y * y + z * z + w * w)).sqrt() * norm.ln();
                (false, d)
            }
            _ => {
                // A first-order step to the escape level along the gradient.
                let n = self.gradient(i - 1, st);
                let slope = n.x * dir.x + n.y * dir.y + n.z * dir.z;
                if slope < -SLOPE_TOLERANCE {
                    let slope = -2.0 * slope;
                    if norm > self.step * slope && norm < 30.0 * self.step * slope {
                        return (false, norm / slope);
                    }
                }
                (false, self.step)
            }
        }
    }

    /// The gradient (3D, unnormalised, outward) of the iterate `st[n]`'s
    /// norm with respect to the starting point, by the chain rule along
    /// `st[0..=n]`, as POV-Ray computes it for each kind.
    fn gradient(&self, n: usize, st: &[Q]) -> Vec3 {
        match self.kind {
            Kind::QuaternionSqr | Kind::QuaternionCube => {
                let cube = self.kind == Kind::QuaternionCube;
                // Rows: the derivatives of z by the start's x, y and z.
                let mut rows = [
                    [1.0, 0.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0, 0.0],
                    [0.0, 0.0, 1.0, 0.0],
                ];
                for q in &st[..n] {
                    let [x, y, z, w] = *q;
                    if cube {
                        let t = y * y + z * z + w * w;
                        let x2 = x * x;
                        let (x3, x4) = (x2 - t, 3.0 * x2 - t);
                        for r in &mut rows {
                            let [n1, n2, n3, n4] = *r;
                            let a = 2.0 * (n2 * y + n3 * z + n4 * w);
                            let b = 6.0 * x * n1 - a;
                            *r = [
                                (n1 * x3 - x * a) * 3.0,
                                n2 * x4 + y * b,
                                n3 * x4 + z * b,
                                n4 * x4 + w * b,
                            ];
                        }
                    } else {
                        for r in &mut rows {
                            let [n1, n2, n3, n4] = *r;
                            *r = [
                                n1 * x - n2 * y - n3 * z - n4 * w,
                                n1 * y + x * n2,
                                n1 * z + x * n3,
                                n1 * w + x * n4,
                            ];
                        }
                    }
                }
                let [x, y, z, w] = st[n];
                let dot = |r: &Q| r[0] * x + r[1] * y + r[2] * z + r[3] * w;
                Vec3::new(dot(&rows[0]), dot(&rows[1]), dot(&rows[2]))
            }
            _ => {
                let mut v = st[0];
                let mut pow = 2.0;
                let mut r = [0.0; 4];
                for s in st.iter().take(n).skip(1) {
                    match self.kind {
                        Kind::HypercomplexSqr => {
                            v = hmul(*s, v);
                            pow *= 2.0;
                        }
                        Kind::HypercomplexCube => v = hmul(*s, v),
                        Kind::HypercomplexReciprocal => {
                            hreciprocal(*s, &mut r);
                            let q = hsqr(r);
                            r = hmul(v, [-q[0], -q[1], -q[2], -q[3]]);
                            v = r;
                        }
                        Kind::HypercomplexFunction(f) => v = hmul(hfunc(f, *s), v),
                        _ => unreachable!(),
                    }
                }
                let mut t = st[n];
                if self.kind == Kind::HypercomplexSqr {
                    t = t.map(|c| c * pow);
                }
                let [x, y, z, w] = v;
                let [n1, n2, n3, n4] = t;
                Vec3::new(
                    x * n1 + y * n2 + z * n3 + w * n4,
                    -y * n1 + x * n2 - w * n3 + z * n4,
                    -z * n1 - w * n2 + x * n3 + y * n4,
                )
            }
        }
    }

    /// The crossings along `ray` in `(t_min, t_max)`, by POV-Ray's march;
    /// with `first_only` only the first crossing is looked at (reported when
    /// it lies in the range), as POV-Ray does for an object outside CSG.
    fn march(&self, ray: &Ray, t_min: f64, t_max: f64, first_only: bool, hits: &mut impl HitSink) {
        // The march works along a unit direction.
        let len2 = ray.direction.dot(ray.direction);
        if len2 == 0.0 {
            return;
        }
        let (dir, scale) = if len2 != 1.0 {
            let inv = 1.0 / len2.sqrt();
            (ray.direction * inv, inv)
        } else {
            (ray.direction, 1.0)
        };
        let o = ray.origin;
        // The bounding sphere about the origin.
        let oc = Vec3::new(0.0 - o.x, 0.0 - o.y, 0.0 - o.z);
        let oc2 = oc.dot(oc);
        let closest = oc.dot(dir);
        if oc2 >= self.radius2 && closest < EPSILON {
            return;
        }
        let half2 = self.radius2 - oc2 + closest * closest;
        if half2.is_nan() || half2 <= EPSILON {
            return;
        }
        let half = half2.sqrt();
        let (mut depth, depth_max) = (closest - half, closest + half);
        if depth_max < TOLERANCE {
            return;
        }
        if depth < TOLERANCE {
            depth = TOLERANCE;
        }
        let step_to =
            |p: Vec3, k: f64| Vec3::new(p.x + k * dir.x, p.y + k * dir.y, p.z + k * dir.z);
        self.with_iterates(|st| {
            let mut next = Vec3::new(
                dir.x * depth + o.x,
                dir.y * depth + o.y,
                dir.z * depth + o.z,
            );
            let (mut current, mut dist) = self.iterate_with_distance(next, dir, st);
            if current {
                // Starting inside: step off the surface the ray may leave.
                next = step_to(next, 2.0 * TOLERANCE);
                depth += 2.0 * TOLERANCE;
                if depth > depth_max {
                    return;
                }
                (current, dist) = self.iterate_with_distance(next, dir, st);
            }
            let mut last = false;
            // How far the marched point is ahead of `depth` (POV-Ray's depth
            // falls behind it after each crossing; the hits are reported where
            // they are).
            let mut lag = 0.0;
            let mut next_depth;
            while depth < depth_max {
                // March until the inside test changes.
                let mut at;
                let (next_inside, next_dist) = loop {
                    if dist < self.step {
                        dist = self.step;
                    }
                    depth += dist;
                    if depth > depth_max || (depth - dist + lag) * scale >= t_max {
                        return;
                    }
                    at = next;
                    next = step_to(next, dist);
                    let (inside, d) = self.iterate_with_distance(next, dir, st);
                    if inside != current {
                        next_depth = depth + lag;
                        depth -= dist;
                        break (inside, d);
                    }
                    dist = d;
                };
                // Bisect the crossing, keeping `at` on the starting side.
                while dist > TOLERANCE {
                    dist *= 0.5;
                    let mid = step_to(at, dist);
                    last = self.iterate(mid, st);
                    if last == current {
                        at = mid;
                        depth += dist;
                        if depth > depth_max {
                            return;
                        }
                    }
                }
                if !current {
                    // The hit is the point just past the crossing, inside.
                    at = step_to(at, dist);
                    depth += dist;
                    self.iterate(at, st);
                } else if last != current {
                    self.iterate(at, st);
                }
                // Past the first crossing the march may run beyond the
                // sphere (POV-Ray's depth lags behind it); what it finds
                // there is left out.
                let true_depth = depth + lag;
                let t = true_depth * scale;
                if t > t_min && t < t_max && true_depth <= depth_max {
                    let (index, uv) = encode_normal(self.gradient(self.iterations, st));
                    hits.push(ShapeHit { t, index, uv });
                }
                if first_only {
                    return;
                }
                // Go on from the marched point past the crossing.
                dist = next_dist;
                current = next_inside;
                lag = next_depth - depth;
            }
        });
    }

    /// The nearest hit in `(t_min, t_max)` of an object outside CSG: the
    /// first crossing along the ray, if it lies in the range (as POV-Ray,
    /// which reports only that one and then drops it when too near).
    pub fn first_hit(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<ShapeHit> {
        let mut n = super::Nearest::default();
        self.march(ray, t_min, t_max, true, &mut n);
        n.0
    }
}

/// One step of the map from `q`: `f(q) + c`; `r` is the carried
/// reciprocal (kept where `q` has none, as POV-Ray does).
#[inline(always)]
fn map(kind: Kind, c: &Q, q: Q, r: &mut Q) -> Q {
    let [x, y, z, w] = q;
    match kind {
        Kind::QuaternionSqr => {
            let d = y * y + z * z + w * w;
            let x2 = x * x;
            let tx = x * 2.0;
            [x2 - d + c[0], tx * y + c[1], tx * z + c[2], tx * w + c[3]]
        }
        Kind::QuaternionCube => {
            let d = y * y + z * z + w * w;
            let x2 = x * x;
            let k = 3.0 * x2 - d;
            [
                x * (x2 - 3.0 * d) + c[0],
                y * k + c[1],
                z * k + c[2],
                w * k + c[3],
            ]
        }
        Kind::HypercomplexSqr => {
            let yz = y * y + z * z;
            let xw = x * x + w * w;
            [
                xw - yz + c[0],
                2.0 * (x * y - z * w) + c[1],
                2.0 * (x * z - w * y) + c[2],
                2.0 * (x * w + y * z) + c[3],
            ]
        }
        Kind::HypercomplexCube => {
            let s = hsqr(q);
            [s[0] + c[0], s[1] + c[1], s[2] + c[2], s[3] + c[3]]
        }
        Kind::HypercomplexReciprocal => {
            hreciprocal(q, r);
            [r[0] + c[0], r[1] + c[1], r[2] + c[2], r[3] + c[3]]
        }
        Kind::HypercomplexFunction(f) => {
            let s = hfunc(f, q);
            [s[0] + c[0], s[1] + c[1], s[2] + c[2], s[3] + c[3]]
        }
    }
}

/// The squared norm the escape test reads (summed in POV-Ray's order for
/// each kind).
#[inline(always)]
fn escape_norm(kind: Kind, q: Q) -> f64 {
    let [x, y, z, w] = q;
    match kind {
        Kind::QuaternionSqr | Kind::QuaternionCube => (y * y + z * z + w * w) + x * x,
        Kind::HypercomplexSqr => (x * x + w * w) + (y * y + z * z),
        _ => norm4(q),
    }
}

/// `f` applied to a hypercomplex number through its two complex parts.
#[inline]
fn hfunc(f: JuliaFunction, q: Q) -> Q {
    let [x, y, z, w] = q;
    let a = complex_function(f, cx(x - w, y + z)).unwrap_or(CX_ZERO);
    let b = complex_function(f, cx(x + w, y - z)).unwrap_or(CX_ZERO);
    [
        0.5 * (a.re + b.re),
        0.5 * (a.im + b.im),
        0.5 * (a.im - b.im),
        0.5 * (b.re - a.re),
    ]
}

impl Surface for JuliaGeometry {
    fn bounds(&self) -> Bounds3 {
        Bounds3::new(Vec3::splat(-self.radius), Vec3::splat(self.radius))
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        self.march(ray, t_min, t_max, false, hits);
    }

    fn inside(&self, p: Vec3) -> bool {
        self.with_iterates(|st| self.iterate(p, st))
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        if let Some(n) = decode_normal(hit.index, hit.uv) {
            return n;
        }
        // Not a hit of ours: the gradient at p itself.
        let n = self.with_iterates(|st| {
            self.iterate(p, st);
            self.gradient(self.iterations, st)
        });
        if n.length_squared() > 0.0 && n.length_squared().is_finite() {
            n
        } else if p.length_squared() > 0.0 {
            p
        } else {
            Vec3::Y
        }
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        direction_uv(p)
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        Vec::new()
    }
}
