//! The description of POV-Ray's `julia_fractal`: a Julia set of a map of
//! four-dimensional numbers (quaternions or hypercomplex numbers), seen
//! through a 3D hyperplane of 4D space.

use luz_math::{Bounds3, Vec3};

/// The number system the fractal's map works in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algebra {
    /// `quaternion` (the default): only `sqr` and `cube` are defined.
    Quaternion,
    /// `hypercomplex`: commutative 4D numbers, where every function below
    /// applies (through the two complex numbers a hypercomplex number splits
    /// into).
    Hypercomplex,
}

/// The map iterated, `z ← f(z) + c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JuliaFunction {
    /// `sqr`: z² (the default).
    Sqr,
    /// `cube`: z³ (for hypercomplex numbers POV-Ray iterates z² here too,
    /// with another step size).
    Cube,
    /// `reciprocal`: 1/z (hypercomplex only).
    Reciprocal,
    /// `exp` (hypercomplex only).
    Exp,
    /// `ln` (hypercomplex only).
    Ln,
    /// `sin` (hypercomplex only).
    Sin,
    /// `asin` (hypercomplex only).
    Asin,
    /// `cos` (hypercomplex only).
    Cos,
    /// `acos` (hypercomplex only).
    Acos,
    /// `tan` (hypercomplex only).
    Tan,
    /// `atan` (hypercomplex only).
    Atan,
    /// `sinh` (hypercomplex only).
    Sinh,
    /// `asinh` (hypercomplex only).
    Asinh,
    /// `cosh` (hypercomplex only).
    Cosh,
    /// `acosh` (hypercomplex only).
    Acosh,
    /// `tanh` (hypercomplex only).
    Tanh,
    /// `atanh` (hypercomplex only).
    Atanh,
    /// `pwr(re, im)`: z raised to a complex exponent (hypercomplex only).
    Pwr(f64, f64),
}

impl JuliaFunction {
    /// The keyword that names the function (`pwr` for any exponent).
    pub fn keyword(&self) -> &'static str {
        match self {
            JuliaFunction::Sqr => "sqr",
            JuliaFunction::Cube => "cube",
            JuliaFunction::Reciprocal => "reciprocal",
            JuliaFunction::Exp => "exp",
            JuliaFunction::Ln => "ln",
            JuliaFunction::Sin => "sin",
            JuliaFunction::Asin => "asin",
            JuliaFunction::Cos => "cos",
            JuliaFunction::Acos => "acos",
            JuliaFunction::Tan => "tan",
            JuliaFunction::Atan => "atan",
            JuliaFunction::Sinh => "sinh",
            JuliaFunction::Asinh => "asinh",
            JuliaFunction::Cosh => "cosh",
            JuliaFunction::Acosh => "acosh",
            JuliaFunction::Tanh => "tanh",
            JuliaFunction::Atanh => "atanh",
            JuliaFunction::Pwr(..) => "pwr",
        }
    }
}

/// `julia_fractal { <c> ... }`: the points `p` of object space whose 4D
/// point `(p.x, p.y, p.z, w)` — `w` chosen so the point lies on the slice
/// hyperplane — stays bounded for `max_iteration` steps of `z ← f(z) + c`.
#[derive(Clone, Debug, PartialEq)]
pub struct JuliaData {
    /// The Julia parameter `c`, `<x, y, z, t>`.
    pub parameter: [f64; 4],
    /// `quaternion` or `hypercomplex`.
    pub algebra: Algebra,
    /// The map's function (`sqr` by default).
    pub function: JuliaFunction,
    /// `max_iteration` (20): how many steps a point must stay bounded (at
    /// least 1).
    pub max_iteration: u32,
    /// `precision` (20, at least 1): the ray march steps by no less than
    /// `1 / precision`.
    pub precision: f64,
    /// The slice hyperplane's normal `<x, y, z, t>` as written (`<0, 0, 0,
    /// 1>` by default; its `t` is not 0). The renderer normalises it.
    pub slice: [f64; 4],
    /// The slice hyperplane's distance from the origin along its (unit)
    /// normal (0).
    pub slice_distance: f64,
}

impl Default for JuliaData {
    /// POV-Ray's defaults with the parameter `<1, 0, 0, 0>`.
    fn default() -> JuliaData {
        JuliaData {
            parameter: [1.0, 0.0, 0.0, 0.0],
            algebra: Algebra::Quaternion,
            function: JuliaFunction::Sqr,
            max_iteration: 20,
            precision: 20.0,
            slice: [0.0, 0.0, 0.0, 1.0],
            slice_distance: 0.0,
        }
    }
}

impl JuliaData {
    /// The radius of the bounding sphere about the origin (as POV-Ray
    /// computes it): `min(2, 1 + |c|)` for quaternions, 4 for hypercomplex
    /// numbers.
    pub fn bounding_radius(&self) -> f64 {
        match self.algebra {
            Algebra::Quaternion => {
                let [x, y, z, t] = self.parameter;
                let r = 1.0 + (x * x + y * y + z * z + t * t).sqrt() + 1e-7;
                r.min(2.0)
            }
            Algebra::Hypercomplex => 4.0,
        }
    }

    /// The bounding sphere's box, object space.
    pub fn bounds(&self) -> Bounds3 {
        let r = self.bounding_radius();
        Bounds3::new(Vec3::splat(-r), Vec3::splat(r))
    }
}
