//! POV-Ray's user files: `#fopen ID "name" read|write|append`, `#read (ID,
//! A, B, ...)`, `#write (ID, ...)` and `#fclose ID`, within the file-access
//! rules: a file is read only where an `#include` may be (the scene's
//! folder, the include and library paths, `--allow-read` folders), and
//! written only under the scene's own folder; beyond, a located error.
//!
//! - **Reading.** The file is read as POV-Ray's tokens. Each `#read` takes,
//!   for each identifier in turn, the next value: a float (with its sign), a
//!   vector `<a, b[, c, d, e]>` of 2 to 5 floats (5 are a colour), or a string
//!   literal; commas between values are optional. When the file ends (right
//!   after the last value, as POV-Ray sees it) the identifiers left keep their
//!   values, and the file is closed: its identifier is no longer `defined`,
//!   which is how scenes loop over a file.
//! - **Writing.** Strings are written as they are; floats and vectors as C's
//!   `%g` writes them (vectors as `<a,b,c> `); `uint8`, `sint8`, `uint16be`,
//!   `uint16le`, `sint16be`, `sint16le`, `sint32be` and `sint32le` before a
//!   value write its components as binary integers, rounded and clamped.

use std::io::Write;
use std::rc::Rc;

use super::Parser;
use crate::lexer::{tokenize, Token, TokenKind};
use crate::parser::PResult;
use crate::source::Span;
use crate::value::{Num, Value};

/// An open user file.
pub(crate) enum UserFile {
    /// Open for reading: its tokens and the next one.
    Read { tokens: Rc<Vec<Token>>, pos: usize },
    /// Open for writing (or appending).
    Write {
        out: std::io::BufWriter<std::fs::File>,
        path: std::path::PathBuf,
    },
}

/// What the binary forms of `#write` write: bytes, signedness, big-endian.
fn binary_form(word: &str) -> Option<(usize, bool, bool)> {
    Some(match word {
        "uint8" => (1, false, false),
        "sint8" => (1, true, false),
        "uint16be" => (2, false, true),
        "uint16le" => (2, false, false),
        "sint16be" => (2, true, true),
        "sint16le" => (2, true, false),
        "sint32be" => (4, true, true),
        "sint32le" => (4, true, false),
        _ => return None,
    })
}

/// `x` as C's `printf("%g")` writes it: six significant digits, fixed or
/// exponent form by the exponent, trailing zeros dropped.
pub(crate) fn format_g(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    if x == 0.0 {
        return if x.is_sign_negative() { "-0" } else { "0" }.into();
    }
    // The exponent after rounding to six significant digits.
    let e: i32 = format!("{x:.5e}")
        .rsplit('e')
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let trim = |s: String| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if !(-4..6).contains(&e) {
        let s = format!("{x:.5e}");
        let (m, ex) = s.split_once('e').unwrap_or((&s, "0"));
        let ex: i32 = ex.parse().unwrap_or(0);
        format!(
            "{}e{}{:02}",
            trim(m.to_string()),
            if ex < 0 { '-' } else { '+' },
            ex.abs()
        )
    } else {
        trim(format!("{:.*}", (5 - e).max(0) as usize, x))
    }
}

impl Parser {
    /// `#fopen ID "name" read|write|append`.
    pub(crate) fn parse_fopen(&mut self) -> PResult<()> {
        let (id, _) = self.expect_identifier_name("after #fopen")?;
        let name_span = self.peek_token()?.span;
        let name = self.parse_string()?;
        let mode = self.next()?;
        let mode_name = match &mode.kind {
            TokenKind::Ident(m) if matches!(&**m, "read" | "write" | "append") => m.clone(),
            _ => {
                return Err(self.error_at(
                    mode.span,
                    "expected `read`, `write` or `append` after #fopen's file name",
                ))
            }
        };
        let file = if &*mode_name == "read" {
            let Some(path) = self.find_readable(&name, name_span)? else {
                return Err(
                    self.error_at(name_span, format!("#fopen: cannot find \"{name}\" to read"))
                );
            };
            let bytes = std::fs::read(&path).map_err(|e| {
                self.error_at(
                    name_span,
                    format!("#fopen: cannot read {}: {e}", path.display()),
                )
            })?;
            if luz_scene::budget::would_exceed(bytes.len().saturating_mul(12)) {
                return Err(self.error_at(
                    name_span,
                    luz_scene::budget::refusal(
                        &format!("user file {} (as tokens)", path.display()),
                        bytes.len().saturating_mul(12),
                    ),
                ));
            }
            let text = String::from_utf8(bytes)
                .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned());
            let fid = self.sources.add(path.clone(), text);
            let tokens = tokenize(fid, &self.sources.file(fid).text)
                .map_err(|e| self.error_at(e.span, e.message))?;
            UserFile::Read {
                tokens: Rc::new(tokens),
                pos: 0,
            }
        } else {
            let path = self.writable(&name, name_span)?;
            let f = std::fs::OpenOptions::new()
                .create(true)
                .write(true)
                .append(&*mode_name == "append")
                .truncate(&*mode_name == "write")
                .open(&path)
                .map_err(|e| {
                    self.error_at(
                        name_span,
                        format!("#fopen: cannot write {}: {e}", path.display()),
                    )
                })?;
            UserFile::Write {
                out: std::io::BufWriter::new(f),
                path,
            }
        };
        if let Some(UserFile::Write { mut out, .. }) = self.user_files.insert(id.clone(), file) {
            let _ = out.flush();
        }
        self.declare(id, Value::Opaque(Rc::from("file")));
        Ok(())
    }

    /// Where `#fopen` may write `name`: under the scene's folder only.
    fn writable(&self, name: &str, span: Span) -> PResult<std::path::PathBuf> {
        let p = std::path::Path::new(name);
        let path = if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.scene_dir.join(p)
        };
        let dir = path
            .parent()
            .map(|d| {
                if d.as_os_str().is_empty() {
                    std::path::Path::new(".")
                } else {
                    d
                }
            })
            .and_then(|d| std::fs::canonicalize(d).ok());
        let root = std::fs::canonicalize(if self.scene_dir.as_os_str().is_empty() {
            std::path::Path::new(".")
        } else {
            &self.scene_dir
        })
        .ok();
        let inside = match (dir, root) {
            (Some(d), Some(r)) => d.starts_with(r),
            _ => false,
        };
        // A link in the way (the file itself) may point anywhere.
        if !inside || path.is_symlink() {
            return Err(self.error_at(
                span,
                format!(
                    "refusing to write {}: a scene may write only under its own folder",
                    crate::source::printable(&path.display().to_string(), false)
                ),
            ));
        }
        Ok(path)
    }

    /// `#fclose ID` (an identifier that is no open file is let be, as in
    /// POV-Ray).
    pub(crate) fn parse_fclose(&mut self) -> PResult<()> {
        let (id, _) = self.expect_identifier_name("after #fclose")?;
        self.close_user_file(&id);
        Ok(())
    }

    fn close_user_file(&mut self, id: &str) {
        if let Some(f) = self.user_files.remove(id) {
            if let UserFile::Write { mut out, .. } = f {
                let _ = out.flush();
            }
            for s in self.scopes.iter_mut().rev() {
                if s.remove(id).is_some() {
                    break;
                }
            }
        }
    }

    /// The open file named by the identifier at the cursor.
    fn user_file_id(&mut self, what: &str) -> PResult<(Rc<str>, Span)> {
        let (id, sp) =
            self.expect_identifier_name(&format!("(a file opened by #fopen) in #{what}"))?;
        if !self.user_files.contains_key(&*id) {
            return Err(self.error_at(sp, format!("`{id}` is not a file opened by #fopen")));
        }
        Ok((id, sp))
    }

    /// `#read (ID, A, B, ...)`.
    pub(crate) fn parse_read(&mut self) -> PResult<()> {
        self.expect("(", "after #read")?;
        let (id, sp) = self.user_file_id("read")?;
        if matches!(self.user_files.get(&*id), Some(UserFile::Write { .. })) {
            return Err(self.error_at(
                sp,
                format!("cannot #read from `{id}`: it is open for writing"),
            ));
        }
        let mut ended = false;
        loop {
            if self.eat(")")? {
                break;
            }
            self.eat(",")?;
            if self.eat(")")? {
                break;
            }
            let (name, _) = self.expect_identifier_name("to read into in #read")?;
            if ended {
                continue;
            }
            let (value, at_end) = self.read_value(&id)?;
            if let Some(v) = value {
                self.declare(name, v);
            }
            ended = at_end;
        }
        if ended {
            self.close_user_file(&id);
        }
        Ok(())
    }

    /// The next value of user file `id` (`None` at its end), and whether the
    /// file ends after it (then, as in POV-Ray, the value is kept and the
    /// file closed).
    fn read_value(&mut self, id: &str) -> PResult<(Option<Value>, bool)> {
        let Some(UserFile::Read { tokens, pos }) = self.user_files.get_mut(id) else {
            return Ok((None, true));
        };
        let tokens = tokens.clone();
        let mut at = *pos;
        let tok = |i: usize| tokens.get(i).map_or(&TokenKind::Eof, |t| &t.kind);
        let bad = |p: &Parser, i: usize, what: &str| {
            let span = tokens.get(i).map_or(Span::default(), |t| t.span);
            p.error_at(span, format!("#read: expected {what} in the data file"))
        };
        // A float with its sign.
        let float = |at: &mut usize| -> Option<f64> {
            let mut sign = 1.0;
            while let TokenKind::Punct(s @ ("-" | "+")) = tok(*at) {
                if *s == "-" {
                    sign = -sign;
                }
                *at += 1;
            }
            match tok(*at) {
                TokenKind::Number(v) => {
                    *at += 1;
                    Some(sign * v)
                }
                _ => None,
            }
        };
        let value = match tok(at) {
            TokenKind::Eof => None,
            TokenKind::Str(s) => {
                at += 1;
                Some(Value::Str(s.clone()))
            }
            TokenKind::Punct("<") => {
                at += 1;
                let mut c = Vec::new();
                loop {
                    if let TokenKind::Punct(">") = tok(at) {
                        at += 1;
                        break;
                    }
                    let Some(v) = float(&mut at) else {
                        return Err(bad(self, at, "a number or `>` in a vector"));
                    };
                    if c.len() == 5 {
                        return Err(bad(self, at, "at most 5 components in a vector"));
                    }
                    c.push(v);
                    if let TokenKind::Punct(",") = tok(at) {
                        at += 1;
                    }
                }
                if c.len() < 2 {
                    return Err(bad(self, at, "a vector of 2 to 5 components"));
                }
                let mut n = Num::float(0.0);
                n.c[..c.len()].copy_from_slice(&c);
                n.dim = c.len() as u8;
                n.color = c.len() == 5;
                Some(Value::Num(n))
            }
            _ => match float(&mut at) {
                Some(v) => Some(Value::Num(Num::float(v))),
                None => return Err(bad(self, at, "a float, a vector or a string")),
            },
        };
        if let TokenKind::Punct(",") = tok(at) {
            at += 1;
        }
        let at_end = matches!(tok(at), TokenKind::Eof);
        if let Some(UserFile::Read { pos, .. }) = self.user_files.get_mut(id) {
            *pos = at;
        }
        Ok((value, at_end))
    }

    /// `#write (ID, ...)`.
    pub(crate) fn parse_write(&mut self) -> PResult<()> {
        self.expect("(", "after #write")?;
        let (id, sp) = self.user_file_id("write")?;
        if matches!(self.user_files.get(&*id), Some(UserFile::Read { .. })) {
            return Err(self.error_at(
                sp,
                format!("cannot #write to `{id}`: it is open for reading"),
            ));
        }
        let mut bytes: Vec<u8> = Vec::new();
        loop {
            if self.eat(")")? {
                break;
            }
            if self.eat(",")? {
                continue;
            }
            let t = self.peek_token()?.clone();
            let form = match &t.kind {
                TokenKind::Ident(w) => binary_form(w),
                _ => None,
            };
            if let Some((size, signed, big)) = form {
                self.next()?;
                let at = self.peek_token()?.span;
                let v = self.parse_expression()?;
                let Value::Num(n) = v else {
                    return Err(self.error_at(at, "a binary #write takes a float or a vector"));
                };
                let (lo, hi): (i64, i64) = match (size, signed) {
                    (1, false) => (0, 255),
                    (1, true) => (-128, 127),
                    (2, false) => (0, 65535),
                    (2, true) => (-32768, 32767),
                    _ => (i32::MIN.into(), i32::MAX.into()),
                };
                for &x in &n.c[..usize::from(n.dim.max(1))] {
                    let v = if x <= lo as f64 {
                        lo
                    } else if x >= hi as f64 {
                        hi
                    } else {
                        (x + 0.5).floor() as i64
                    };
                    for j in 0..size {
                        let shift = if big { (size - 1 - j) * 8 } else { j * 8 };
                        bytes.push(((v >> shift) & 0xFF) as u8);
                    }
                }
                continue;
            }
            let at = t.span;
            match self.parse_expression()? {
                Value::Str(s) => bytes.extend_from_slice(s.as_bytes()),
                Value::Num(n) => {
                    let c: Vec<String> = n.c[..usize::from(n.dim.max(1))]
                        .iter()
                        .map(|&x| format_g(x))
                        .collect();
                    if n.dim <= 1 {
                        bytes.extend_from_slice(c[0].as_bytes());
                    } else {
                        bytes.extend_from_slice(format!("<{}> ", c.join(",")).as_bytes());
                    }
                }
                v => {
                    return Err(self.error_at(
                        at,
                        format!(
                            "#write takes strings, floats and vectors, found a {}",
                            v.kind()
                        ),
                    ))
                }
            }
        }
        if let Some(UserFile::Write { out, path }) = self.user_files.get_mut(&*id) {
            if let Err(e) = out.write_all(&bytes) {
                let msg = format!("#write: cannot write {}: {e}", path.display());
                return Err(self.error_at(sp, msg));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::format_g;

    #[test]
    fn format_g_writes_as_c_does() {
        for (x, want) in [
            (0.0, "0"),
            (1.0, "1"),
            (-2.5, "-2.5"),
            (0.1, "0.1"),
            (1.0 / 3.0, "0.333333"),
            (123456.0, "123456"),
            (1234567.0, "1.23457e+06"),
            (0.0001, "0.0001"),
            (0.00001234, "1.234e-05"),
            (999999.5, "1e+06"),
            (100.0, "100"),
        ] {
            assert_eq!(format_g(x), want, "{x}");
        }
    }
}
