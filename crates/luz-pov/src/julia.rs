//! `julia_fractal { <c> ... }`: the 4D parameter, then in any order (the
//! last one given wins) `quaternion` / `hypercomplex`, the function (`sqr`,
//! `cube`, `reciprocal`, `pwr(re, im)` or one of `exp ln sin asin cos acos
//! tan atan sinh asinh cosh acosh tanh atanh`), `max_iteration N`,
//! `precision P` and `slice <normal>, distance`, as POV-Ray 3.7's parser
//! reads them.

use std::sync::Arc;

use luz_scene::julia::{Algebra, JuliaFunction};
use luz_scene::{JuliaData, Shape};

use crate::lexer::TokenKind;
use crate::objects::PovObject;
use crate::parser::{PResult, Parser};
use crate::source::Span;

/// The most `max_iteration` luz accepts (each step of every ray keeps its
/// iterates).
const MAX_ITERATIONS: f64 = 1e6;

/// The functions named by float-function keywords.
fn function_keyword(k: &str) -> Option<JuliaFunction> {
    use JuliaFunction as F;
    Some(match k {
        "sqr" => F::Sqr,
        "cube" => F::Cube,
        "reciprocal" => F::Reciprocal,
        "exp" => F::Exp,
        "ln" => F::Ln,
        "sin" => F::Sin,
        "asin" => F::Asin,
        "cos" => F::Cos,
        "acos" => F::Acos,
        "tan" => F::Tan,
        "atan" => F::Atan,
        "sinh" => F::Sinh,
        "asinh" => F::Asinh,
        "cosh" => F::Cosh,
        "acosh" => F::Acosh,
        "tanh" => F::Tanh,
        "atanh" => F::Atanh,
        _ => return None,
    })
}

impl Parser {
    /// A 4D vector as POV-Ray's `Parse_Vector4D` reads it: fewer components
    /// are padded with 0 (a float `f` is `<f, 0, 0, 0>`, not repeated);
    /// more (a colour) is an error. Gives the vector, its span and its
    /// number of components.
    fn parse_vector4(&mut self, what: &str) -> PResult<([f64; 4], Span, u8)> {
        let span = self.peek_token()?.span;
        let n = self.parse_num()?;
        if n.dim > 4 || n.color {
            return Err(self.error_at(
                span,
                format!(
                    "{what} is a 4D vector <x, y, z, t>, found a colour or a 5-component vector"
                ),
            ));
        }
        let mut v = [0.0; 4];
        v[..n.dim as usize].copy_from_slice(&n.c[..n.dim as usize]);
        Ok((v, span, n.dim))
    }

    /// After a `julia_fractal`'s own modifiers: POV-Ray 3.7 sets the fractal
    /// up only then, which clears an `inverse` given among them (one given
    /// to `object { }` around it stays).
    pub(crate) fn finish_julia(&mut self, obj: &mut PovObject, span: Span) {
        if obj.object.inverse {
            obj.object.inverse = false;
            self.warn_scene(
                span,
                "`inverse` inside a julia_fractal is undone by POV-Ray 3.7 (it sets the fractal up after its modifiers); ignored as POV-Ray does: use `object { ... inverse }`",
            );
        }
    }

    /// The body of `julia_fractal` after `{`, up to its object modifiers.
    pub(crate) fn parse_julia(&mut self) -> PResult<Shape> {
        let mut d = JuliaData::default();
        let (c, span, dim) = self.parse_vector4("a julia_fractal's parameter")?;
        if dim < 4 {
            self.warn_scene(
                span,
                format!(
                    "a julia_fractal's parameter has {dim} component{}: the rest are 0, as POV-Ray does",
                    if dim == 1 { "" } else { "s" }
                ),
            );
        }
        d.parameter = c;
        let mut function_at: Option<Span> = None;
        loop {
            let t = self.peek_token()?.clone();
            let TokenKind::Ident(k) = &t.kind else { break };
            if let Some(f) = function_keyword(k) {
                self.next()?;
                d.function = f;
                function_at = Some(t.span);
                continue;
            }
            match &**k {
                "pwr" => {
                    self.next()?;
                    self.expect("(", "after pwr")?;
                    let re = self.parse_float()?;
                    self.comma()?;
                    let im = self.parse_float()?;
                    self.expect(")", "to close pwr( re, im )")?;
                    d.function = JuliaFunction::Pwr(re, im);
                    function_at = Some(t.span);
                }
                "quaternion" => {
                    self.next()?;
                    d.algebra = Algebra::Quaternion;
                }
                "hypercomplex" => {
                    self.next()?;
                    d.algebra = Algebra::Hypercomplex;
                }
                "max_iteration" => {
                    self.next()?;
                    let sp = self.peek_token()?.span;
                    let n = self.parse_float()?.floor();
                    if n > MAX_ITERATIONS {
                        return Err(self.error_at(
                            sp,
                            format!("a julia_fractal's max_iteration is at most {MAX_ITERATIONS}, found {n}"),
                        ));
                    }
                    if n.is_nan() || n < 1.0 {
                        self.warn_scene(
                            sp,
                            "julia_fractal `max_iteration` below 1: using 1, as POV-Ray does",
                        );
                        d.max_iteration = 1;
                    } else {
                        d.max_iteration = n as u32;
                    }
                }
                "precision" => {
                    self.next()?;
                    let sp = self.peek_token()?.span;
                    let p = self.parse_float()?;
                    if p.is_nan() || p < 1.0 {
                        self.warn_scene(
                            sp,
                            "julia_fractal `precision` below 1: using 1, as POV-Ray does",
                        );
                        d.precision = 1.0;
                    } else {
                        d.precision = p;
                    }
                }
                "slice" => {
                    self.next()?;
                    let (s, sp, _) = self.parse_vector4("a julia_fractal's slice normal")?;
                    self.comma()?;
                    let dist = self.parse_float()?;
                    let p = s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3];
                    if p.is_nan() || p.abs() < 1e-10 {
                        return Err(self.error_at(sp, "a julia_fractal's slice normal is zero"));
                    }
                    if s[3].is_nan() || s[3].abs() < 1e-10 {
                        return Err(self.error_at(
                            sp,
                            "a julia_fractal's slice normal has a zero t component (the slice would not be a 3D space over x, y, z)",
                        ));
                    }
                    d.slice = s;
                    d.slice_distance = dist;
                }
                _ => break,
            }
        }
        if d.algebra == Algebra::Quaternion
            && !matches!(d.function, JuliaFunction::Sqr | JuliaFunction::Cube)
        {
            let at = function_at.unwrap_or(span);
            return Err(self.error_at(
                at,
                format!(
                    "a quaternion julia_fractal takes only `sqr` or `cube`, found `{}` (the other functions need `hypercomplex`)",
                    d.function.keyword()
                ),
            ));
        }
        Ok(Shape::Julia(Arc::new(d)))
    }
}
