//! Source files, byte spans, and diagnostics that point into them with a caret.

use std::fmt::Write as _;
use std::path::PathBuf;

/// Index of a file in the [`SourceMap`].
pub type FileId = u32;

/// A byte range in one file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Span {
    /// The file.
    pub file: FileId,
    /// First byte.
    pub start: u32,
    /// One past the last byte.
    pub end: u32,
}

/// One loaded file.
#[derive(Debug)]
pub struct SourceFile {
    /// Path as it was found.
    pub path: PathBuf,
    /// Whole text.
    pub text: String,
    /// Byte offsets of line starts, computed on first use (only diagnostics need them).
    line_starts: std::sync::OnceLock<Vec<u32>>,
}

impl SourceFile {
    fn new(path: PathBuf, text: String) -> SourceFile {
        SourceFile {
            path,
            text,
            line_starts: std::sync::OnceLock::new(),
        }
    }
    fn line_starts(&self) -> &[u32] {
        self.line_starts.get_or_init(|| {
            let mut v = vec![0];
            v.extend(
                self.text
                    .bytes()
                    .enumerate()
                    .filter(|&(_, b)| b == b'\n')
                    .map(|(i, _)| i as u32 + 1),
            );
            v
        })
    }
    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: u32) -> (usize, usize) {
        let starts = self.line_starts();
        let line = match starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = starts[line] as usize;
        let end = (offset as usize).min(self.text.len());
        let col = self
            .text
            .get(start..end)
            .map_or(end - start, |s| s.chars().count());
        (line + 1, col + 1)
    }
    /// The text of a 1-based line, without its newline.
    pub fn line_text(&self, line: usize) -> &str {
        let starts = self.line_starts();
        let start = starts[line - 1] as usize;
        let end = starts.get(line).map_or(self.text.len(), |&e| e as usize);
        self.text[start..end].trim_end_matches(['\n', '\r'])
    }
}

/// All files read while parsing a scene.
#[derive(Debug, Default)]
pub struct SourceMap {
    /// The files, indexed by [`FileId`].
    pub files: Vec<SourceFile>,
}

impl SourceMap {
    /// Add a file and return its id.
    pub fn add(&mut self, path: PathBuf, text: String) -> FileId {
        self.files.push(SourceFile::new(path, text));
        (self.files.len() - 1) as FileId
    }
    /// The file of an id.
    pub fn file(&self, id: FileId) -> &SourceFile {
        &self.files[id as usize]
    }
    /// `path:line:column` of a span's start.
    pub fn location(&self, span: Span) -> String {
        let f = self.file(span.file);
        let (l, c) = f.line_col(span.start);
        format!("{}:{}:{}", f.path.display(), l, c)
    }
}

/// How serious a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// Parsing stopped.
    Error,
    /// Parsing went on.
    Warning,
    /// `#debug` output and notes.
    Note,
}

/// A message about the scene, located in its source.
#[derive(Clone, Debug)]
pub struct Diagnostic {
    /// Error, warning or note.
    pub severity: Severity,
    /// What is wrong.
    pub message: String,
    /// Where (`None` for messages about the whole scene).
    pub span: Option<Span>,
    /// The include files and macro calls that led there, outermost first.
    pub chain: Vec<(String, Span)>,
    /// A warning about the scene itself (as POV-Ray gives it), not about
    /// something luz does not do: not counted in the summary nor by `--strict`.
    pub about_scene: bool,
}

/// `text` with control characters (escape sequences a scene could send to the
/// terminal) shown as `\u{1b}` and the like; newlines kept when `newlines`, tabs kept.
pub fn printable(text: &str, newlines: bool) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() && c != '\t' && !(newlines && c == '\n') {
            out.push_str(&c.escape_unicode().to_string());
        } else {
            out.push(c);
        }
    }
    out
}

impl Diagnostic {
    /// A warning about something luz does not do (what the summary counts and
    /// `--strict` refuses): not the scene's own `#warning`, nor a fault of the
    /// scene itself ([`Diagnostic::about_scene`]).
    pub fn is_missing_feature(&self) -> bool {
        self.severity == Severity::Warning
            && !self.message.starts_with("#warning")
            && !self.about_scene
    }

    /// Format with file, line, column, the source line and a caret under the span.
    pub fn render(&self, sources: &SourceMap) -> String {
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Note => "note",
        };
        let mut out = String::new();
        if self.severity == Severity::Note && self.span.is_none() {
            // `#debug` text, as POV-Ray prints it: as it is, newlines only where the
            // scene writes them (control characters shown, not sent to the terminal).
            return printable(&self.message, true);
        }
        let message = printable(&self.message, true);
        let Some(span) = self.span else {
            let _ = writeln!(out, "{kind}: {message}");
            return out;
        };
        let file = sources.file(span.file);
        let (line, col) = file.line_col(span.start);
        let _ = writeln!(
            out,
            "{}:{}:{}: {kind}: {message}",
            printable(&file.path.display().to_string(), false),
            line,
            col,
        );
        let text = printable(file.line_text(line), false);
        let gutter = format!("{line}");
        let _ = writeln!(out, "{} |", " ".repeat(gutter.len()));
        let _ = writeln!(out, "{gutter} | {}", text.replace('\t', " "));
        let (end_line, end_col) = file.line_col(span.end.max(span.start + 1) - 1);
        let width = if end_line == line {
            (end_col + 1).saturating_sub(col).max(1)
        } else {
            1
        };
        let _ = writeln!(
            out,
            "{} | {}{}",
            " ".repeat(gutter.len()),
            " ".repeat(col - 1),
            "^".repeat(width)
        );
        for (what, at) in self.chain.iter().rev() {
            let _ = writeln!(out, "  in {what} at {}", sources.location(*at));
        }
        out
    }
}
