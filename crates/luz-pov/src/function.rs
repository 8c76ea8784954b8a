//! `function { }` declarations, compiled to a small expression tree and
//! evaluated by walking it; and `spline { }`.
//!
//! A function body uses the expression grammar over its parameters (`x y z`
//! by default), constants, the built-in float functions, other declared
//! functions, and `internal(N)` (functions.inc's built-ins, which evaluate to
//! 0 for now with a warning). `function { pattern {..} }` and
//! `function { pigment {..} }` are parsed and evaluate to 0.

use std::rc::Rc;

use luz_math::Vec3;

use crate::lexer::TokenKind;
use crate::parser::{describe, PResult, Parser};
use crate::source::Span;
use crate::value::{Num, Value};

/// A compiled function expression.
#[derive(Debug, Clone)]
pub enum FunctionExpr {
    /// A constant.
    Constant(f64),
    /// A parameter by index.
    Parameter(usize),
    /// Unary minus.
    Negate(Box<FunctionExpr>),
    /// Logical not.
    Not(Box<FunctionExpr>),
    /// A binary operator.
    Binary(&'static str, Box<FunctionExpr>, Box<FunctionExpr>),
    /// `c ? a : b`.
    Select(Box<FunctionExpr>, Box<FunctionExpr>, Box<FunctionExpr>),
    /// A built-in function.
    Builtin(&'static str, Vec<FunctionExpr>),
    /// Another user function.
    Call(Rc<Function>, Vec<FunctionExpr>),
}

/// A user function: parameter names and body.
#[derive(Debug)]
pub struct Function {
    /// Parameter names.
    pub params: Vec<Rc<str>>,
    /// The body.
    pub body: FunctionExpr,
}

const BUILTINS: &[(&str, usize)] = &[
    ("abs", 1),
    ("acos", 1),
    ("acosh", 1),
    ("asin", 1),
    ("asinh", 1),
    ("atan", 1),
    ("atanh", 1),
    ("ceil", 1),
    ("cos", 1),
    ("cosh", 1),
    ("degrees", 1),
    ("exp", 1),
    ("floor", 1),
    ("int", 1),
    ("ln", 1),
    ("log", 1),
    ("radians", 1),
    ("sin", 1),
    ("sinh", 1),
    ("sqrt", 1),
    ("tan", 1),
    ("tanh", 1),
    ("atan2", 2),
    ("pow", 2),
    ("mod", 2),
    ("div", 2),
    ("min", 0),
    ("max", 0),
    ("select", 0),
    ("internal", 1),
    ("prod", 0),
    ("sum", 0),
];

impl Function {
    /// Call with arguments (missing ones are 0).
    pub fn call(&self, args: &[f64]) -> Result<Num, String> {
        let mut a = vec![0.0; self.params.len().max(args.len())];
        a[..args.len()].copy_from_slice(args);
        Ok(Num::float(eval(&self.body, &a)))
    }
}

fn eval(e: &FunctionExpr, a: &[f64]) -> f64 {
    match e {
        FunctionExpr::Constant(c) => *c,
        FunctionExpr::Parameter(i) => a.get(*i).copied().unwrap_or(0.0),
        FunctionExpr::Negate(x) => -eval(x, a),
        FunctionExpr::Not(x) => f64::from(eval(x, a) == 0.0),
        FunctionExpr::Binary(op, l, r) => {
            let (l, r) = (eval(l, a), eval(r, a));
            match *op {
                "+" => l + r,
                "-" => l - r,
                "*" => l * r,
                "/" => l / r,
                "&" => f64::from(l != 0.0 && r != 0.0),
                "|" => f64::from(l != 0.0 || r != 0.0),
                "=" => f64::from(l == r),
                "!=" => f64::from(l != r),
                "<" => f64::from(l < r),
                "<=" => f64::from(l <= r),
                ">" => f64::from(l > r),
                _ => f64::from(l >= r),
            }
        }
        FunctionExpr::Select(c, x, y) => {
            if eval(c, a) != 0.0 {
                eval(x, a)
            } else {
                eval(y, a)
            }
        }
        FunctionExpr::Builtin(name, args) => {
            let v: Vec<f64> = args.iter().map(|x| eval(x, a)).collect();
            let x = v.first().copied().unwrap_or(0.0);
            let y = v.get(1).copied().unwrap_or(0.0);
            match *name {
                "abs" => x.abs(),
                "acos" => x.acos(),
                "acosh" => x.acosh(),
                "asin" => x.asin(),
                "asinh" => x.asinh(),
                "atan" => x.atan(),
                "atanh" => x.atanh(),
                "ceil" => x.ceil(),
                "cos" => x.cos(),
                "cosh" => x.cosh(),
                "degrees" => x.to_degrees(),
                "exp" => x.exp(),
                "floor" => x.floor(),
                "int" => x.trunc(),
                "ln" => x.ln(),
                "log" => x.log10(),
                "radians" => x.to_radians(),
                "sin" => x.sin(),
                "sinh" => x.sinh(),
                "sqrt" => x.sqrt(),
                "tan" => x.tan(),
                "tanh" => x.tanh(),
                "atan2" => x.atan2(y),
                "pow" => x.powf(y),
                "mod" => x % y,
                "div" => (x / y).trunc(),
                "min" => v.iter().copied().fold(f64::INFINITY, f64::min),
                "max" => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                "select" => {
                    if v.len() == 3 {
                        if x < 0.0 {
                            v[1]
                        } else {
                            v[2]
                        }
                    } else if x < 0.0 {
                        v[1]
                    } else if x == 0.0 {
                        v[2]
                    } else {
                        v[3]
                    }
                }
                _ => 0.0,
            }
        }
        FunctionExpr::Call(f, args) => {
            let v: Vec<f64> = args.iter().map(|x| eval(x, a)).collect();
            f.call(&v).map(|n| n.c[0]).unwrap_or(0.0)
        }
    }
}

/// A spline: control points by parameter, linear interpolation between them.
#[derive(Debug, Clone)]
pub struct Spline {
    /// `(t, point)` in increasing `t`.
    pub points: Vec<(f64, Num)>,
}

impl Spline {
    /// The point at `t` (clamped to the ends).
    pub fn eval(&self, t: f64) -> Num {
        let p = &self.points;
        if p.is_empty() {
            return Num::vec3(Vec3::ZERO);
        }
        if t <= p[0].0 {
            return p[0].1;
        }
        for w in p.windows(2) {
            if t <= w[1].0 {
                let f = (t - w[0].0) / (w[1].0 - w[0].0).max(1e-300);
                let mut r = w[0].1;
                for i in 0..5 {
                    r.c[i] = w[0].1.c[i] + (w[1].1.c[i] - w[0].1.c[i]) * f;
                }
                return r;
            }
        }
        p[p.len() - 1].1
    }
}

impl Parser {
    /// `function [(params)] { body }` (keyword taken).
    pub(crate) fn parse_function(&mut self, span: Span) -> PResult<Function> {
        let mut params: Vec<Rc<str>> = Vec::new();
        if self.eat("(")? {
            if !self.eat(")")? {
                loop {
                    let (n, _) = self.expect_identifier_name("as a function parameter")?;
                    params.push(n);
                    if self.eat(")")? {
                        break;
                    }
                    self.expect(",", "between function parameters")?;
                }
            }
        } else {
            params = vec!["x".into(), "y".into(), "z".into()];
        }
        self.expect("{", "to open the function body")?;
        let saved = std::mem::take(&mut self.function_params);
        self.function_params = params.clone();
        let body = self.parse_function_contents(span);
        self.function_params = saved;
        Ok(Function {
            params,
            body: body?,
        })
    }

    /// A function body after `{` with the default parameters, for patterns.
    pub(crate) fn parse_function_body(&mut self) -> PResult<Function> {
        let params: Vec<Rc<str>> = vec!["x".into(), "y".into(), "z".into()];
        let saved = std::mem::take(&mut self.function_params);
        self.function_params = params.clone();
        let sp = self.peek_token()?.span;
        let body = self.parse_function_contents(sp);
        self.function_params = saved;
        Ok(Function {
            params,
            body: body?,
        })
    }

    fn parse_function_contents(&mut self, span: Span) -> PResult<FunctionExpr> {
        if self.peek_keyword("pattern")?
            || self.peek_keyword("pigment")?
            || self.peek_keyword("transform")?
            || self.peek_keyword("spline")?
        {
            let t = self.next()?;
            if let TokenKind::Ident(k) = &t.kind {
                let k = k.clone();
                self.skip_braced(&k)?;
                self.warn_once(
                    t.span,
                    format!("function {{ {k} {{ }} }} is parsed but evaluates to 0 for now"),
                );
            }
            self.expect("}", "to close the function")?;
            return Ok(FunctionExpr::Constant(0.0));
        }
        let e = self.fexpr_ternary()?;
        self.expect("}", "to close the function body")?;
        let _ = span;
        Ok(e)
    }

    fn fexpr_ternary(&mut self) -> PResult<FunctionExpr> {
        let c = self.fexpr_binary(0)?;
        if self.eat("?")? {
            let a = self.fexpr_ternary()?;
            self.expect(":", "in `? :`")?;
            let b = self.fexpr_ternary()?;
            return Ok(FunctionExpr::Select(Box::new(c), Box::new(a), Box::new(b)));
        }
        Ok(c)
    }

    fn fexpr_binary(&mut self, level: u8) -> PResult<FunctionExpr> {
        if level > 4 {
            return self.fexpr_unary();
        }
        let mut l = self.fexpr_binary(level + 1)?;
        while let TokenKind::Punct(p) = self.peek_token()?.kind {
            let ok = match level {
                0 => p == "|",
                1 => p == "&",
                2 => matches!(p, "=" | "!=" | "<" | "<=" | ">" | ">="),
                3 => matches!(p, "+" | "-"),
                _ => matches!(p, "*" | "/"),
            };
            if !ok {
                break;
            }
            self.next()?;
            let r = self.fexpr_binary(level + 1)?;
            l = FunctionExpr::Binary(p, Box::new(l), Box::new(r));
        }
        Ok(l)
    }

    fn fexpr_unary(&mut self) -> PResult<FunctionExpr> {
        if self.eat("-")? {
            return Ok(FunctionExpr::Negate(Box::new(self.fexpr_unary()?)));
        }
        if self.eat("+")? {
            return self.fexpr_unary();
        }
        if self.eat("!")? {
            return Ok(FunctionExpr::Not(Box::new(self.fexpr_unary()?)));
        }
        let e = self.fexpr_primary()?;
        // `.x` style members of vector-valued calls: take the value as is.
        while self.peek_is(".")? {
            self.next()?;
            self.next()?;
        }
        Ok(e)
    }

    fn fexpr_args(&mut self) -> PResult<Vec<FunctionExpr>> {
        self.expect("(", "after a function name")?;
        let mut args = Vec::new();
        if self.eat(")")? {
            return Ok(args);
        }
        loop {
            args.push(self.fexpr_ternary()?);
            if self.eat(")")? {
                break;
            }
            self.expect(",", "between function arguments")?;
        }
        Ok(args)
    }

    fn fexpr_primary(&mut self) -> PResult<FunctionExpr> {
        let t = self.next()?;
        match &t.kind {
            TokenKind::Number(v) => Ok(FunctionExpr::Constant(*v)),
            TokenKind::Punct("(") => {
                let e = self.fexpr_ternary()?;
                self.expect(")", "to close `(`")?;
                Ok(e)
            }
            TokenKind::Ident(n) => {
                if let Some(i) = self.function_params.iter().position(|p| p == n) {
                    return Ok(FunctionExpr::Parameter(i));
                }
                match &**n {
                    "u" => return Ok(FunctionExpr::Parameter(0)),
                    "v" => return Ok(FunctionExpr::Parameter(1)),
                    "pi" => return Ok(FunctionExpr::Constant(std::f64::consts::PI)),
                    "tau" => return Ok(FunctionExpr::Constant(std::f64::consts::TAU)),
                    "clock" => return Ok(FunctionExpr::Constant(self.options.clock)),
                    "image_width" => {
                        return Ok(FunctionExpr::Constant(self.options.image_width as f64))
                    }
                    "image_height" => {
                        return Ok(FunctionExpr::Constant(self.options.image_height as f64))
                    }
                    "version" => return Ok(FunctionExpr::Constant(self.version)),
                    "true" | "yes" | "on" => return Ok(FunctionExpr::Constant(1.0)),
                    "false" | "no" | "off" => return Ok(FunctionExpr::Constant(0.0)),
                    _ => {}
                }
                if let Some(&(name, _)) = BUILTINS.iter().find(|(b, _)| b == &&**n) {
                    let args = self.fexpr_args()?;
                    if name == "internal" {
                        self.warn_once(
                            t.span,
                            "functions.inc's internal functions evaluate to 0 for now",
                        );
                    }
                    return Ok(FunctionExpr::Builtin(name, args));
                }
                match self.lookup(n) {
                    Some(Value::Function(f)) => {
                        let args = if self.peek_is("(")? {
                            self.fexpr_args()?
                        } else {
                            Vec::new()
                        };
                        Ok(FunctionExpr::Call(f, args))
                    }
                    Some(Value::Num(v)) => Ok(FunctionExpr::Constant(v.c[0])),
                    Some(other) => Err(self.error_at(
                        t.span,
                        format!("a {} cannot be used in a function", other.kind()),
                    )),
                    None => {
                        let hint = crate::keywords::suggest(n)
                            .map(|s| format!(" (did you mean `{s}`?)"))
                            .unwrap_or_default();
                        Err(self.error_at(
                            t.span,
                            format!("undeclared identifier `{n}` in a function{hint}"),
                        ))
                    }
                }
            }
            _ => Err(self.error_at(
                t.span,
                format!(
                    "expected a function expression, found {}",
                    describe(&t.kind)
                ),
            )),
        }
    }

    /// `spline { [type] t, point, ... }` (keyword taken).
    pub(crate) fn parse_spline(&mut self, span: Span) -> PResult<Spline> {
        self.expect("{", "after spline")?;
        let mut points = Vec::new();
        loop {
            let t = self.peek_token()?.clone();
            match &t.kind {
                TokenKind::Punct("}") => {
                    self.next()?;
                    break;
                }
                TokenKind::Ident(k)
                    if matches!(
                        &**k,
                        "linear_spline" | "quadratic_spline" | "cubic_spline" | "natural_spline"
                    ) =>
                {
                    self.next()?;
                }
                TokenKind::Ident(k) if matches!(self.lookup(k), Some(Value::Spline(_))) => {
                    self.next()?;
                    if let Some(Value::Spline(s)) = self.lookup(k) {
                        points = s.points.clone();
                    }
                }
                _ => {
                    let tt = self.parse_float()?;
                    self.expect(",", "after a spline parameter")?;
                    let p = self.parse_num()?;
                    self.eat(",")?;
                    points.push((tt, p));
                }
            }
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let _ = span;
        Ok(Spline { points })
    }
}
