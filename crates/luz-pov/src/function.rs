//! `function { }` declarations, read into `luz_scene::func::Expr` and compiled to
//! the shared stack machine (`luz_scene::func::Program`) that the renderer runs
//! too; and `spline { }`.
//!
//! A function body uses the expression grammar over its parameters (`x y z`
//! by default), constants, the built-in float functions, other declared
//! functions (inlined), and `internal(N)` (functions.inc's built-ins, which the
//! renderer evaluates). `function { pattern {..} }` is a float function of the
//! pattern's value; `function { pigment {..} }`, `function { transform {..} }`
//! and `function { spline {..} }` are vector functions read through a member
//! (`.x`, `.red`, `.gray` ...).

use std::rc::Rc;
use std::sync::Arc;

use luz_math::Vec3;
use luz_scene::func::{self, Binary, Def, Expr, Member, Program, Source, Unary, INTERNAL};
use luz_scene::Pigment;

use crate::lexer::TokenKind;
use crate::parser::{describe, PResult, Parser};
use crate::source::Span;
use crate::value::{Num, Value};

/// A declared function.
#[derive(Debug)]
pub enum Function {
    /// A float function: parameter names, body and its program.
    Float {
        /// Parameter names.
        params: Vec<Rc<str>>,
        /// The body (inlined where another function calls this one).
        def: Arc<Def>,
        /// The compiled body.
        program: Arc<Program>,
    },
    /// A vector function (pigment, transform, spline): five values a member reads.
    Vector(Source),
}

/// Built-ins that are not one of `func`'s one- and two-argument operations
/// (`fexpr_builtin` checks each one's arguments).
const OTHER_BUILTINS: &[&str] = &["select", "internal", "prod", "sum"];

impl Function {
    /// The float program (for patterns and isosurfaces), if a float function.
    pub fn program(&self) -> Option<&Arc<Program>> {
        match self {
            Function::Float { program, .. } => Some(program),
            Function::Vector(_) => None,
        }
    }

    /// Call with arguments (missing ones are 0), evaluating what needs the
    /// renderer through `host`.
    pub fn call(&self, args: &[f64], host: &dyn func::Host) -> Num {
        match self {
            Function::Float { program, .. } => Num::float(program.eval(args, host)),
            Function::Vector(s) => {
                let v = func::source_value(s, args, host);
                match s {
                    Source::Pigment(_) => Num {
                        c: v,
                        dim: 5,
                        color: true,
                    },
                    _ => Num::vec3(Vec3::new(v[0], v[1], v[2])),
                }
            }
        }
    }
}

/// A spline: control points by parameter and how they are interpolated
/// ([`func::SplineKind`]).
#[derive(Debug, Clone)]
pub struct Spline {
    /// `(t, point)` in increasing `t`.
    pub points: Vec<(f64, Num)>,
    /// The same points as the interpolating curve (its kind, and what it
    /// precomputes), built once: what `S(t)` and spline functions evaluate.
    curve: Arc<func::Spline>,
}

impl Spline {
    /// The spline of `kind` through `points` (in increasing `t`).
    pub fn new(points: Vec<(f64, Num)>, kind: func::SplineKind) -> Spline {
        let curve = Arc::new(func::Spline::new(
            kind,
            points.iter().map(|(t, v)| (*t, v.c)).collect(),
        ));
        Spline { points, curve }
    }

    /// `linear_spline`, `quadratic_spline`, `cubic_spline` or `natural_spline`.
    pub fn kind(&self) -> func::SplineKind {
        self.curve.kind
    }

    /// The point at `t` (the first point's kind of value).
    pub fn eval(&self, t: f64) -> Num {
        let Some(first) = self.points.first() else {
            return Num::vec3(Vec3::ZERO);
        };
        Num {
            c: self.curve.eval(t),
            ..first.1
        }
    }

    /// The spline as a function's source.
    pub fn to_source(&self) -> Arc<func::Spline> {
        self.curve.clone()
    }
}

impl Parser {
    /// `function [(params)] { body }` (keyword taken).
    pub(crate) fn parse_function(&mut self, span: Span) -> PResult<Function> {
        let mut params: Option<Vec<Rc<str>>> = None;
        if self.eat("(")? {
            let mut names = Vec::new();
            if !self.eat(")")? {
                loop {
                    let (n, _) = self.expect_identifier_name("as a function parameter")?;
                    names.push(n);
                    if self.eat(")")? {
                        break;
                    }
                    self.expect(",", "between function parameters")?;
                }
            }
            params = Some(names);
        }
        self.expect("{", "to open the function body")?;
        self.parse_function_after_brace(span, params)
    }

    /// A function body after `{` with the default parameters, for patterns
    /// (`pigment { function { x*y } }`).
    pub(crate) fn parse_function_body(&mut self) -> PResult<Function> {
        let sp = self.peek_token()?.span;
        self.parse_function_after_brace(sp, None)
    }

    fn parse_function_after_brace(
        &mut self,
        span: Span,
        params: Option<Vec<Rc<str>>>,
    ) -> PResult<Function> {
        if let Some(f) = self.parse_vector_function()? {
            return Ok(f);
        }
        let explicit = params.is_some();
        let params = params.unwrap_or_else(|| vec!["x".into(), "y".into(), "z".into()]);
        let saved = std::mem::replace(&mut self.function_params, params.clone());
        let saved_loops = std::mem::take(&mut self.function_loop_vars);
        let body = self.fexpr_ternary().and_then(|e| {
            self.expect("}", "to close the function body")?;
            Ok(e)
        });
        self.function_params = saved;
        self.function_loop_vars = saved_loops;
        let mut body = body?;
        let mut params = params;
        // `function { internal(N) }` takes the internal function's own
        // parameters after x, y and z, as functions.inc declares them.
        if let (false, Expr::Internal(id, _)) = (explicit, &body) {
            let id = *id;
            let n = 3 + INTERNAL[id as usize].1;
            params = (0..n)
                .map(|i| match i {
                    0 => "x".into(),
                    1 => "y".into(),
                    2 => "z".into(),
                    _ => format!("P{}", i - 3).into(),
                })
                .collect();
            body = Expr::Internal(id, (0..n).map(Expr::Param).collect());
        }
        let def = Arc::new(Def {
            params: params.len(),
            body,
        });
        let program = func::compile(&def).map_err(|m| self.error_at(span, m))?;
        Ok(Function::Float {
            params,
            def,
            program: Arc::new(program),
        })
    }

    /// `pattern { }`, `pigment { }`, `transform { }` or `spline { }` as a
    /// function's whole body, up to and including the function's `}`.
    fn parse_vector_function(&mut self) -> PResult<Option<Function>> {
        let t = self.peek_token()?.clone();
        let TokenKind::Ident(k) = &t.kind else {
            return Ok(None);
        };
        let k = k.clone();
        if !matches!(&*k, "pattern" | "pigment" | "transform" | "spline") {
            return Ok(None);
        }
        self.next()?;
        let f = match &*k {
            "pattern" => {
                self.expect("{", "after pattern")?;
                let mut pig = self.parse_pattern_block(t.span)?;
                // The scene's noise generator, when already given (the walk
                // over the scene's textures does not reach into functions).
                if let Some(g) = self.noise_generator {
                    crate::textures::resolve_pigment_noise(&mut pig, g);
                }
                if let Pigment::Pattern(pp) = &pig {
                    if pp.pattern.needs_hit() {
                        // As in POV-Ray: a function has no surface to read.
                        return Err(self.error_at(
                            t.span,
                            "`slope` and `aoi` need a surface: they cannot be used in a pattern function",
                        ));
                    }
                }
                let pattern = match pig {
                    Pigment::Pattern(pp) => pp,
                    Pigment::Solid(_) => Arc::new(luz_scene::PatternPigment::new(
                        luz_scene::Pattern::Unsupported("pattern".into()),
                        luz_scene::Blend::ColorMap(Vec::new()),
                    )),
                };
                let def = Arc::new(Def {
                    params: 3,
                    body: Expr::Pattern(pattern, (0..3).map(Expr::Param).collect()),
                });
                let program = func::compile(&def).map_err(|m| self.error_at(t.span, m))?;
                Function::Float {
                    params: vec!["x".into(), "y".into(), "z".into()],
                    def,
                    program: Arc::new(program),
                }
            }
            "pigment" => {
                let mut pig = self.parse_pigment_block(t.span)?;
                if let Some(g) = self.noise_generator {
                    crate::textures::resolve_pigment_noise(&mut pig, g);
                }
                Function::Vector(Source::Pigment(pig))
            }
            "transform" => Function::Vector(Source::Transform(Box::new(
                self.parse_transform_value(t.span)?,
            ))),
            _ => {
                let sp = if self.peek_is("{")? {
                    self.parse_spline(t.span)?
                } else {
                    let n = self.next()?;
                    match &n.kind {
                        TokenKind::Ident(name) => match self.lookup(name) {
                            Some(Value::Spline(s)) => (*s).clone(),
                            _ => {
                                return Err(self.error_at(
                                    n.span,
                                    "expected `{` or a spline identifier after `spline`",
                                ))
                            }
                        },
                        _ => {
                            return Err(self.error_at(
                                n.span,
                                "expected `{` or a spline identifier after `spline`",
                            ))
                        }
                    }
                };
                Function::Vector(Source::Spline(sp.to_source()))
            }
        };
        self.expect("}", "to close the function")?;
        Ok(Some(f))
    }

    fn fexpr_ternary(&mut self) -> PResult<Expr> {
        // Nested through the parser's depth limit (a bracket or a unary
        // operator may nest without end).
        self.nested(|p| p.fexpr_ternary_inner())
    }

    fn fexpr_ternary_inner(&mut self) -> PResult<Expr> {
        let c = self.fexpr_binary(0)?;
        if self.eat("?")? {
            let a = self.fexpr_ternary()?;
            self.expect(":", "in `? :`")?;
            let b = self.fexpr_ternary()?;
            return Ok(Expr::Select(Box::new(c), Box::new(a), Box::new(b)));
        }
        Ok(c)
    }

    fn fexpr_binary(&mut self, level: u8) -> PResult<Expr> {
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
            let op = Binary::named(p).expect("the operators above are binary operations");
            l = Expr::Binary(op, Box::new(l), Box::new(r));
        }
        Ok(l)
    }

    fn fexpr_unary(&mut self) -> PResult<Expr> {
        self.nested(|p| {
            if p.eat("-")? {
                return Ok(Expr::Unary(Unary::Neg, Box::new(p.fexpr_unary()?)));
            }
            if p.eat("+")? {
                return p.fexpr_unary();
            }
            if p.eat("!")? {
                return Ok(Expr::Unary(Unary::Not, Box::new(p.fexpr_unary()?)));
            }
            p.fexpr_primary()
        })
    }

    fn fexpr_args(&mut self) -> PResult<Vec<Expr>> {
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

    /// `.member` after a vector function's call (`.x` when none is given).
    fn fexpr_member(&mut self) -> PResult<Member> {
        if !self.peek_is(".")? {
            return Ok(Member::Component(0));
        }
        self.next()?;
        let t = self.next()?;
        if let TokenKind::Ident(n) = &t.kind {
            if let Some(m) = Member::named(n) {
                return Ok(m);
            }
        }
        Err(self.error_at(
            t.span,
            format!(
                "expected a member (x, y, z, t, u, v, red, green, blue, filter, transmit, gray), found {}",
                describe(&t.kind)
            ),
        ))
    }

    /// `sum(i, from, to, body)` / `prod(...)` (name taken): `i` a new
    /// variable that `body` sees, as POV-Ray 3.7 reads them.
    fn fexpr_seq(&mut self, name: &str, span: Span) -> PResult<Expr> {
        self.expect("(", "after a function name")?;
        let t = self.next()?;
        let var = match &t.kind {
            TokenKind::Ident(v) => v.clone(),
            other => {
                return Err(self.error_at(
                    t.span,
                    format!(
                        "`{name}` takes a new variable's name first (`{name}(i, 1, 10, i*x)`), found {}",
                        describe(other)
                    ),
                ))
            }
        };
        self.expect(",", "after the variable of `sum` or `prod`")?;
        let from = self.fexpr_ternary()?;
        self.expect(",", "between function arguments")?;
        let to = self.fexpr_ternary()?;
        if !self.eat(",")? {
            return Err(self.error_at(
                span,
                format!("`{name}` takes 4 arguments: a variable, its first and last values, and what to {}", if name == "sum" { "add" } else { "multiply" }),
            ));
        }
        self.function_loop_vars.push(var);
        let body = self.fexpr_ternary();
        self.function_loop_vars.pop();
        let body = body?;
        if !self.eat(")")? {
            return Err(self.error_at(span, format!("`{name}` takes 4 arguments, not more")));
        }
        Ok(Expr::Seq {
            product: name == "prod",
            from: Box::new(from),
            to: Box::new(to),
            body: Box::new(body),
        })
    }

    /// A built-in's call: `name` taken, its arguments next.
    fn fexpr_builtin(&mut self, name: &str, span: Span) -> PResult<Expr> {
        if matches!(name, "sum" | "prod") {
            return self.fexpr_seq(name, span);
        }
        let args = self.fexpr_args()?;
        let count = |p: &mut Parser, lo: usize, hi: usize| -> PResult<()> {
            if args.len() < lo || args.len() > hi {
                let want = if lo == hi {
                    format!("{lo}")
                } else if hi == usize::MAX {
                    format!("at least {lo}")
                } else {
                    format!("{lo} or {hi}")
                };
                return Err(p.error_at(
                    span,
                    format!("`{name}` takes {want} arguments, not {}", args.len()),
                ));
            }
            Ok(())
        };
        if let Some(u) = Unary::named(name) {
            count(self, 1, 1)?;
            return Ok(Expr::Unary(u, Box::new(args.into_iter().next().unwrap())));
        }
        let fold = |b: Binary, args: Vec<Expr>| {
            let mut it = args.into_iter();
            let first = it.next().unwrap();
            it.fold(first, |l, r| Expr::Binary(b, Box::new(l), Box::new(r)))
        };
        match name {
            "min" | "max" => {
                count(self, 1, usize::MAX)?;
                let b = if name == "min" {
                    Binary::Min
                } else {
                    Binary::Max
                };
                Ok(fold(b, args))
            }
            "select" => {
                count(self, 3, 4)?;
                let mut a = args.into_iter();
                let c = a.next().unwrap();
                let neg = Expr::Binary(Binary::Lt, Box::new(c.clone()), Box::new(Expr::Const(0.0)));
                let b = a.next().unwrap();
                let z = a.next().unwrap();
                Ok(match a.next() {
                    None => Expr::Select(Box::new(neg), Box::new(b), Box::new(z)),
                    Some(p) => {
                        let zero =
                            Expr::Binary(Binary::Eq, Box::new(c), Box::new(Expr::Const(0.0)));
                        Expr::Select(
                            Box::new(neg),
                            Box::new(b),
                            Box::new(Expr::Select(Box::new(zero), Box::new(z), Box::new(p))),
                        )
                    }
                })
            }
            "internal" => {
                count(self, 1, 1)?;
                match args[0] {
                    Expr::Const(n) if n >= 0.0 && (n as usize) < INTERNAL.len() && n.fract() == 0.0 => {
                        Ok(Expr::Internal(n as u16, Vec::new()))
                    }
                    _ => Err(self.error_at(
                        span,
                        format!(
                            "internal() takes the number of one of POV-Ray's internal functions (0 to {})",
                            INTERNAL.len() - 1
                        ),
                    )),
                }
            }
            _ => {
                let b = Binary::named(name).expect("every other built-in takes two arguments");
                count(self, 2, 2)?;
                Ok(fold(b, args))
            }
        }
    }

    fn fexpr_primary(&mut self) -> PResult<Expr> {
        let t = self.next()?;
        match &t.kind {
            TokenKind::Number(v) => Ok(Expr::Const(*v)),
            TokenKind::Punct("(") => {
                let e = self.fexpr_ternary()?;
                self.expect(")", "to close `(`")?;
                Ok(e)
            }
            TokenKind::Ident(n) => {
                // POV-Ray's order: x, y, z (u, v) are the parameters, then
                // the innermost sum's or prod's variable of the name, then the
                // other parameters.
                let param = self.function_params.iter().position(|p| p == n);
                if let (Some(i), "x" | "y" | "z") = (param, &**n) {
                    return Ok(Expr::Param(i));
                }
                if let Some(d) = self.function_loop_vars.iter().rposition(|v| v == n) {
                    if !matches!(&**n, "u" | "v") || self.function_params.len() < 2 {
                        return Ok(Expr::LoopVar(d));
                    }
                }
                if let Some(i) = param {
                    return Ok(Expr::Param(i));
                }
                match &**n {
                    // `u` and `v` are the first two of the default x, y, z.
                    "u" | "v"
                        if self.function_params.len() >= 2 && &*self.function_params[0] == "x" =>
                    {
                        return Ok(Expr::Param(usize::from(&**n == "v")))
                    }
                    "pi" => return Ok(Expr::Const(std::f64::consts::PI)),
                    "tau" => return Ok(Expr::Const(std::f64::consts::TAU)),
                    "clock" => return Ok(Expr::Const(self.options.clock)),
                    "image_width" => return Ok(Expr::Const(self.options.image_width as f64)),
                    "image_height" => return Ok(Expr::Const(self.options.image_height as f64)),
                    "version" => return Ok(Expr::Const(self.version)),
                    "true" | "yes" | "on" => return Ok(Expr::Const(1.0)),
                    "false" | "no" | "off" => return Ok(Expr::Const(0.0)),
                    _ => {}
                }
                let builtin = Unary::named(n).is_some()
                    || Binary::named(n).is_some()
                    || OTHER_BUILTINS.contains(&&**n);
                if builtin && self.peek_is("(")? {
                    return self.fexpr_builtin(n, t.span);
                }
                match self.lookup(n) {
                    Some(Value::Function(f)) => {
                        if !self.peek_is("(")? {
                            return Err(self.error_at(
                                t.span,
                                format!("a function is called with its arguments in parentheses: `{n}(x, y, z)`"),
                            ));
                        }
                        let args = self.fexpr_args()?;
                        match &*f {
                            Function::Float { def, .. } => Ok(Expr::Call(def.clone(), args)),
                            Function::Vector(s) => {
                                let m = self.fexpr_member()?;
                                Ok(Expr::Vector(s.clone(), m, args))
                            }
                        }
                    }
                    Some(Value::Num(v)) => Ok(Expr::Const(v.c[0])),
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
        let mut kind = func::SplineKind::Linear;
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
                    kind = match &**k {
                        "quadratic_spline" => func::SplineKind::Quadratic,
                        "cubic_spline" => func::SplineKind::Cubic,
                        "natural_spline" => func::SplineKind::Natural,
                        _ => func::SplineKind::Linear,
                    };
                    self.next()?;
                }
                TokenKind::Ident(k) if matches!(self.lookup(k), Some(Value::Spline(_))) => {
                    self.next()?;
                    if let Some(Value::Spline(s)) = self.lookup(k) {
                        points = s.points.clone();
                        kind = s.kind();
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
        Ok(Spline::new(points, kind))
    }
}
