//! Expressions: floats, vectors (2 to 5 components, with promotion), colours
//! (`rgb rgbf rgbt rgbft srgb...`, `red green blue filter transmit`), strings,
//! every operator (`?: | & = != < <= > >= + - * / !` and `.x .red` members),
//! POV-Ray's built-in float, vector and string functions, the predefined
//! identifiers, array elements and calls of user functions.

use std::rc::Rc;

use luz_math::{Transform, Vec3};
use luz_scene::Color;

use crate::lexer::TokenKind;
use crate::parser::{describe, PResult, Parser, MAX_ARRAY_ELEMENTS};

/// Longest string `concat` makes (a string doubled in a loop stops here).
const MAX_STRING_BYTES: usize = 16 << 20;
use crate::source::Span;
use crate::value::{ArrayValue, Num, Value};

/// Row-major offset of an index list in an array, or `None` when out of range.
pub(crate) fn array_offset(a: &ArrayValue, idx: &[f64]) -> Option<usize> {
    if idx.len() != a.dims.len() {
        return None;
    }
    let mut off = 0usize;
    for (&i, &d) in idx.iter().zip(&a.dims) {
        if i < 0.0 || i.is_nan() {
            return None;
        }
        let i = i as usize;
        if i >= d {
            return None;
        }
        off = off * d + i;
    }
    Some(off)
}

/// sRGB to linear, per component.
pub(crate) fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn bin(a: Num, b: Num, f: impl Fn(f64, f64) -> f64) -> Num {
    let dim = a.dim.max(b.dim);
    let a2 = a.promote(dim);
    let b2 = b.promote(dim);
    let mut r = Num {
        c: [0.0; 5],
        dim,
        color: a.color || b.color,
    };
    if r.color && dim < 5 {
        // A colour meets a shorter vector: work in five components.
        r.dim = 5;
    }
    let (a2, b2) = (a2.promote(r.dim), b2.promote(r.dim));
    for i in 0..r.dim as usize {
        r.c[i] = f(a2.c[i], b2.c[i]);
    }
    r
}

/// How many objects `trace()` and `inside()` keep ready at once.
const PREPARED_OBJECTS: usize = 8;

impl Parser {
    /// `o` made ready for `trace()` and `inside()` by the renderer's geometry
    /// (none without it), built on the first question about it and kept for
    /// the next ones (the few objects asked about last).
    fn prepared_geometry(
        &mut self,
        o: &Rc<crate::objects::PovObject>,
    ) -> Option<Rc<dyn luz_scene::PreparedGeometry>> {
        let g = self.options.geometry.as_ref()?;
        if let Some(i) = self.prepared.iter().position(|(k, _)| Rc::ptr_eq(k, o)) {
            let entry = self.prepared.remove(i);
            let ready = entry.1.clone();
            self.prepared.push(entry);
            return Some(ready);
        }
        let ready: Rc<dyn luz_scene::PreparedGeometry> = Rc::from(g.prepare(&o.object));
        if self.prepared.len() == PREPARED_OBJECTS {
            self.prepared.remove(0);
        }
        self.prepared.push((o.clone(), ready.clone()));
        Some(ready)
    }

    /// A float expression with the whole grammar (comparisons, logic, `?:`),
    /// where a directive's parentheses or brackets enclose it (`#if (a < b)`,
    /// `#switch`, `#for`, array indices), as POV-Ray's Parse_Express.
    pub(crate) fn parse_float_full(&mut self) -> PResult<f64> {
        let span = self.peek_token()?.span;
        match self.parse_expression()? {
            Value::Num(n) if n.dim == 1 => Ok(n.c[0]),
            Value::Num(_) => Err(self.error_at(span, "expected a float, found a vector")),
            other => {
                Err(self.error_at(span, format!("expected a float, found a {}", other.kind())))
            }
        }
    }

    /// A float expression.
    pub(crate) fn parse_float(&mut self) -> PResult<f64> {
        let span = self.peek_token()?.span;
        // As POV-Ray's Parse_Float: sums and products, no comparison, logic
        // or `?:` outside parentheses, so that `4 <-1, 0>` is a float and a
        // vector (a prism's count and its first point).
        let v = self.nested(|p| p.parse_binary(3, false))?;
        match v {
            Value::Num(n) if n.dim == 1 => Ok(n.c[0]),
            Value::Num(n) => {
                // POV-Ray takes the first component of a vector used as a float.
                let _ = n;
                Err(self.error_at(span, "expected a float, found a vector"))
            }
            other => {
                Err(self.error_at(span, format!("expected a float, found a {}", other.kind())))
            }
        }
    }

    /// The components of a `<...>` vector whose `<` was just taken, through
    /// its `>`: floats, with commas (or none, as POV-Ray allows).
    pub(crate) fn vector_components(&mut self) -> PResult<Vec<f64>> {
        let mut comps = Vec::new();
        loop {
            let sp = self.peek_token()?.span;
            let c = self.parse_ternary(true)?;
            match c {
                Value::Num(n) if n.dim == 1 => comps.push(n.c[0]),
                other => {
                    return Err(self.error_at(
                        sp,
                        format!(
                            "a vector component must be a float, found a {}",
                            other.kind()
                        ),
                    ))
                }
            }
            if self.eat(">")? {
                break;
            }
            // A trailing comma before `>` is accepted, as POV-Ray does.
            if self.eat(",")? {
                if self.eat(">")? {
                    break;
                }
                continue;
            }
            // Commas between components may be left out, as POV-Ray allows (`< -1 0 0 >`).
            if !self.eat(",")? && !self.starts_expression()? {
                self.expect(",", "between vector components (or `>` to close)")?;
            }
        }
        Ok(comps)
    }

    /// A vector expression promoted to 3 components.
    pub(crate) fn parse_vector(&mut self) -> PResult<Vec3> {
        Ok(self.parse_num()?.to_vec3())
    }

    /// A numeric expression (float, vector or colour).
    pub(crate) fn parse_num(&mut self) -> PResult<Num> {
        let span = self.peek_token()?.span;
        match self.parse_expression()? {
            Value::Num(n) => Ok(n),
            other => Err(self.error_at(
                span,
                format!("expected a number or vector, found a {}", other.kind()),
            )),
        }
    }

    /// A 2-D vector (`<u, v>`; a float fills both).
    pub(crate) fn parse_uv(&mut self) -> PResult<(f64, f64)> {
        let n = self.parse_num()?;
        let n = n.promote(2);
        Ok((n.c[0], n.c[1]))
    }

    /// A string expression.
    pub(crate) fn parse_string(&mut self) -> PResult<Rc<str>> {
        let span = self.peek_token()?.span;
        match self.parse_expression()? {
            Value::Str(s) => Ok(s),
            other => {
                Err(self.error_at(span, format!("expected a string, found a {}", other.kind())))
            }
        }
    }

    /// A colour: `color`/`colour` keyword optional, then rgb-family keywords,
    /// component keywords, or a colour/vector/float expression.
    pub(crate) fn parse_color(&mut self) -> PResult<Color> {
        let _ = self.eat_keyword("color")? || self.eat_keyword("colour")?;
        let mut c = Color::BLACK;
        let mut any = false;
        loop {
            let t = self.peek_token()?.clone();
            let TokenKind::Ident(k) = &t.kind else {
                if !any {
                    c = self.parse_num()?.to_color();
                    any = true;
                    continue;
                }
                break;
            };
            match &**k {
                "red" | "green" | "blue" | "filter" | "transmit" | "gray" | "grey" => {
                    self.next()?;
                    let v = self.parse_float()?;
                    match &**k {
                        "red" => c.rgb.x = v,
                        "green" => c.rgb.y = v,
                        "blue" => c.rgb.z = v,
                        "filter" => c.filter = v,
                        "transmit" => c.transmit = v,
                        _ => c.rgb = Vec3::splat(v),
                    }
                    any = true;
                }
                _ if !any => {
                    if !is_color_keyword(k) && !self.starts_expression()? {
                        return Err(self.error_at(
                            t.span,
                            format!("expected a colour, found {}", describe(&t.kind)),
                        ));
                    }
                    c = self.parse_num()?.to_color();
                    any = true;
                }
                _ => break,
            }
        }
        Ok(c)
    }

    /// True when the next token can start a numeric or string expression.
    pub(crate) fn starts_expression(&mut self) -> PResult<bool> {
        let t = self.peek_token()?.clone();
        Ok(match &t.kind {
            TokenKind::Number(_) | TokenKind::Str(_) => true,
            TokenKind::Punct(p) => matches!(*p, "<" | "(" | "-" | "+" | "!"),
            TokenKind::Ident(n) => {
                if let Some(v) = self.lookup(n) {
                    matches!(
                        v,
                        Value::Num(_)
                            | Value::Str(_)
                            | Value::Function(_)
                            | Value::Spline(_)
                            | Value::Array(_)
                    )
                } else {
                    is_color_keyword(n) || is_builtin_value(n)
                }
            }
            _ => false,
        })
    }

    /// A full expression: `cond ? a : b` and below.
    pub(crate) fn parse_expression(&mut self) -> PResult<Value> {
        self.parse_ternary(false)
    }

    fn parse_ternary(&mut self, no_gt: bool) -> PResult<Value> {
        self.nested(|p| p.parse_ternary_inner(no_gt))
    }

    fn parse_ternary_inner(&mut self, no_gt: bool) -> PResult<Value> {
        let span = self.peek_token()?.span;
        let c = self.parse_binary(0, no_gt)?;
        if matches!(c, Value::Num(_)) && self.peek_raw_is("?")? {
            self.next()?;
            let cond = self.value_truth(&c, span)?;
            let a = self.parse_ternary(no_gt)?;
            self.expect(":", "in `? :`")?;
            let b = self.parse_ternary(no_gt)?;
            return Ok(if cond { a } else { b });
        }
        Ok(c)
    }

    fn value_truth(&self, v: &Value, span: Span) -> PResult<bool> {
        match v {
            Value::Num(n) => Ok(n.c[0] != 0.0),
            other => Err(self.error_at(
                span,
                format!("expected a float condition, found a {}", other.kind()),
            )),
        }
    }

    fn binary_op(&mut self, level: u8, no_gt: bool) -> PResult<Option<&'static str>> {
        let t = self.peek()?;
        let TokenKind::Punct(p) = t.kind else {
            return Ok(None);
        };
        let ok = match level {
            0 => p == "|",
            1 => p == "&",
            2 => matches!(p, "=" | "!=" | "<" | "<=" | ">=") || (p == ">" && !no_gt),
            3 => matches!(p, "+" | "-"),
            _ => matches!(p, "*" | "/"),
        };
        Ok(ok.then_some(p))
    }

    fn parse_binary(&mut self, level: u8, no_gt: bool) -> PResult<Value> {
        if level > 4 {
            return self.parse_unary();
        }
        let mut lhs = self.parse_binary(level + 1, no_gt)?;
        loop {
            // Strings take no operators but `=` and `!=`: do not look further (the next
            // token may be a statement of its own). A vector followed by `<` is the start
            // of the next vector (`box { <a> <b> }`), not a comparison.
            let vector = matches!(&lhs, Value::Num(n) if n.dim > 1);
            let Some(op) = (match &lhs {
                Value::Num(_) => self.binary_op(level, no_gt || vector)?,
                Value::Str(_) if level == 2 => match self.next_raw_punct() {
                    Some(p @ ("=" | "!=")) => Some(p),
                    _ => None,
                },
                _ => None,
            }) else {
                break;
            };
            if vector && level == 2 && matches!(op, "<" | "<=") {
                break;
            }
            let op_span = self.next()?.span;
            let rhs = self.parse_binary(level + 1, no_gt)?;
            lhs = self.apply_binary(op, lhs, rhs, op_span)?;
        }
        Ok(lhs)
    }

    fn apply_binary(&mut self, op: &str, a: Value, b: Value, span: Span) -> PResult<Value> {
        let (a, b) = match (a, b) {
            (Value::Num(a), Value::Num(b)) => (a, b),
            (Value::Str(x), Value::Str(y)) if matches!(op, "=" | "!=") => {
                let eq = x == y;
                return Ok(Value::Num(Num::float(if eq == (op == "=") {
                    1.0
                } else {
                    0.0
                })));
            }
            (Value::Str(_), Value::Str(_)) => {
                return Err(self.error_at(
                    span,
                    "strings cannot be combined by operators: use concat() or strcmp()",
                ))
            }
            (a, b) => {
                return Err(self.error_at(
                    span,
                    format!(
                        "operator `{op}` cannot combine a {} and a {}",
                        a.kind(),
                        b.kind()
                    ),
                ))
            }
        };
        let cmp = |r: bool| Num::float(if r { 1.0 } else { 0.0 });
        let r = match op {
            "+" => bin(a, b, |x, y| x + y),
            "-" => bin(a, b, |x, y| x - y),
            "*" => bin(a, b, |x, y| x * y),
            "/" => {
                let bb = b.promote(a.dim.max(b.dim));
                if (0..bb.dim as usize).any(|i| bb.c[i] == 0.0) {
                    return Err(self.error_at(span, "division by zero"));
                }
                bin(a, b, |x, y| x / y)
            }
            "&" => cmp(a.c[0] != 0.0 && b.c[0] != 0.0),
            "|" => cmp(a.c[0] != 0.0 || b.c[0] != 0.0),
            _ => {
                if a.dim != 1 || b.dim != 1 {
                    return Err(self.error_at(span, format!("`{op}` compares floats, not vectors")));
                }
                let (x, y) = (a.c[0], b.c[0]);
                match op {
                    "=" => cmp(x == y),
                    "!=" => cmp(x != y),
                    "<" => cmp(x < y),
                    "<=" => cmp(x <= y),
                    ">" => cmp(x > y),
                    _ => cmp(x >= y),
                }
            }
        };
        Ok(Value::Num(r))
    }

    fn parse_unary(&mut self) -> PResult<Value> {
        let t = self.peek_token()?.clone();
        match t.kind {
            TokenKind::Punct("-") => {
                self.next()?;
                let v = self.parse_unary()?;
                match v {
                    Value::Num(n) => Ok(Value::Num(bin(Num::float(0.0), n, |_, y| -y))),
                    other => {
                        Err(self.error_at(t.span, format!("cannot negate a {}", other.kind())))
                    }
                }
            }
            TokenKind::Punct("+") => {
                self.next()?;
                self.parse_unary()
            }
            TokenKind::Punct("!") => {
                self.next()?;
                let v = self.parse_unary()?;
                let truth = self.value_truth(&v, t.span)?;
                Ok(Value::Num(Num::float(if truth { 0.0 } else { 1.0 })))
            }
            _ => {
                let v = self.parse_primary()?;
                self.parse_members(v)
            }
        }
    }

    /// `.x .y .z .t .u .v .red .green .blue .filter .transmit .gray .hf`.
    fn parse_members(&mut self, mut v: Value) -> PResult<Value> {
        while matches!(v, Value::Num(_)) && self.peek_raw_is(".")? {
            let dot = self.next()?.span;
            let t = self.next()?;
            let TokenKind::Ident(m) = &t.kind else {
                return Err(self.error_at(t.span, "expected a member name after `.`"));
            };
            let Value::Num(n) = v else {
                return Err(self.error_at(dot, format!("a {} has no members", v.kind())));
            };
            let i = match &**m {
                "x" | "u" | "red" => 0,
                "y" | "v" | "green" => 1,
                "z" | "blue" => 2,
                "t" | "filter" => 3,
                "transmit" => 4,
                "gray" | "grey" => {
                    v = Value::Num(Num::float(n.c[0] * 0.297 + n.c[1] * 0.589 + n.c[2] * 0.114));
                    continue;
                }
                "hf" => {
                    v = Value::Num(Num::float(n.c[0] + n.c[1] / 255.0));
                    continue;
                }
                other => return Err(self.error_at(t.span, format!("unknown member `.{other}`"))),
            };
            let dim = if n.color { 5 } else { n.dim };
            if n.dim == 1 {
                v = Value::Num(Num::float(n.c[0]));
            } else if i >= dim as usize {
                return Err(self.error_at(
                    t.span,
                    format!("`.{m}` is beyond the vector's {} components", n.dim),
                ));
            } else {
                v = Value::Num(Num::float(n.c[i]));
            }
        }
        Ok(v)
    }

    fn parse_primary(&mut self) -> PResult<Value> {
        let t = self.next()?;
        match &t.kind {
            TokenKind::Number(v) => {
                if v.is_infinite() {
                    // POV-Ray takes it silently; the image then goes black or white.
                    self.warn_scene(
                        t.span,
                        "this number is beyond the range of a double (about 1.8e308): it is taken as infinity",
                    );
                }
                Ok(Value::Num(Num::float(*v)))
            }
            TokenKind::Str(s) => Ok(Value::Str(s.clone())),
            TokenKind::Punct("(") => {
                let v = self.parse_ternary(false)?;
                self.expect(")", "to close `(`")?;
                Ok(v)
            }
            TokenKind::Punct("<") => {
                let comps = self.vector_components()?;
                if comps.len() < 2 || comps.len() > 5 {
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "a vector has 2 to 5 components, this one has {}",
                            comps.len()
                        ),
                    ));
                }
                let mut n = Num {
                    c: [0.0; 5],
                    dim: comps.len() as u8,
                    color: false,
                };
                n.c[..comps.len()].copy_from_slice(&comps);
                Ok(Value::Num(n))
            }
            TokenKind::Ident(name) => self.parse_identifier_primary(name.clone(), t.span),
            _ => Err(self.error_at(
                t.span,
                format!("expected an expression, found {}", describe(&t.kind)),
            )),
        }
    }

    fn parse_identifier_primary(&mut self, name: Rc<str>, span: Span) -> PResult<Value> {
        if let Some(v) = self.lookup(&name) {
            return match v {
                Value::Array(a) => {
                    if !self.peek_raw_is("[")? {
                        return Ok(Value::Array(a));
                    }
                    let mut idx = Vec::new();
                    while idx.len() < a.dims.len() && self.eat("[")? {
                        idx.push(self.parse_float()?);
                        self.expect("]", "after an array index")?;
                    }
                    let Some(off) = array_offset(&a, &idx) else {
                        return Err(self.error_at(
                            span,
                            format!(
                                "array index {idx:?} out of range for {name} of size {:?}",
                                a.dims
                            ),
                        ));
                    };
                    match &a.items[off] {
                        Some(v) => Ok(v.clone()),
                        None => Err(self.error_at(
                            span,
                            format!("element {name}{idx:?} was never initialised"),
                        )),
                    }
                }
                Value::Function(f) => {
                    if !self.peek_raw_is("(")? {
                        return Ok(Value::Function(f));
                    }
                    self.next()?;
                    let mut args = Vec::new();
                    if !self.eat(")")? {
                        loop {
                            args.push(self.parse_float()?);
                            if self.eat(")")? {
                                break;
                            }
                            self.expect(",", "between function arguments")?;
                        }
                    }
                    let r = match &self.options.functions {
                        Some(h) => f.call(&args, &**h),
                        None => f.call(&args, &luz_scene::func::NoHost),
                    };
                    Ok(Value::Num(r))
                }
                Value::Spline(s) => {
                    if !self.peek_raw_is("(")? {
                        return Ok(Value::Spline(s));
                    }
                    self.next()?;
                    let t = self.parse_float()?;
                    if self.eat(",")? {
                        self.next()?; // spline type override
                    }
                    self.expect(")", "to close the spline call")?;
                    Ok(Value::Num(s.eval(t)))
                }
                other => Ok(other),
            };
        }
        self.parse_builtin(&name, span)
    }

    fn args(&mut self, n: usize, what: &str) -> PResult<Vec<Value>> {
        self.expect("(", &format!("after {what}"))?;
        let mut out = Vec::new();
        if n == 0 {
            self.expect(")", &format!("to close {what}()"))?;
            return Ok(out);
        }
        loop {
            out.push(self.parse_expression()?);
            if self.eat(")")? {
                break;
            }
            self.expect(",", &format!("between the arguments of {what}"))?;
        }
        Ok(out)
    }

    fn float_args(&mut self, n: usize, what: &str, span: Span) -> PResult<Vec<f64>> {
        let a = self.args(n, what)?;
        if a.len() != n {
            return Err(self.error_at(
                span,
                format!("{what} takes {n} argument(s), got {}", a.len()),
            ));
        }
        a.into_iter()
            .map(|v| match v {
                Value::Num(n) if n.dim == 1 => Ok(n.c[0]),
                other => {
                    Err(self.error_at(span, format!("{what} takes floats, got a {}", other.kind())))
                }
            })
            .collect()
    }

    fn vec_args(&mut self, n: usize, what: &str, span: Span) -> PResult<Vec<Num>> {
        let a = self.args(n, what)?;
        if a.len() != n {
            return Err(self.error_at(
                span,
                format!("{what} takes {n} argument(s), got {}", a.len()),
            ));
        }
        a.into_iter()
            .map(|v| match v {
                Value::Num(n) => Ok(n),
                other => Err(self.error_at(
                    span,
                    format!("{what} takes numbers, got a {}", other.kind()),
                )),
            })
            .collect()
    }

    fn parse_builtin(&mut self, name: &str, span: Span) -> PResult<Value> {
        let f = |v: f64| Ok(Value::Num(Num::float(v)));
        let vec = |v: Vec3| Ok(Value::Num(Num::vec3(v)));
        macro_rules! f1 {
            ($e:expr) => {{
                let a = self.float_args(1, name, span)?;
                let x = a[0];
                #[allow(clippy::redundant_closure_call)]
                let r: f64 = ($e)(x);
                if !r.is_finite() {
                    return Err(self.error_at(span, format!("{name}({x}) is not a finite number")));
                }
                f(r)
            }};
        }
        match name {
            "pi" => f(std::f64::consts::PI),
            "tau" => f(std::f64::consts::TAU),
            "true" | "yes" | "on" => f(1.0),
            "false" | "no" | "off" => f(0.0),
            "clock" => f(self.options.clock),
            "clock_delta" => f(self.options.animation.map_or(0.0, |a| a.clock_delta)),
            // As POV-Ray 3.7 has them: `clock_on` also for a still image given a clock
            // (+K0.3), whose initial and final clocks stay 0.
            "clock_on" => f(
                if self.options.animation.is_some() || self.options.clock != 0.0 {
                    1.0
                } else {
                    0.0
                },
            ),
            "initial_clock" => f(self.options.animation.map_or(0.0, |a| a.initial_clock)),
            "final_clock" => f(self.options.animation.map_or(0.0, |a| a.final_clock)),
            "initial_frame" => f(self
                .options
                .animation
                .map_or(0.0, |a| a.initial_frame as f64)),
            "final_frame" => f(self.options.animation.map_or(0.0, |a| a.final_frame as f64)),
            "frame_number" => f(self.options.animation.map_or(0.0, |a| a.frame as f64)),
            "image_width" => f(self.options.image_width as f64),
            "image_height" => f(self.options.image_height as f64),
            "version" => f(self.version),
            "x" => vec(Vec3::X),
            "y" => vec(Vec3::Y),
            "z" => vec(Vec3::Z),
            "t" => Ok(Value::Num(Num {
                c: [0.0, 0.0, 0.0, 1.0, 0.0],
                dim: 4,
                color: false,
            })),
            "u" => Ok(Value::Num(Num {
                c: [1.0, 0.0, 0.0, 0.0, 0.0],
                dim: 2,
                color: false,
            })),
            "v" => Ok(Value::Num(Num {
                c: [0.0, 1.0, 0.0, 0.0, 0.0],
                dim: 2,
                color: false,
            })),
            "input_file_name" => {
                let p = self.sources.file(0).path.display().to_string();
                Ok(Value::Str(p.into()))
            }
            "abs" => f1!(|x: f64| x.abs()),
            "acos" => f1!(|x: f64| x.acos()),
            "acosh" => f1!(|x: f64| x.acosh()),
            "asin" => f1!(|x: f64| x.asin()),
            "asinh" => f1!(|x: f64| x.asinh()),
            "atan" => f1!(|x: f64| x.atan()),
            "atanh" => f1!(|x: f64| x.atanh()),
            "ceil" => f1!(|x: f64| x.ceil()),
            "cos" => f1!(|x: f64| x.cos()),
            "cosh" => f1!(|x: f64| x.cosh()),
            "degrees" => f1!(|x: f64| x.to_degrees()),
            "exp" => f1!(|x: f64| x.exp()),
            "floor" => f1!(|x: f64| x.floor()),
            "int" => f1!(|x: f64| x.trunc()),
            "ln" => f1!(|x: f64| x.ln()),
            "log" => f1!(|x: f64| x.log10()),
            "radians" => f1!(|x: f64| x.to_radians()),
            "sin" => f1!(|x: f64| x.sin()),
            "sinh" => f1!(|x: f64| x.sinh()),
            "sqrt" => f1!(|x: f64| x.sqrt()),
            "tan" => f1!(|x: f64| x.tan()),
            "tanh" => f1!(|x: f64| x.tanh()),
            "atan2" | "pow" | "mod" | "div" | "bitwise_and" | "bitwise_or" | "bitwise_xor" => {
                let a = self.float_args(2, name, span)?;
                let (x, y) = (a[0], a[1]);
                let r = match name {
                    "atan2" => x.atan2(y),
                    "pow" => x.powf(y),
                    "mod" | "div" if y == 0.0 => {
                        return Err(self.error_at(span, format!("{name}({x}, 0): division by zero")))
                    }
                    "mod" => x % y,
                    "div" => (x / y).trunc(),
                    "bitwise_and" => ((x as i64) & (y as i64)) as f64,
                    "bitwise_or" => ((x as i64) | (y as i64)) as f64,
                    _ => ((x as i64) ^ (y as i64)) as f64,
                };
                if !r.is_finite() {
                    return Err(
                        self.error_at(span, format!("{name}({x}, {y}) is not a finite number"))
                    );
                }
                f(r)
            }
            "min" | "max" => {
                let a = self.args(usize::MAX, name)?;
                let mut acc: Option<f64> = None;
                for v in a {
                    let Value::Num(n) = v else {
                        return Err(self.error_at(span, format!("{name} takes floats")));
                    };
                    let x = n.c[0];
                    acc = Some(match acc {
                        None => x,
                        Some(m) if name == "min" => m.min(x),
                        Some(m) => m.max(x),
                    });
                }
                f(acc.unwrap_or(0.0))
            }
            "select" => {
                let a = self.args(4, name)?;
                let nums: Vec<Value> = a;
                if nums.len() < 3 {
                    return Err(self.error_at(span, "select takes 3 or 4 arguments"));
                }
                let Value::Num(c) = &nums[0] else {
                    return Err(self.error_at(span, "select's first argument is a float"));
                };
                let c = c.c[0];
                Ok(if nums.len() == 3 {
                    if c < 0.0 {
                        nums[1].clone()
                    } else {
                        nums[2].clone()
                    }
                } else if c < 0.0 {
                    nums[1].clone()
                } else if c == 0.0 {
                    nums[2].clone()
                } else {
                    nums[3].clone()
                })
            }
            "vdot" => {
                let a = self.vec_args(2, name, span)?;
                f(a[0].to_vec3().dot(a[1].to_vec3()))
            }
            "vlength" => {
                let a = self.vec_args(1, name, span)?;
                f(a[0].to_vec3().length())
            }
            "vcross" => {
                let a = self.vec_args(2, name, span)?;
                vec(a[0].to_vec3().cross(a[1].to_vec3()))
            }
            "vnormalize" => {
                let a = self.vec_args(1, name, span)?;
                let v = a[0].to_vec3();
                if v.length() == 0.0 {
                    return Err(self.error_at(span, "vnormalize of a zero-length vector"));
                }
                vec(v.normalize())
            }
            "vrotate" => {
                let a = self.vec_args(2, name, span)?;
                vec(Transform::rotate_degrees(a[1].to_vec3()).point(a[0].to_vec3()))
            }
            "vaxis_rotate" => {
                let a = self.args(3, name)?;
                let (Some(Value::Num(p)), Some(Value::Num(ax)), Some(Value::Num(ang))) =
                    (a.first(), a.get(1), a.get(2))
                else {
                    return Err(
                        self.error_at(span, "vaxis_rotate takes a vector, an axis and an angle")
                    );
                };
                let axis = ax.to_vec3();
                if axis.length() == 0.0 {
                    return Err(self.error_at(span, "vaxis_rotate about a zero-length axis"));
                }
                // POV-Ray's Compute_Axis_Rotation_Transform: the right-hand formula as
                // written (in POV-Ray's left-handed space, the sense of `rotate`:
                // vaxis_rotate(x, y, 90) is vrotate(x, 90*y), -z).
                vec(Transform::rotate_axis(axis, ang.c[0].to_radians()).point(p.to_vec3()))
            }
            "vturbulence" => {
                // vturbulence(lambda, omega, octaves, P): the vector turbulence
                // that `warp { turbulence }` displaces by (octaves 1 to 10).
                let a = self.args(4, name)?;
                let (
                    Some(Value::Num(l)),
                    Some(Value::Num(o)),
                    Some(Value::Num(n)),
                    Some(Value::Num(p)),
                    None,
                ) = (a.first(), a.get(1), a.get(2), a.get(3), a.get(4))
                else {
                    return Err(
                        self.error_at(span, "vturbulence takes lambda, omega, octaves and a point")
                    );
                };
                let octaves = (n.c[0] as i64).clamp(1, 10) as u32;
                let v = match &self.options.functions {
                    Some(h) => h.vturbulence(l.c[0], o.c[0], octaves, p.to_vec3()),
                    None => luz_scene::func::Host::vturbulence(
                        &luz_scene::func::NoHost,
                        l.c[0],
                        o.c[0],
                        octaves,
                        p.to_vec3(),
                    ),
                };
                vec(v)
            }
            "seed" => {
                let a = self.float_args(1, name, span)?;
                self.rand_streams.push(a[0] as i64 as u32);
                f((self.rand_streams.len() - 1) as f64)
            }
            "rand" => {
                let a = self.float_args(1, name, span)?;
                let i = a[0];
                if i < 0.0 || i as usize >= self.rand_streams.len() {
                    return Err(self.error_at(span, "rand() of a stream that seed() never made"));
                }
                // POV-Ray 3.7's linear congruential generator: a 32-bit state,
                // the whole state over 2^32 - 1 (not 3.5's 15 bits of it).
                let s = &mut self.rand_streams[i as usize];
                *s = s.wrapping_mul(1_812_433_253).wrapping_add(12345);
                f(f64::from(*s) / 4_294_967_295.0)
            }
            "strlen" => {
                let s = self.string_arg(name)?;
                f(s.chars().count() as f64)
            }
            "strcmp" => {
                let a = self.args(2, name)?;
                match (a.first(), a.get(1)) {
                    (Some(Value::Str(a)), Some(Value::Str(b))) => f(match a.cmp(b) {
                        std::cmp::Ordering::Less => -1.0,
                        std::cmp::Ordering::Equal => 0.0,
                        std::cmp::Ordering::Greater => 1.0,
                    }),
                    _ => Err(self.error_at(span, "strcmp takes two strings")),
                }
            }
            "val" => {
                let s = self.string_arg(name)?;
                f(s.trim().parse::<f64>().unwrap_or(0.0))
            }
            "asc" => {
                let s = self.string_arg(name)?;
                f(s.chars().next().map_or(0.0, |c| c as u32 as f64))
            }
            "file_exists" => {
                let s = self.string_arg(name)?;
                f(if std::path::Path::new(&*s).exists() {
                    1.0
                } else {
                    0.0
                })
            }
            "defined" => {
                self.expect("(", "after defined")?;
                let t = self.next()?;
                let d = match &t.kind {
                    TokenKind::Ident(n) => self.lookup(n).is_some(),
                    _ => false,
                };
                self.expect(")", "to close defined()")?;
                f(if d { 1.0 } else { 0.0 })
            }
            "dimensions" | "dimension_size" => {
                self.expect("(", &format!("after {name}"))?;
                let at = self.peek_token()?.span;
                let v = self.parse_expression()?;
                let Value::Array(a) = v else {
                    return Err(self.error_at(at, format!("{name} takes an array")));
                };
                let r = if name == "dimensions" {
                    a.dims.len() as f64
                } else {
                    self.expect(",", "in dimension_size")?;
                    let d = self.parse_float()? as usize;
                    *a.dims.get(d.wrapping_sub(1)).unwrap_or(&0) as f64
                };
                self.expect(")", &format!("to close {name}"))?;
                f(r)
            }
            "now" => f(0.0),
            "inside" => {
                self.expect("(", "after inside")?;
                let at = self.peek_token()?.span;
                let o = self.parse_rvalue()?;
                self.expect(",", "in inside()")?;
                let p = self.parse_vector()?;
                self.expect(")", "to close inside()")?;
                let Value::Object(o) = o else {
                    return Err(self.error_at(at, "inside() takes an object"));
                };
                let inside = match self.prepared_geometry(&o) {
                    Some(g) => g.inside(p),
                    None => {
                        self.warn_once(
                            span,
                            "inside() needs the renderer's geometry; it gives 0 here",
                        );
                        false
                    }
                };
                f(if inside { 1.0 } else { 0.0 })
            }
            "min_extent" | "max_extent" => {
                self.expect("(", &format!("after {name}"))?;
                let at = self.peek_token()?.span;
                let o = self.parse_rvalue()?;
                self.expect(")", &format!("to close {name}"))?;
                let Value::Object(o) = o else {
                    return Err(self.error_at(at, format!("{name} takes an object")));
                };
                let b = o.bounds();
                vec(if name == "min_extent" { b.min } else { b.max })
            }
            "trace" => {
                self.expect("(", "after trace")?;
                let at = self.peek_token()?.span;
                let o = self.parse_rvalue()?;
                self.expect(",", "in trace()")?;
                let p = self.parse_vector()?;
                self.expect(",", "in trace()")?;
                let d = self.parse_vector()?;
                let normal_var = if self.eat(",")? {
                    Some(self.expect_identifier_name("for trace's normal")?.0)
                } else {
                    None
                };
                self.expect(")", "to close trace()")?;
                let Value::Object(o) = o else {
                    return Err(self.error_at(at, "trace() takes an object"));
                };
                let found = match self.prepared_geometry(&o) {
                    Some(g) => g.trace(p, d),
                    None => {
                        self.warn_once(
                            span,
                            "trace() needs the renderer's geometry; it gives <0,0,0> here",
                        );
                        None
                    }
                };
                // A miss gives <0,0,0> and a zero normal, as in POV-Ray.
                let (hit, n) = found.unwrap_or((Vec3::ZERO, Vec3::ZERO));
                if let Some(nv) = normal_var {
                    self.declare(nv, Value::Num(Num::vec3(n)));
                }
                vec(hit)
            }
            "str" => {
                let a = self.float_args(3, name, span)?;
                Ok(Value::Str(
                    format_povray_str(a[0], a[1] as i64, a[2] as i64).into(),
                ))
            }
            "vstr" => {
                let a = self.args(5, name)?;
                if a.len() != 5 {
                    return Err(self.error_at(span, "vstr takes 5 arguments"));
                }
                let (Value::Num(n), Value::Num(d), Value::Str(sep), Value::Num(l), Value::Num(p)) =
                    (&a[0], &a[1], &a[2], &a[3], &a[4])
                else {
                    return Err(self.error_at(span, "vstr(N, V, S, L, P): bad argument types"));
                };
                // vstr(N, V, S, L, P): the first N components of V.
                let dims = (n.c[0] as usize).clamp(1, 5);
                let v = d.promote(5);
                let parts: Vec<String> = (0..dims)
                    .map(|i| format_povray_str(v.c[i], l.c[0] as i64, p.c[0] as i64))
                    .collect();
                Ok(Value::Str(parts.join(sep).into()))
            }
            "concat" => {
                let a = self.args(usize::MAX, name)?;
                let mut s = String::new();
                for v in a {
                    match v {
                        Value::Str(x) => {
                            if s.len() + x.len() > MAX_STRING_BYTES {
                                return Err(self.error_at(
                                    span,
                                    format!("concat: a string of more than {} MB is refused (POV-Ray's strings are for names and messages)", MAX_STRING_BYTES >> 20),
                                ));
                            }
                            s.push_str(&x)
                        }
                        other => {
                            return Err(self.error_at(
                                span,
                                format!("concat takes strings, got a {}", other.kind()),
                            ))
                        }
                    }
                }
                Ok(Value::Str(s.into()))
            }
            "chr" => {
                let a = self.float_args(1, name, span)?;
                let c = char::from_u32(a[0] as u32).unwrap_or('?');
                Ok(Value::Str(c.to_string().into()))
            }
            "substr" => {
                let a = self.args(3, name)?;
                let (Some(Value::Str(s)), Some(Value::Num(p)), Some(Value::Num(l))) =
                    (a.first(), a.get(1), a.get(2))
                else {
                    return Err(self.error_at(span, "substr(S, P, L): bad arguments"));
                };
                let start = (p.c[0] as i64 - 1).max(0) as usize;
                let len = l.c[0].max(0.0) as usize;
                let chars: Vec<char> = s.chars().collect();
                if start + len > chars.len() {
                    return Err(self.error_at(span, "substr: range beyond the end of the string"));
                }
                Ok(Value::Str(
                    chars[start..start + len].iter().collect::<String>().into(),
                ))
            }
            "strupr" => {
                let s = self.string_arg(name)?;
                Ok(Value::Str(s.to_uppercase().into()))
            }
            "strlwr" => {
                let s = self.string_arg(name)?;
                Ok(Value::Str(s.to_lowercase().into()))
            }
            "datetime" => {
                let a = self.args(usize::MAX, name)?;
                let _ = a;
                Ok(Value::Str("".into()))
            }
            "color" | "colour" => {
                self.unget(crate::lexer::Token {
                    kind: TokenKind::Ident(name.into()),
                    span,
                });
                let c = self.parse_color()?;
                Ok(Value::Num(Num::color(c)))
            }
            _ if is_color_keyword(name) => {
                // rgb-family: a colour from the following vector expression.
                let at = self.peek_token()?.span;
                let n = self.parse_unary_for_color()?;
                let want = match name {
                    "rgb" | "srgb" => 3,
                    "rgbf" | "rgbt" | "srgbf" | "srgbt" => 4,
                    "color" | "colour" => 0,
                    _ => 5,
                };
                let mut c = [0.0; 5];
                if want == 0 {
                    let col = n.to_color();
                    return Ok(Value::Num(Num::color(col)));
                }
                let p = n.promote(want);
                if n.dim != 1 && n.dim < want {
                    return Err(
                        self.error_at(at, format!("{name} needs {want} components, got {}", n.dim))
                    );
                }
                c[..3].copy_from_slice(&p.c[..3]);
                match name {
                    "rgbf" | "srgbf" => c[3] = p.c[3],
                    "rgbt" | "srgbt" => c[4] = p.c[3],
                    "rgbft" | "srgbft" => {
                        c[3] = p.c[3];
                        c[4] = p.c[4];
                    }
                    _ => {}
                }
                if name.starts_with('s') {
                    for v in c.iter_mut().take(3) {
                        *v = srgb_to_linear(*v);
                    }
                }
                Ok(Value::Num(Num {
                    c,
                    dim: 5,
                    color: true,
                }))
            }
            _ => {
                if crate::keywords::is_reserved(name) {
                    Err(self.error_at(
                        span,
                        format!("expected an expression, found the keyword `{name}`"),
                    ))
                } else {
                    let hint = crate::keywords::suggest(name)
                        .map(|s| format!(" (did you mean `{s}`?)"))
                        .unwrap_or_default();
                    Err(self.error_at(span, format!("undeclared identifier `{name}`{hint}")))
                }
            }
        }
    }

    /// The operand of `rgb` and friends: a unary expression with members, then
    /// any `* / + -` that follow (POV-Ray reads a whole expression).
    fn parse_unary_for_color(&mut self) -> PResult<Num> {
        let sp = self.peek_token()?.span;
        match self.parse_binary(3, false)? {
            Value::Num(n) => Ok(n),
            other => Err(self.error_at(
                sp,
                format!("expected a colour vector, found a {}", other.kind()),
            )),
        }
    }

    fn string_arg(&mut self, name: &str) -> PResult<Rc<str>> {
        self.expect("(", &format!("after {name}"))?;
        let s = self.parse_string()?;
        self.expect(")", &format!("to close {name}()"))?;
        Ok(s)
    }

    /// Any value for `#declare` and macro arguments: an expression, or a scene item.
    pub(crate) fn parse_rvalue(&mut self) -> PResult<Value> {
        let t = self.peek_token()?.clone();
        if let TokenKind::Ident(k) = &t.kind {
            if self.lookup(k).is_none() {
                if let Some(v) = self.parse_item_by_keyword(k, t.span)? {
                    return Ok(v);
                }
            } else if let Some(v) = self.lookup(k) {
                if !matches!(
                    v,
                    Value::Num(_)
                        | Value::Str(_)
                        | Value::Array(_)
                        | Value::Function(_)
                        | Value::Spline(_)
                ) {
                    self.next()?;
                    return Ok(v);
                }
            }
        }
        self.parse_expression()
    }

    /// `#declare Name = value;` and `#local`, including array elements.
    pub(crate) fn parse_declare(&mut self, local: bool, span: Span) -> PResult<()> {
        // `#declare deprecated [once] ["message"] Name = ...` (POV-Ray 3.7).
        if matches!(&self.peek()?.kind, TokenKind::Ident(n) if &**n == "deprecated") {
            self.peeked = None;
            if matches!(&self.peek()?.kind, TokenKind::Ident(n) if &**n == "once") {
                self.peeked = None;
            }
            if matches!(&self.peek()?.kind, TokenKind::Str(_)) {
                self.peeked = None;
            }
        }
        let (name, nspan) = self.expect_identifier_name("after #declare")?;
        if crate::keywords::is_reserved(&name) {
            return Err(self.error_at(
                nspan,
                format!("`{name}` is a reserved word and cannot be declared"),
            ));
        }
        let mut idx = Vec::new();
        while self.eat("[")? {
            idx.push(self.parse_float()?);
            self.expect("]", "after an array index")?;
        }
        self.expect("=", &format!("after #declare {name}"))?;
        // What a declaration holds is warned about when the scene uses it: every
        // warning of an include file's declarations, the missing features of the
        // scene's own (an object declared and never placed is not rendered).
        let outer = (self.deferring.clone(), self.deferring_all);
        if outer.0.is_none() {
            self.deferring = Some(name.clone());
            self.deferring_all = self.in_include_file();
        }
        // A `#local`'s scope is the one it is written in: a value that a macro
        // gives ends before the macro's `#end` is read (`#local M =
        // Matrix_Trans(...)`), while the macro's own scope is still open.
        let scope = self.scopes.len() - 1;
        let value = self.parse_rvalue();
        (self.deferring, self.deferring_all) = outer;
        let value = value?;
        if !self.eat_raw(";")? && self.version >= 3.5 - 1e-9 && matches!(value, Value::Num(_)) {
            // POV-Ray 3.5 and later stop here too.
            let at = self.peek_token()?.span;
            return Err(self.error_at(
                at,
                format!("expected `;` after the value of `{name}`: declarations of floats, vectors and colours end with a semicolon (POV-Ray 3.5 and later)"),
            ));
        }
        let _ = span;
        if idx.is_empty() {
            if local {
                self.declare_local_in(scope, name, value);
            } else {
                self.declare(name, value);
            }
            return Ok(());
        }
        // The array is taken out of its binding while the element is set, so that
        // the binding's reference is the only one and no copy is made (a copy per
        // element made filling an array quadratic); a shared array is copied.
        let Some(Value::Array(mut arr)) = self.take_array(&name) else {
            return Err(self.error_at(nspan, format!("{name} is not an array")));
        };
        let Some(off) = array_offset(&arr, &idx) else {
            let dims = arr.dims.clone();
            self.declare(name.clone(), Value::Array(arr));
            return Err(self.error_at(
                nspan,
                format!("array index {idx:?} out of range for {name} of size {dims:?}"),
            ));
        };
        Rc::make_mut(&mut arr).items[off] = Some(value);
        if local {
            self.declare_local(name, Value::Array(arr));
        } else {
            self.declare(name, Value::Array(arr));
        }
        Ok(())
    }

    /// `array[N][M]... [{ initialisers }]`.
    pub(crate) fn parse_array(&mut self, span: Span) -> PResult<Value> {
        let mut dims = Vec::new();
        while self.eat_raw("[")? {
            let at = self.peek_token()?.span;
            let n = self.parse_float()?;
            if !(1.0..=MAX_ARRAY_ELEMENTS as f64).contains(&n) {
                return Err(self.error_at(
                    at,
                    format!("array size {n} is out of range (1 to {MAX_ARRAY_ELEMENTS})"),
                ));
            }
            dims.push(n as usize);
            self.expect("]", "after an array size")?;
        }
        if dims.is_empty() {
            return Err(self.error_at(span, "an array needs a size: array[N]"));
        }
        let total = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
        let Some(total) = total.filter(|&t| t <= MAX_ARRAY_ELEMENTS) else {
            return Err(self.error_at(
                span,
                format!("array of {dims:?} elements is too large (at most {MAX_ARRAY_ELEMENTS})"),
            ));
        };
        let bytes = total.saturating_mul(std::mem::size_of::<Option<Value>>());
        if luz_scene::budget::would_exceed(bytes) {
            return Err(self.error_at(
                span,
                luz_scene::budget::refusal(&format!("an array of {dims:?} elements"), bytes),
            ));
        }
        let mut items = vec![None; total];
        if self.peek_raw_is("{")? {
            let mut flat = Vec::new();
            self.parse_array_init(&dims, &mut flat)?;
            if flat.len() > total {
                return Err(self.error_at(span, "too many array initialisers"));
            }
            for (i, v) in flat.into_iter().enumerate() {
                items[i] = Some(v);
            }
        }
        Ok(Value::Array(Rc::new(ArrayValue { dims, items })))
    }

    fn parse_array_init(&mut self, dims: &[usize], out: &mut Vec<Value>) -> PResult<()> {
        self.expect("{", "to start array initialisers")?;
        let mut n = 0;
        loop {
            if self.eat("}")? {
                break;
            }
            // The first initialiser too many is where the error is.
            let at = self.peek_token()?.span;
            n += 1;
            if n > dims[0] {
                return Err(self.error_at(
                    at,
                    format!("more than {} initialisers in an array dimension", dims[0]),
                ));
            }
            if dims.len() > 1 {
                self.parse_array_init(&dims[1..], out)?;
            } else {
                out.push(self.parse_rvalue()?);
            }
            self.eat(",")?;
        }
        Ok(())
    }
}

/// `str(value, length, precision)` as POV-Ray formats it, into its 256-byte
/// buffer: a width of 255 or more gives `<invalid>`, and a number that would not
/// fit is written without decimals (as POV-Ray 3.7 does).
fn format_povray_str(v: f64, len: i64, prec: i64) -> String {
    const BUFFER: usize = 255;
    if len.unsigned_abs() >= BUFFER as u64 {
        return "<invalid>".into();
    }
    let prec = if prec < 0 {
        6
    } else {
        (prec as usize).min(BUFFER)
    };
    let mut s = format!("{v:.prec$}");
    if s.len() >= BUFFER {
        s = format!("{v:.0}");
    }
    if len > 0 && (s.len() as i64) < len {
        format!("{s:>width$}", width = len as usize)
    } else if len < 0 {
        let w = (-len) as usize;
        if v < 0.0 {
            format!("-{:0>w$}", &s[1..], w = w.saturating_sub(1))
        } else {
            format!("{s:0>w$}")
        }
    } else {
        s
    }
}

/// `rgb`, `srgbft` and the like.
pub(crate) fn is_color_keyword(k: &str) -> bool {
    matches!(
        k,
        "rgb"
            | "rgbf"
            | "rgbt"
            | "rgbft"
            | "srgb"
            | "srgbf"
            | "srgbt"
            | "srgbft"
            | "color"
            | "colour"
    )
}

/// Built-in identifiers and functions that start an expression.
pub(crate) fn is_builtin_value(k: &str) -> bool {
    matches!(
        k,
        "pi" | "tau"
            | "true"
            | "false"
            | "yes"
            | "no"
            | "on"
            | "off"
            | "clock"
            | "clock_delta"
            | "clock_on"
            | "initial_clock"
            | "final_clock"
            | "initial_frame"
            | "final_frame"
            | "frame_number"
            | "image_width"
            | "image_height"
            | "version"
            | "x"
            | "y"
            | "z"
            | "t"
            | "u"
            | "v"
            | "abs"
            | "acos"
            | "acosh"
            | "asin"
            | "asinh"
            | "atan"
            | "atanh"
            | "ceil"
            | "cos"
            | "cosh"
            | "degrees"
            | "exp"
            | "floor"
            | "int"
            | "ln"
            | "log"
            | "radians"
            | "sin"
            | "sinh"
            | "sqrt"
            | "tan"
            | "tanh"
            | "atan2"
            | "pow"
            | "mod"
            | "div"
            | "bitwise_and"
            | "bitwise_or"
            | "bitwise_xor"
            | "min"
            | "max"
            | "select"
            | "vdot"
            | "vlength"
            | "vcross"
            | "vnormalize"
            | "vrotate"
            | "vaxis_rotate"
            | "vturbulence"
            | "seed"
            | "rand"
            | "strlen"
            | "strcmp"
            | "val"
            | "asc"
            | "file_exists"
            | "defined"
            | "dimensions"
            | "dimension_size"
            | "now"
            | "inside"
            | "min_extent"
            | "max_extent"
            | "trace"
            | "str"
            | "vstr"
            | "concat"
            | "chr"
            | "substr"
            | "strupr"
            | "strlwr"
            | "datetime"
            | "input_file_name"
    )
}

impl Parser {
    /// An expression in which `>` closes (inside `< >` lists).
    pub(crate) fn parse_expression_no_gt(&mut self) -> PResult<Value> {
        self.parse_ternary(true)
    }
}
