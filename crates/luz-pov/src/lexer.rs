//! The lexer: POV-Ray source text to tokens with byte spans.
//!
//! Tokens: identifiers and keywords, numbers (`1`, `.5`, `1e-3`), strings with
//! POV-Ray's escapes, punctuation and operators, and directives (`#declare`,
//! `# if` with optional blanks). Comments `//` and nested `/* */` are skipped.

use crate::source::{FileId, Span};

/// What a token is.
#[derive(Clone, Debug, PartialEq)]
pub enum TokenKind {
    /// A keyword or identifier.
    Ident(std::rc::Rc<str>),
    /// A number literal.
    Number(f64),
    /// A string literal, escapes resolved.
    Str(std::rc::Rc<str>),
    /// Punctuation or operator: `{ } ( ) [ ] < > , ; + - * / = ! ? : & | . <= >= !=`.
    Punct(&'static str),
    /// `#name`, without the `#`.
    Directive(std::rc::Rc<str>),
    /// End of the file.
    Eof,
}

/// A token and where it is.
#[derive(Clone, Debug)]
pub struct Token {
    /// The kind.
    pub kind: TokenKind,
    /// Its bytes in the source.
    pub span: Span,
}

/// A lexical error: message and location.
#[derive(Debug, Clone)]
pub struct LexError {
    /// What is wrong.
    pub message: String,
    /// Where.
    pub span: Span,
}

const PUNCTS: [&str; 22] = [
    "<=", ">=", "!=", "{", "}", "(", ")", "[", "]", "<", ">", ",", ";", "+", "-", "*", "/", "=",
    "!", "?", ":", "&",
];

/// Split `text` into tokens; the last is always `Eof`.
pub fn tokenize(file: FileId, text: &str) -> Result<Vec<Token>, LexError> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::with_capacity(text.len() / 4);
    let mut i = 0usize;
    let span = |s: usize, e: usize| Span {
        file,
        start: s as u32,
        end: e as u32,
    };
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if c == b'/' && bytes.get(i + 1) == Some(&b'*') {
            let start = i;
            let mut depth = 1;
            i += 2;
            while depth > 0 {
                if i + 1 >= bytes.len() {
                    return Err(LexError {
                        message: "unterminated comment".into(),
                        span: span(start, start + 2),
                    });
                }
                if bytes[i] == b'/' && bytes[i + 1] == b'*' {
                    depth += 1;
                    i += 2;
                } else if bytes[i] == b'*' && bytes[i + 1] == b'/' {
                    depth -= 1;
                    i += 2;
                } else {
                    i += 1;
                }
            }
            continue;
        }
        let start = i;
        if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            tokens.push(Token {
                kind: TokenKind::Ident(text[start..i].into()),
                span: span(start, i),
            });
            continue;
        }
        if c.is_ascii_digit() || (c == b'.' && bytes.get(i + 1).is_some_and(|b| b.is_ascii_digit()))
        {
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            if i < bytes.len() && bytes[i] == b'.' {
                i += 1;
                while i < bytes.len() && bytes[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    i = j;
                    while i < bytes.len() && bytes[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let value: f64 = text[start..i].parse().map_err(|_| LexError {
                message: format!("malformed number `{}`", &text[start..i]),
                span: span(start, i),
            })?;
            tokens.push(Token {
                kind: TokenKind::Number(value),
                span: span(start, i),
            });
            continue;
        }
        if c == b'"' {
            i += 1;
            let mut s = String::new();
            loop {
                let Some(ch) = text[i..].chars().next() else {
                    return Err(LexError {
                        message: "unterminated string".into(),
                        span: span(start, start + 1),
                    });
                };
                i += ch.len_utf8();
                match ch {
                    '"' => break,
                    '\\' => {
                        let Some(e) = text[i..].chars().next() else {
                            continue;
                        };
                        i += e.len_utf8();
                        match e {
                            'n' => s.push('\n'),
                            't' => s.push('\t'),
                            'r' => s.push('\r'),
                            'a' => s.push('\u{7}'),
                            'b' => s.push('\u{8}'),
                            'f' => s.push('\u{c}'),
                            'v' => s.push('\u{b}'),
                            '0' => s.push('\0'),
                            '\\' => s.push('\\'),
                            '"' => s.push('"'),
                            '\'' => s.push('\''),
                            'u' => {
                                let hex = text.get(i..i + 4).unwrap_or("");
                                if let Some(c) =
                                    u32::from_str_radix(hex, 16).ok().and_then(char::from_u32)
                                {
                                    s.push(c);
                                    i += 4;
                                }
                            }
                            other => {
                                // POV-Ray keeps unknown escapes (Windows paths).
                                s.push('\\');
                                s.push(other);
                            }
                        }
                    }
                    _ => s.push(ch),
                }
            }
            tokens.push(Token {
                kind: TokenKind::Str(s.into()),
                span: span(start, i),
            });
            continue;
        }
        if c == b'#' {
            let mut j = i + 1;
            while j < bytes.len() && (bytes[j] == b' ' || bytes[j] == b'\t') {
                j += 1;
            }
            let ns = j;
            while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'_') {
                j += 1;
            }
            if ns == j {
                // A `#` before no name: POV-Ray reads past it (language/image_size.pov
                // ends a line with one).
                i += 1;
                continue;
            }
            i = j;
            tokens.push(Token {
                kind: TokenKind::Directive(text[ns..j].into()),
                span: span(start, j),
            });
            continue;
        }
        if c == b'.' {
            i += 1;
            tokens.push(Token {
                kind: TokenKind::Punct("."),
                span: span(start, i),
            });
            continue;
        }
        if c == b'|' {
            i += 1;
            tokens.push(Token {
                kind: TokenKind::Punct("|"),
                span: span(start, i),
            });
            continue;
        }
        let rest = &text[i..];
        if let Some(p) = PUNCTS.iter().find(|p| rest.starts_with(**p)) {
            i += p.len();
            tokens.push(Token {
                kind: TokenKind::Punct(p),
                span: span(start, i),
            });
            continue;
        }
        let ch = rest.chars().next().unwrap_or('?');
        return Err(LexError {
            message: format!("unexpected character `{ch}`"),
            span: span(start, start + ch.len_utf8()),
        });
    }
    tokens.push(Token {
        kind: TokenKind::Eof,
        span: span(text.len(), text.len()),
    });
    Ok(tokens)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hash_before_no_name_is_read_past() {
        // As POV-Ray reads `look_at <0,2,0>#` at a line's end.
        let t = tokenize(0, "a #\n} # ( #  declare").unwrap();
        let kinds: Vec<_> = t.iter().map(|t| t.kind.clone()).collect();
        assert_eq!(kinds[0], TokenKind::Ident("a".into()));
        assert_eq!(kinds[1], TokenKind::Punct("}"));
        assert_eq!(kinds[2], TokenKind::Punct("("));
        assert_eq!(kinds[3], TokenKind::Directive("declare".into()));
    }

    #[test]
    fn tokens_of_a_line() {
        let t = tokenize(
            0,
            "#declare A = <1, .5, 2e-1>; // c\n /* x /* y */ */ \"a\\n\" A.x <= 3",
        )
        .unwrap();
        let kinds: Vec<_> = t.iter().map(|t| t.kind.clone()).collect();
        assert_eq!(kinds[0], TokenKind::Directive("declare".into()));
        assert_eq!(kinds[4], TokenKind::Number(1.0));
        assert_eq!(kinds[6], TokenKind::Number(0.5));
        assert_eq!(kinds[8], TokenKind::Number(0.2));
        assert_eq!(kinds[11], TokenKind::Str("a\n".into()));
        assert_eq!(kinds[13], TokenKind::Punct("."));
        assert_eq!(kinds[15], TokenKind::Punct("<="));
        assert_eq!(*kinds.last().unwrap(), TokenKind::Eof);
    }

    #[test]
    fn unterminated_string_is_located() {
        let e = tokenize(0, "x \"abc").unwrap_err();
        assert_eq!(e.span.start, 2);
    }
}
