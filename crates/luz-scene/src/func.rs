//! Compiled functions: POV-Ray's `function { }` as a small stack machine that
//! the parser builds and the renderer runs (isosurfaces, the `function`
//! pattern, parse-time calls).
//!
//! A [`Program`] is a flat list of [`Op`]s over a value stack and a frame of
//! locals (the parameters first, then the parameters of each inlined call).
//! Calls to other functions are inlined when the program is built (POV-Ray's
//! functions cannot recurse), so evaluation never allocates for the usual sizes.
//! What needs the renderer (functions.inc's internal functions, patterns and
//! pigments) is reached through a [`Host`].

use std::sync::Arc;

use luz_math::{Transform, Vec3};

use crate::{Color, PatternPigment, Pigment};

/// functions.inc's internal functions by number: name and how many parameters
/// each takes after `x, y, z`.
pub const INTERNAL: [(&str, usize); 79] = [
    ("f_algbr_cyl1", 5),
    ("f_algbr_cyl2", 5),
    ("f_algbr_cyl3", 5),
    ("f_algbr_cyl4", 5),
    ("f_bicorn", 2),
    ("f_bifolia", 2),
    ("f_blob", 5),
    ("f_blob2", 4),
    ("f_boy_surface", 2),
    ("f_comma", 1),
    ("f_cross_ellipsoids", 4),
    ("f_crossed_trough", 1),
    ("f_cubic_saddle", 1),
    ("f_cushion", 1),
    ("f_devils_curve", 1),
    ("f_devils_curve_2d", 6),
    ("f_dupin_cyclid", 6),
    ("f_ellipsoid", 3),
    ("f_enneper", 1),
    ("f_flange_cover", 4),
    ("f_folium_surface", 3),
    ("f_folium_surface_2d", 6),
    ("f_glob", 1),
    ("f_heart", 1),
    ("f_helical_torus", 10),
    ("f_helix1", 7),
    ("f_helix2", 7),
    ("f_hex_x", 1),
    ("f_hex_y", 1),
    ("f_hetero_mf", 6),
    ("f_hunt_surface", 1),
    ("f_hyperbolic_torus", 3),
    ("f_isect_ellipsoids", 4),
    ("f_kampyle_of_eudoxus", 3),
    ("f_kampyle_of_eudoxus_2d", 6),
    ("f_klein_bottle", 1),
    ("f_kummer_surface_v1", 1),
    ("f_kummer_surface_v2", 4),
    ("f_lemniscate_of_gerono", 1),
    ("f_lemniscate_of_gerono_2d", 6),
    ("f_mesh1", 5),
    ("f_mitre", 1),
    ("f_nodal_cubic", 1),
    ("f_odd", 1),
    ("f_ovals_of_cassini", 4),
    ("f_paraboloid", 1),
    ("f_parabolic_torus", 3),
    ("f_ph", 0),
    ("f_pillow", 1),
    ("f_piriform", 1),
    ("f_piriform_2d", 7),
    ("f_poly4", 5),
    ("f_polytubes", 6),
    ("f_quantum", 1),
    ("f_quartic_paraboloid", 1),
    ("f_quartic_saddle", 1),
    ("f_quartic_cylinder", 3),
    ("f_r", 0),
    ("f_ridge", 6),
    ("f_ridged_mf", 6),
    ("f_rounded_box", 4),
    ("f_sphere", 1),
    ("f_spikes", 5),
    ("f_spikes_2d", 4),
    ("f_spiral", 6),
    ("f_steiners_roman", 1),
    ("f_strophoid", 4),
    ("f_strophoid_2d", 7),
    ("f_superellipsoid", 2),
    ("f_th", 0),
    ("f_torus", 2),
    ("f_torus2", 3),
    ("f_torus_gumdrop", 1),
    ("f_umbrella", 1),
    ("f_witch_of_agnesi", 2),
    ("f_witch_of_agnesi_2d", 6),
    ("f_noise3d", 0),
    ("f_pattern", 0),
    ("f_noise_generator", 1),
];

/// One-argument operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unary {
    /// `-a`.
    Neg,
    /// `!a` (1 when a is 0).
    Not,
    /// `abs`.
    Abs,
    /// `acos`.
    Acos,
    /// `acosh`.
    Acosh,
    /// `asin`.
    Asin,
    /// `asinh`.
    Asinh,
    /// `atan`.
    Atan,
    /// `atanh`.
    Atanh,
    /// `ceil`.
    Ceil,
    /// `cos`.
    Cos,
    /// `cosh`.
    Cosh,
    /// `degrees`.
    Degrees,
    /// `exp`.
    Exp,
    /// `floor`.
    Floor,
    /// `int` (towards zero).
    Int,
    /// `ln`.
    Ln,
    /// `log` (base 10).
    Log,
    /// `radians`.
    Radians,
    /// `sin`.
    Sin,
    /// `sinh`.
    Sinh,
    /// `sqrt`.
    Sqrt,
    /// `tan`.
    Tan,
    /// `tanh`.
    Tanh,
}

impl Unary {
    /// The built-in of this name.
    pub fn named(name: &str) -> Option<Unary> {
        Some(match name {
            "abs" => Unary::Abs,
            "acos" => Unary::Acos,
            "acosh" => Unary::Acosh,
            "asin" => Unary::Asin,
            "asinh" => Unary::Asinh,
            "atan" => Unary::Atan,
            "atanh" => Unary::Atanh,
            "ceil" => Unary::Ceil,
            "cos" => Unary::Cos,
            "cosh" => Unary::Cosh,
            "degrees" => Unary::Degrees,
            "exp" => Unary::Exp,
            "floor" => Unary::Floor,
            "int" => Unary::Int,
            "ln" => Unary::Ln,
            "log" => Unary::Log,
            "radians" => Unary::Radians,
            "sin" => Unary::Sin,
            "sinh" => Unary::Sinh,
            "sqrt" => Unary::Sqrt,
            "tan" => Unary::Tan,
            "tanh" => Unary::Tanh,
            _ => return None,
        })
    }

    /// Apply to `x`.
    #[inline]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Unary::Neg => -x,
            Unary::Not => f64::from(x == 0.0),
            Unary::Abs => x.abs(),
            Unary::Acos => x.acos(),
            Unary::Acosh => x.acosh(),
            Unary::Asin => x.asin(),
            Unary::Asinh => x.asinh(),
            Unary::Atan => x.atan(),
            Unary::Atanh => x.atanh(),
            Unary::Ceil => x.ceil(),
            Unary::Cos => x.cos(),
            Unary::Cosh => x.cosh(),
            Unary::Degrees => x.to_degrees(),
            Unary::Exp => x.exp(),
            Unary::Floor => x.floor(),
            Unary::Int => x.trunc(),
            Unary::Ln => x.ln(),
            Unary::Log => x.log10(),
            Unary::Radians => x.to_radians(),
            Unary::Sin => x.sin(),
            Unary::Sinh => x.sinh(),
            Unary::Sqrt => x.sqrt(),
            Unary::Tan => x.tan(),
            Unary::Tanh => x.tanh(),
        }
    }
}

/// Two-argument operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binary {
    /// `a + b`.
    Add,
    /// `a - b`.
    Sub,
    /// `a * b`.
    Mul,
    /// `a / b`.
    Div,
    /// `a & b` (1 when both are non-zero).
    And,
    /// `a | b`.
    Or,
    /// `a = b`.
    Eq,
    /// `a != b`.
    Ne,
    /// `a < b`.
    Lt,
    /// `a <= b`.
    Le,
    /// `a > b`.
    Gt,
    /// `a >= b`.
    Ge,
    /// `pow(a, b)`.
    Pow,
    /// `atan2(a, b)`.
    Atan2,
    /// `mod(a, b)` (the sign of a, as C's fmod).
    Mod,
    /// `div(a, b)` (the quotient towards zero).
    IntDiv,
    /// `min(a, b)`.
    Min,
    /// `max(a, b)`.
    Max,
}

impl Binary {
    /// The operator or two-argument built-in of this name.
    pub fn named(name: &str) -> Option<Binary> {
        Some(match name {
            "+" => Binary::Add,
            "-" => Binary::Sub,
            "*" => Binary::Mul,
            "/" => Binary::Div,
            "&" => Binary::And,
            "|" => Binary::Or,
            "=" => Binary::Eq,
            "!=" => Binary::Ne,
            "<" => Binary::Lt,
            "<=" => Binary::Le,
            ">" => Binary::Gt,
            ">=" => Binary::Ge,
            "pow" => Binary::Pow,
            "atan2" => Binary::Atan2,
            "mod" => Binary::Mod,
            "div" => Binary::IntDiv,
            "min" => Binary::Min,
            "max" => Binary::Max,
            _ => return None,
        })
    }

    /// Apply to `(a, b)`.
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Binary::Add => a + b,
            Binary::Sub => a - b,
            Binary::Mul => a * b,
            Binary::Div => a / b,
            Binary::And => f64::from(a != 0.0 && b != 0.0),
            Binary::Or => f64::from(a != 0.0 || b != 0.0),
            Binary::Eq => f64::from(a == b),
            Binary::Ne => f64::from(a != b),
            Binary::Lt => f64::from(a < b),
            Binary::Le => f64::from(a <= b),
            Binary::Gt => f64::from(a > b),
            Binary::Ge => f64::from(a >= b),
            Binary::Pow => a.powf(b),
            Binary::Atan2 => a.atan2(b),
            Binary::Mod => a % b,
            Binary::IntDiv => (a / b).trunc(),
            Binary::Min => a.min(b),
            Binary::Max => a.max(b),
        }
    }
}

/// How a `spline { }` interpolates its points (POV-Ray's four kinds).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SplineKind {
    /// `linear_spline` (the default): straight between points.
    #[default]
    Linear,
    /// `quadratic_spline`: the parabola through each point, the one before
    /// it and the one after (the first segment: through the first three).
    Quadratic,
    /// `cubic_spline`: Catmull-Rom between the second and the next-to-last
    /// points (tangents the mean of the two slopes beside a point); the
    /// first and last points only shape the ends, beyond which the value stays.
    Cubic,
    /// `natural_spline`: the cubic through every point with zero curvature
    /// at both ends.
    Natural,
}

/// A spline of `spline { }`: control points by parameter and how they are
/// interpolated; before the first point and past the last the value stays
/// at the end (at the second or next-to-last point for `cubic_spline`).
#[derive(Clone, Debug, PartialEq)]
pub struct Spline {
    /// How the points are interpolated.
    pub kind: SplineKind,
    /// `(t, value)` in increasing `t`; values have up to five components.
    pub points: Vec<(f64, [f64; 5])>,
    /// `natural_spline`'s second derivatives at the points (else empty).
    second: Vec<[f64; 5]>,
}

impl Spline {
    /// The spline of `kind` through `points` (in increasing `t`).
    pub fn new(kind: SplineKind, points: Vec<(f64, [f64; 5])>) -> Spline {
        let second = if kind == SplineKind::Natural {
            natural_second_derivatives(&points)
        } else {
            Vec::new()
        };
        Spline {
            kind,
            points,
            second,
        }
    }

    /// The value at `t`.
    pub fn eval(&self, t: f64) -> [f64; 5] {
        spline_value(self.kind, &self.points, &self.second, t)
    }
}

/// The second derivatives of the natural cubic spline through `points`
/// (zero at both ends), per component: the tridiagonal system solved by
/// elimination.
#[allow(clippy::needless_range_loop)] // one component of every row at a time
fn natural_second_derivatives(points: &[(f64, [f64; 5])]) -> Vec<[f64; 5]> {
    let n = points.len();
    let mut m = vec![[0.0; 5]; n];
    if n < 3 {
        return m;
    }
    let h: Vec<f64> = points.windows(2).map(|w| w[1].0 - w[0].0).collect();
    for k in 0..5 {
        let slope: Vec<f64> = points
            .windows(2)
            .zip(&h)
            .map(|(w, h)| (w[1].1[k] - w[0].1[k]) / h)
            .collect();
        // Rows 1..n-1: h[i-1] m[i-1] + 2 (h[i-1] + h[i]) m[i] + h[i] m[i+1] = 6 (s[i] - s[i-1]).
        let mut diag = vec![0.0; n];
        let mut rhs = vec![0.0; n];
        for i in 1..n - 1 {
            diag[i] = 2.0 * (h[i - 1] + h[i]);
            rhs[i] = 6.0 * (slope[i] - slope[i - 1]);
            if i > 1 {
                let f = h[i - 1] / diag[i - 1];
                diag[i] -= f * h[i - 1];
                rhs[i] -= f * rhs[i - 1];
            }
        }
        for i in (1..n - 1).rev() {
            m[i][k] = (rhs[i] - h[i] * m[i + 1][k]) / diag[i];
        }
    }
    m
}

/// The value of a spline of `kind` through `points` at `t` (`second`: the
/// natural spline's second derivatives, unused by the other kinds).
fn spline_value(
    kind: SplineKind,
    points: &[(f64, [f64; 5])],
    second: &[[f64; 5]],
    t: f64,
) -> [f64; 5] {
    let n = points.len();
    if n == 0 {
        return [0.0; 5];
    }
    if n == 1 {
        return points[0].1;
    }
    let last = n - 1;
    // The segment's end: the first point at or past t (0 before the first,
    // n past the last), as POV-Ray finds it.
    let i = if t <= points[0].0 {
        0
    } else if t >= points[last].0 {
        n
    } else {
        points.partition_point(|p| p.0 < t)
    };
    let x = |j: usize| points[j].0;
    let y = |j: usize, k: usize| points[j].1[k];
    let lerp =
        |j: usize, k: usize| y(j, k) + (t - x(j)) * (y(j + 1, k) - y(j, k)) / (x(j + 1) - x(j));
    if kind == SplineKind::Cubic {
        return std::array::from_fn(|k| {
            if n == 2 {
                (y(0, k) + y(1, k)) / 2.0
            } else if i < 2 {
                y(1, k)
            } else if i >= last {
                y(last - 1, k)
            } else {
                // Hermite on [i-1, i] with the mean slopes beside each end.
                let (a, b) = (i - 1, i);
                let dt = x(b) - x(a);
                let u = (t - x(a)) / dt;
                let slope = |p: usize, q: usize| (y(q, k) - y(p, k)) / (x(q) - x(p));
                let m0 = (slope(a - 1, a) + slope(a, b)) / 2.0 * dt;
                let m1 = (slope(b, b + 1) + slope(a, b)) / 2.0 * dt;
                let (u2, u3) = (u * u, u * u * u);
                y(a, k) * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + y(b, k) * (3.0 * u2 - 2.0 * u3)
                    + m0 * (u3 - 2.0 * u2 + u)
                    + m1 * (u3 - u2)
            }
        });
    }
    if i == 0 {
        return points[0].1;
    }
    if i > last {
        return points[last].1;
    }
    std::array::from_fn(|k| match kind {
        SplineKind::Quadratic if n > 2 => {
            // The parabola through three points around the segment.
            let c = if i > 1 { i - 1 } else { 1 };
            let (p0, p1, p2) = (c - 1, c, c + 1);
            let l = |a: usize, b: usize, d: usize| {
                (t - x(b)) * (t - x(d)) / ((x(a) - x(b)) * (x(a) - x(d)))
            };
            y(p0, k) * l(p0, p1, p2) + y(p1, k) * l(p1, p0, p2) + y(p2, k) * l(p2, p0, p1)
        }
        SplineKind::Natural if second.len() == n => {
            let a = i - 1;
            let h = x(i) - x(a);
            let s = t - x(a);
            let (ma, mb) = (second[a][k], second[i][k]);
            y(a, k)
                + s * ((y(i, k) - y(a, k)) / h - h * (mb + 2.0 * ma) / 6.0)
                + s * s * ma / 2.0
                + s * s * s * (mb - ma) / (6.0 * h)
        }
        _ => lerp(i - 1, k),
    })
}

/// What a vector-valued function reads its five values from.
#[derive(Clone, Debug)]
pub enum Source {
    /// `function { pigment { } }`: red, green, blue, filter, transmit at (x, y, z).
    Pigment(Pigment),
    /// `function { transform { } }`: the point (x, y, z) transformed.
    Transform(Box<Transform>),
    /// `function { spline { } }`: the spline at its one argument.
    Spline(Arc<Spline>),
}

impl Source {
    /// How many arguments the source's function takes.
    pub fn arity(&self) -> usize {
        match self {
            Source::Spline(_) => 1,
            _ => 3,
        }
    }
}

/// A member of a vector function's value: `.x`, `.red`, `.gray` ...
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Member {
    /// One of the five components.
    Component(u8),
    /// POV-Ray's grey of red, green and blue (0.297, 0.589, 0.114).
    Gray,
}

impl Member {
    /// The member of this name.
    pub fn named(name: &str) -> Option<Member> {
        Some(match name {
            "x" | "u" | "red" => Member::Component(0),
            "y" | "v" | "green" => Member::Component(1),
            "z" | "blue" => Member::Component(2),
            "t" | "filter" => Member::Component(3),
            "transmit" => Member::Component(4),
            "gray" | "grey" => Member::Gray,
            _ => return None,
        })
    }

    /// This member of `v`.
    pub fn of(self, v: &[f64; 5]) -> f64 {
        match self {
            Member::Component(i) => v[i as usize],
            Member::Gray => 0.297 * v[0] + 0.589 * v[1] + 0.114 * v[2],
        }
    }
}

/// One instruction of a [`Program`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// Push a constant.
    Const(f64),
    /// Push a local.
    Load(u32),
    /// Pop into a local.
    Store(u32),
    /// Replace the top with the operation on it.
    Unary(Unary),
    /// Pop b, replace a with `a op b`.
    Binary(Binary),
    /// Replace the top `a` with `a op local` (a `Load` and a `Binary` in one).
    BinaryLoad(Binary, u32),
    /// Replace the top `a` with `a op constant` (a `Const` and a `Binary` in one).
    BinaryConst(Binary, f64),
    /// Pop the top; jump to the instruction if it is 0.
    JumpIfZero(u32),
    /// Jump to the instruction.
    Jump(u32),
    /// Pop the arguments of functions.inc's internal function (x, y, z and its
    /// own), push its value.
    Internal(u16),
    /// Pop x, y, z; push the value of pattern number `.0` of the program.
    Pattern(u32),
    /// Pop the source's arguments; push a member of its value.
    Vector(u32, Member),
}

/// A compiled function.
#[derive(Clone, Debug, Default)]
pub struct Program {
    /// The instructions.
    pub ops: Vec<Op>,
    /// The patterns `Op::Pattern` reads (`function { pattern { } }`).
    pub patterns: Vec<Arc<PatternPigment>>,
    /// The sources `Op::Vector` reads.
    pub sources: Vec<Source>,
    /// How many parameters it takes (locals 0..params).
    pub params: usize,
    /// How many locals it uses in all (parameters included).
    pub locals: usize,
    /// The deepest the value stack gets.
    pub stack: usize,
}

impl PartialEq for Program {
    /// Programs are compared by identity of their instructions (two
    /// declarations of the same text are different functions).
    fn eq(&self, o: &Program) -> bool {
        std::ptr::eq(self, o)
    }
}

/// What a program needs from the renderer: functions.inc's internal functions,
/// and pattern and pigment evaluation.
pub trait Host {
    /// Internal function `id` at `args` (x, y, z and its own parameters).
    fn internal(&self, id: usize, args: &[f64]) -> f64;
    /// The value of a pattern (its warps and transforms applied, no wave) at `p`.
    fn pattern(&self, pattern: &PatternPigment, p: Vec3) -> f64;
    /// The colour of a pigment at `p`.
    fn pigment(&self, pigment: &Pigment, p: Vec3) -> Color;
    /// POV-Ray's vector turbulence at `p` (`vturbulence`): `octaves` of
    /// vector noise, each `lambda` times the frequency and `omega` times the
    /// amplitude of the one before (0 without a renderer).
    fn vturbulence(&self, lambda: f64, omega: f64, octaves: u32, p: Vec3) -> Vec3 {
        let _ = (lambda, omega, octaves, p);
        Vec3::ZERO
    }
}

/// A host with no renderer behind it: internal functions, patterns and
/// pigments evaluate to 0.
pub struct NoHost;

impl Host for NoHost {
    fn internal(&self, _: usize, _: &[f64]) -> f64 {
        0.0
    }
    fn pattern(&self, _: &PatternPigment, _: Vec3) -> f64 {
        0.0
    }
    fn pigment(&self, _: &Pigment, _: Vec3) -> Color {
        Color::BLACK
    }
}

/// Locals and stack slots a program may use without a heap frame.
const FRAME: usize = 96;

impl Program {
    /// The value at `args` (missing ones are 0, extra ones ignored).
    pub fn eval<H: Host + ?Sized>(&self, args: &[f64], host: &H) -> f64 {
        let need = self.locals + self.stack;
        // The frame zeroed as small as the program allows (zeroing the whole
        // frame was 5 % of an isosurface's time).
        if need <= 16 {
            let mut frame = [0.0; 16];
            self.run(args, host, &mut frame)
        } else if need <= 32 {
            let mut frame = [0.0; 32];
            self.run(args, host, &mut frame)
        } else if need <= FRAME {
            let mut frame = [0.0; FRAME];
            self.run(args, host, &mut frame)
        } else {
            let mut frame = vec![0.0; need];
            self.run(args, host, &mut frame)
        }
    }

    /// The value at (x, y, z).
    #[inline]
    pub fn eval3<H: Host + ?Sized>(&self, p: Vec3, host: &H) -> f64 {
        self.eval(&[p.x, p.y, p.z], host)
    }

    fn run<H: Host + ?Sized>(&self, args: &[f64], host: &H, frame: &mut [f64]) -> f64 {
        let n = args.len().min(self.params);
        frame[..n].copy_from_slice(&args[..n]);
        let (locals, stack) = frame.split_at_mut(self.locals);
        let mut sp = 0usize;
        let mut pc = 0usize;
        let ops = &self.ops[..];
        while pc < ops.len() {
            match ops[pc] {
                Op::Const(c) => {
                    stack[sp] = c;
                    sp += 1;
                }
                Op::Load(i) => {
                    stack[sp] = locals[i as usize];
                    sp += 1;
                }
                Op::Store(i) => {
                    sp -= 1;
                    locals[i as usize] = stack[sp];
                }
                Op::Unary(u) => stack[sp - 1] = u.apply(stack[sp - 1]),
                Op::Binary(b) => {
                    sp -= 1;
                    stack[sp - 1] = b.apply(stack[sp - 1], stack[sp]);
                }
                Op::BinaryLoad(b, i) => {
                    stack[sp - 1] = b.apply(stack[sp - 1], locals[i as usize]);
                }
                Op::BinaryConst(b, c) => {
                    stack[sp - 1] = b.apply(stack[sp - 1], c);
                }
                Op::JumpIfZero(t) => {
                    sp -= 1;
                    if stack[sp] == 0.0 {
                        pc = t as usize;
                        continue;
                    }
                }
                Op::Jump(t) => {
                    pc = t as usize;
                    continue;
                }
                Op::Internal(id) => {
                    let k = 3 + INTERNAL.get(id as usize).map_or(0, |e| e.1);
                    sp -= k;
                    stack[sp] = host.internal(id as usize, &stack[sp..sp + k]);
                    sp += 1;
                }
                Op::Pattern(i) => {
                    sp -= 3;
                    let p = Vec3::new(stack[sp], stack[sp + 1], stack[sp + 2]);
                    stack[sp] = host.pattern(&self.patterns[i as usize], p);
                    sp += 1;
                }
                Op::Vector(i, m) => {
                    let s = &self.sources[i as usize];
                    let k = s.arity();
                    sp -= k;
                    let v = source_value(s, &stack[sp..sp + k], host);
                    stack[sp] = m.of(&v);
                    sp += 1;
                }
            }
            pc += 1;
        }
        if sp == 0 {
            0.0
        } else {
            stack[sp - 1]
        }
    }
}

/// The five values of a vector source at `args`.
pub fn source_value<H: Host + ?Sized>(s: &Source, args: &[f64], host: &H) -> [f64; 5] {
    let at = |i: usize| args.get(i).copied().unwrap_or(0.0);
    match s {
        Source::Pigment(p) => {
            let c = host.pigment(p, Vec3::new(at(0), at(1), at(2)));
            [c.rgb.x, c.rgb.y, c.rgb.z, c.filter, c.transmit]
        }
        Source::Transform(t) => {
            let q = t.point(Vec3::new(at(0), at(1), at(2)));
            [q.x, q.y, q.z, 0.0, 0.0]
        }
        Source::Spline(sp) => sp.eval(at(0)),
    }
}

/// A function's expression, as the parser reads it; [`compile`] turns it into
/// a [`Program`].
#[derive(Clone, Debug)]
pub enum Expr {
    /// A constant.
    Const(f64),
    /// A parameter by position.
    Param(usize),
    /// A one-argument operation.
    Unary(Unary, Box<Expr>),
    /// A two-argument operation.
    Binary(Binary, Box<Expr>, Box<Expr>),
    /// `c ? a : b` (only the branch taken is evaluated).
    Select(Box<Expr>, Box<Expr>, Box<Expr>),
    /// functions.inc's internal function with its arguments (x, y, z and its own).
    Internal(u16, Vec<Expr>),
    /// A pattern's value at three arguments.
    Pattern(Arc<PatternPigment>, Vec<Expr>),
    /// A member of a vector function's value at its arguments.
    Vector(Source, Member, Vec<Expr>),
    /// Another function, inlined with its arguments.
    Call(Arc<Def>, Vec<Expr>),
    /// `sum(i, from, to, body)` or (`product`) `prod(...)`: `body` for `i`
    /// from `from` while `i <= to` (both evaluated once), in steps of 1,
    /// added to 0 or multiplied into 1, as POV-Ray 3.7 compiles them.
    Seq {
        /// `prod` (else `sum`).
        product: bool,
        /// The variable's first value.
        from: Box<Expr>,
        /// Its last value.
        to: Box<Expr>,
        /// What is added or multiplied, for each value.
        body: Box<Expr>,
    },
    /// The variable of the enclosing `sum` or `prod` this many levels out
    /// from the function's outermost one (0: the outermost).
    LoopVar(usize),
}

/// A declared function: its parameter count and body.
#[derive(Clone, Debug)]
pub struct Def {
    /// How many parameters.
    pub params: usize,
    /// The body over `Expr::Param(0..params)`.
    pub body: Expr,
}

/// The most instructions a program may have (calls are inlined; a chain of
/// functions each calling the next several times grows quickly).
pub const MAX_OPS: usize = 1 << 22;

/// Compile `def` to a program taking its parameters.
pub fn compile(def: &Def) -> Result<Program, String> {
    let mut c = Compiler {
        p: Program {
            params: def.params,
            locals: def.params,
            ..Program::default()
        },
        depth: 0,
        next_local: def.params,
        work: 0,
        loops: Vec::new(),
    };
    c.emit(&def.body, 0)?;
    c.p.ops = fuse(std::mem::take(&mut c.p.ops));
    Ok(c.p)
}

/// The program with each `Load` or `Const` that feeds a `Binary` fused
/// into one instruction with it (half the dispatches of most arithmetic; the
/// same operations in the same order). A `Binary` that a jump lands on
/// stays apart; jumps are renumbered.
fn fuse(ops: Vec<Op>) -> Vec<Op> {
    let n = ops.len();
    let mut target = vec![false; n + 1];
    for op in &ops {
        if let Op::Jump(t) | Op::JumpIfZero(t) = op {
            target[*t as usize] = true;
        }
    }
    let mut at = vec![0u32; n + 1];
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        at[i] = out.len() as u32;
        let fused = match (ops[i], ops.get(i + 1)) {
            (Op::Load(l), Some(&Op::Binary(b))) if !target[i + 1] => Some(Op::BinaryLoad(b, l)),
            (Op::Const(c), Some(&Op::Binary(b))) if !target[i + 1] => Some(Op::BinaryConst(b, c)),
            _ => None,
        };
        match fused {
            Some(op) => {
                at[i + 1] = out.len() as u32;
                out.push(op);
                i += 2;
            }
            None => {
                out.push(ops[i]);
                i += 1;
            }
        }
    }
    at[n] = out.len() as u32;
    for op in &mut out {
        if let Op::Jump(t) | Op::JumpIfZero(t) = op {
            *t = at[*t as usize];
        }
    }
    out
}

struct Compiler {
    p: Program,
    depth: usize,
    /// The first local free for the next inlined call (a call's locals are
    /// free again once its body is written).
    next_local: usize,
    /// Instructions written in all, folded ones included (bounds the time a
    /// chain of functions calling each other several times takes).
    work: usize,
    /// The locals of the `sum`s and `prod`s being written in the body being
    /// written, outermost first (an inlined call's body has its own).
    loops: Vec<u32>,
}

impl Compiler {
    fn push(&mut self, op: Op) -> Result<(), String> {
        self.work += 1;
        if self.p.ops.len() >= MAX_OPS || self.work >= 4 * MAX_OPS {
            return Err(format!(
                "the function is too large once its calls are written out (over {MAX_OPS} steps)"
            ));
        }
        match op {
            Op::Const(_) | Op::Load(_) => self.depth += 1,
            Op::Store(_) | Op::Binary(_) | Op::JumpIfZero(_) => self.depth -= 1,
            Op::Internal(id) => self.depth -= 2 + INTERNAL[id as usize].1,
            Op::Pattern(_) => self.depth -= 2,
            Op::Vector(i, _) => self.depth -= self.p.sources[i as usize].arity() - 1,
            Op::Unary(_) | Op::Jump(_) | Op::BinaryLoad(..) | Op::BinaryConst(..) => {}
        }
        self.p.stack = self.p.stack.max(self.depth);
        self.p.ops.push(op);
        Ok(())
    }

    /// The constant the instructions from `start` on compute, if they are one.
    fn constant_from(&self, start: usize) -> Option<f64> {
        match self.p.ops[start..] {
            [Op::Const(c)] => Some(c),
            _ => None,
        }
    }

    /// Emit arguments, exactly `n` of them (missing ones 0, extra ones left out).
    fn args(&mut self, args: &[Expr], n: usize, base: u32) -> Result<(), String> {
        for i in 0..n {
            match args.get(i) {
                Some(a) => self.emit(a, base)?,
                None => self.push(Op::Const(0.0))?,
            }
        }
        Ok(())
    }

    fn emit(&mut self, e: &Expr, base: u32) -> Result<(), String> {
        let start = self.p.ops.len();
        match e {
            Expr::Const(c) => self.push(Op::Const(*c))?,
            Expr::Param(i) => {
                // A parameter past the function's own reads 0 (the parser
                // never makes one; a hand-built tree might).
                if base as usize + *i >= self.next_local {
                    self.push(Op::Const(0.0))?
                } else {
                    self.push(Op::Load(base + *i as u32))?
                }
            }
            Expr::Unary(u, a) => {
                self.emit(a, base)?;
                match self.constant_from(start) {
                    Some(c) => self.p.ops[start] = Op::Const(u.apply(c)),
                    None => self.push(Op::Unary(*u))?,
                }
            }
            Expr::Binary(b, l, r) => {
                self.emit(l, base)?;
                let mid = self.p.ops.len();
                self.emit(r, base)?;
                match (self.constant_from_pair(start, mid), *b) {
                    (Some((x, y)), _) => {
                        self.p.ops.truncate(start);
                        self.depth -= 2;
                        self.push(Op::Const(b.apply(x, y)))?;
                    }
                    _ => self.push(Op::Binary(*b))?,
                }
            }
            Expr::Select(c, a, b) => {
                self.emit(c, base)?;
                if let Some(v) = self.constant_from(start) {
                    self.p.ops.truncate(start);
                    self.depth -= 1;
                    return self.emit(if v != 0.0 { a } else { b }, base);
                }
                let jz = self.p.ops.len();
                self.push(Op::JumpIfZero(0))?;
                self.emit(a, base)?;
                let j = self.p.ops.len();
                self.push(Op::Jump(0))?;
                self.depth -= 1;
                let else_at = self.p.ops.len() as u32;
                self.emit(b, base)?;
                let end = self.p.ops.len() as u32;
                self.p.ops[jz] = Op::JumpIfZero(else_at);
                self.p.ops[j] = Op::Jump(end);
            }
            Expr::Internal(id, args) => {
                let n = 3 + INTERNAL.get(*id as usize).map_or(0, |e| e.1);
                if *id as usize >= INTERNAL.len() {
                    return Err(format!(
                        "internal({id}) is not one of POV-Ray's internal functions (0 to {})",
                        INTERNAL.len() - 1
                    ));
                }
                self.args(args, n, base)?;
                self.push(Op::Internal(*id))?;
            }
            Expr::Pattern(p, args) => {
                self.args(args, 3, base)?;
                let i = self.p.patterns.len() as u32;
                self.p.patterns.push(p.clone());
                self.push(Op::Pattern(i))?;
            }
            Expr::Vector(s, m, args) => {
                self.args(args, s.arity(), base)?;
                let i = self.p.sources.len() as u32;
                self.p.sources.push(s.clone());
                self.push(Op::Vector(i, *m))?;
            }
            Expr::Call(def, args) => {
                let callee = self.next_local as u32;
                self.next_local += def.params;
                self.p.locals = self.p.locals.max(self.next_local);
                self.args(args, def.params, base)?;
                for i in (0..def.params).rev() {
                    self.push(Op::Store(callee + i as u32))?;
                }
                let outer = std::mem::take(&mut self.loops);
                let body = self.emit(&def.body, callee);
                self.loops = outer;
                body?;
                self.next_local -= def.params;
            }
            Expr::Seq {
                product,
                from,
                to,
                body,
            } => {
                // Three locals: the variable, the running result, the limit.
                let var = self.next_local as u32;
                let (acc, limit) = (var + 1, var + 2);
                self.next_local += 3;
                self.p.locals = self.p.locals.max(self.next_local);
                self.push(Op::Const(if *product { 1.0 } else { 0.0 }))?;
                self.push(Op::Store(acc))?;
                self.emit(from, base)?;
                self.push(Op::Store(var))?;
                self.emit(to, base)?;
                self.push(Op::Store(limit))?;
                let begin = self.p.ops.len() as u32;
                self.push(Op::Load(var))?;
                self.push(Op::Load(limit))?;
                self.push(Op::Binary(Binary::Le))?;
                let exit = self.p.ops.len();
                self.push(Op::JumpIfZero(0))?;
                self.loops.push(var);
                let written = self.emit(body, base);
                self.loops.pop();
                written?;
                self.push(Op::Load(acc))?;
                self.push(Op::Binary(if *product { Binary::Mul } else { Binary::Add }))?;
                self.push(Op::Store(acc))?;
                self.push(Op::Load(var))?;
                self.push(Op::Const(1.0))?;
                self.push(Op::Binary(Binary::Add))?;
                self.push(Op::Store(var))?;
                self.push(Op::Jump(begin))?;
                self.p.ops[exit] = Op::JumpIfZero(self.p.ops.len() as u32);
                self.push(Op::Load(acc))?;
                self.next_local -= 3;
            }
            Expr::LoopVar(d) => match self.loops.get(*d) {
                Some(&slot) => self.push(Op::Load(slot))?,
                None => return Err(format!("a sum or prod variable outside its loop ({d})")),
            },
        }
        Ok(())
    }

    fn constant_from_pair(&self, start: usize, mid: usize) -> Option<(f64, f64)> {
        match (&self.p.ops[start..mid], &self.p.ops[mid..]) {
            ([Op::Const(a)], [Op::Const(b)]) => Some((*a, *b)),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn def(params: usize, body: Expr) -> Def {
        Def { params, body }
    }
    fn p(i: usize) -> Box<Expr> {
        Box::new(Expr::Param(i))
    }
    fn k(c: f64) -> Box<Expr> {
        Box::new(Expr::Const(c))
    }

    #[test]
    fn arithmetic_select_and_folding() {
        // x*x + y*y - 1, with a folded constant (2 - 1)
        let e = Expr::Binary(
            Binary::Sub,
            Box::new(Expr::Binary(
                Binary::Add,
                Box::new(Expr::Binary(Binary::Mul, p(0), p(0))),
                Box::new(Expr::Binary(Binary::Mul, p(1), p(1))),
            )),
            Box::new(Expr::Binary(Binary::Sub, k(2.0), k(1.0))),
        );
        let prog = compile(&def(3, e)).unwrap();
        assert_eq!(prog.eval(&[3.0, 4.0, 0.0], &NoHost), 24.0);
        // (2 - 1) folded to 1, which the subtraction takes fused with it; each
        // product takes its second x (y) fused: 6 instructions, not 9.
        assert!(prog.ops.contains(&Op::BinaryConst(Binary::Sub, 1.0)));
        assert_eq!(
            prog.ops,
            vec![
                Op::Load(0),
                Op::BinaryLoad(Binary::Mul, 0),
                Op::Load(1),
                Op::BinaryLoad(Binary::Mul, 1),
                Op::Binary(Binary::Add),
                Op::BinaryConst(Binary::Sub, 1.0),
            ]
        );
        assert!(!prog
            .ops
            .iter()
            .any(|op| matches!(op, Op::Const(c) | Op::BinaryConst(_, c) if *c == 2.0)));
        // x < 0 ? -x : sqrt(x)
        let s = Expr::Select(
            Box::new(Expr::Binary(Binary::Lt, p(0), k(0.0))),
            Box::new(Expr::Unary(Unary::Neg, p(0))),
            Box::new(Expr::Unary(Unary::Sqrt, p(0))),
        );
        let prog = compile(&def(1, s)).unwrap();
        assert_eq!(prog.eval(&[-5.0], &NoHost), 5.0);
        assert_eq!(prog.eval(&[16.0], &NoHost), 4.0);
        assert_eq!(prog.stack, 2);
    }

    #[test]
    fn calls_are_inlined_with_their_own_parameters() {
        // g(a, b) = a - 2b; f(x, y, z) = g(y, x) * g(z, 1)
        let g = Arc::new(def(
            2,
            Expr::Binary(
                Binary::Sub,
                p(0),
                Box::new(Expr::Binary(Binary::Mul, k(2.0), p(1))),
            ),
        ));
        let f = Expr::Binary(
            Binary::Mul,
            Box::new(Expr::Call(g.clone(), vec![Expr::Param(1), Expr::Param(0)])),
            Box::new(Expr::Call(g, vec![Expr::Param(2), Expr::Const(1.0)])),
        );
        let prog = compile(&def(3, f)).unwrap();
        // g(2, 1) * g(5, 1) = 0 * 3; g(7, 1) * g(4, 1) = 5 * 2
        assert_eq!(prog.eval(&[1.0, 2.0, 5.0], &NoHost), 0.0);
        assert_eq!(prog.eval(&[1.0, 7.0, 4.0], &NoHost), 10.0);
        // The second call reuses the first one's two locals.
        assert_eq!(prog.locals, 5);
    }

    #[test]
    fn vector_sources_and_members() {
        let s = Source::Spline(Arc::new(Spline::new(
            SplineKind::Linear,
            vec![
                (0.0, [0.0, 10.0, 0.0, 0.0, 0.0]),
                (1.0, [2.0, 20.0, 1.0, 0.0, 0.0]),
            ],
        )));
        let e = Expr::Vector(s, Member::Component(1), vec![Expr::Param(0)]);
        let prog = compile(&def(1, e)).unwrap();
        assert_eq!(prog.eval(&[0.25], &NoHost), 12.5);
        let t = Source::Transform(Box::new(Transform::translate(Vec3::new(1.0, 2.0, 3.0))));
        let e = Expr::Vector(
            t,
            Member::Component(2),
            vec![Expr::Param(0), Expr::Param(1), Expr::Param(2)],
        );
        assert_eq!(
            compile(&def(3, e)).unwrap().eval(&[0.0, 0.0, 1.0], &NoHost),
            4.0
        );
        assert!((Member::Gray.of(&[1.0, 1.0, 1.0, 0.0, 0.0]) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn sums_and_products_loop_over_their_variable() {
        // sum(i, 1, x, i * y) and prod(i, 1, 4, sum(j, 0, i, j)) + x
        let s = Expr::Seq {
            product: false,
            from: k(1.0),
            to: p(0),
            body: Box::new(Expr::Binary(Binary::Mul, Box::new(Expr::LoopVar(0)), p(1))),
        };
        let prog = compile(&def(2, s)).unwrap();
        assert_eq!(prog.eval(&[4.0, 2.0], &NoHost), 20.0);
        assert_eq!(prog.eval(&[4.5, 2.0], &NoHost), 20.0);
        // An empty range gives the neutral value.
        assert_eq!(prog.eval(&[0.0, 2.0], &NoHost), 0.0);
        let inner = Expr::Seq {
            product: false,
            from: k(0.0),
            to: Box::new(Expr::LoopVar(0)),
            body: Box::new(Expr::LoopVar(1)),
        };
        let outer = Expr::Binary(
            Binary::Add,
            Box::new(Expr::Seq {
                product: true,
                from: k(1.0),
                to: k(4.0),
                body: Box::new(inner),
            }),
            p(0),
        );
        // (0+1) (0+1+2) (0+1+2+3) (0+...+4) = 1 * 3 * 6 * 10 = 180
        assert_eq!(
            compile(&def(1, outer)).unwrap().eval(&[0.5], &NoHost),
            180.5
        );
        // A call's body has its own loop variables.
        let g = Arc::new(def(
            1,
            Expr::Seq {
                product: false,
                from: k(1.0),
                to: p(0),
                body: Box::new(Expr::LoopVar(0)),
            },
        ));
        let f = Expr::Seq {
            product: false,
            from: k(1.0),
            to: k(3.0),
            body: Box::new(Expr::Call(g, vec![Expr::LoopVar(0)])),
        };
        // g(1) + g(2) + g(3) = 1 + 3 + 6
        assert_eq!(compile(&def(0, f)).unwrap().eval(&[], &NoHost), 10.0);
    }

    #[test]
    fn large_stacks_use_a_heap_frame() {
        // ((((x + x) + x) ...)) nested to the right: depth grows with each term.
        let mut e = Expr::Param(0);
        for _ in 0..200 {
            e = Expr::Binary(Binary::Add, p(0), Box::new(e));
        }
        let prog = compile(&def(1, e)).unwrap();
        assert!(prog.stack > FRAME);
        assert_eq!(prog.eval(&[1.0], &NoHost), 201.0);
    }
}
