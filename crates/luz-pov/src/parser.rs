//! The parser's engine: token frames (files and macro calls), the symbol
//! tables, and the directives `#declare #local #undef #ifdef #ifndef #if
//! #elseif #else #end #while #for #switch #case #range #break #macro #include
//! #version #default #debug #warning #error`.
//!
//! POV-Ray's language is interpreted while it is read: a directive takes effect
//! where it stands, `#while` re-reads its body, a macro call reads its body
//! with a new local scope. Files are tokenised once; a [`Frame`] is a cursor
//! into one file's tokens.

use std::collections::HashMap;

/// Identifier tables: FxHash (rustc's), several times faster than SipHash on
/// short names; the scene's own names need no protection from collisions.
type Names<V> = rustc_hash::FxHashMap<Rc<str>, V>;
use std::path::{Path, PathBuf};
use std::rc::Rc;

mod fileio;

use crate::lexer::{tokenize, Token, TokenKind};
use crate::source::{Diagnostic, FileId, Severity, SourceMap, Span};
use crate::value::{MacroDef, Num, Value};

/// Most nested include files.
const MAX_INCLUDE_DEPTH: usize = 64;
/// Most nested macro calls (unbounded recursion stops here).
const MAX_MACRO_DEPTH: usize = 200;
/// Most loop iterations in one parse by default: an endless `#while` stops here
/// within a few seconds (POV-Ray's sample scenes take at most 2 million).
pub const DEFAULT_MAX_LOOP_ITERATIONS: u64 = 5_000_000;
/// Deepest nesting of parentheses, vectors and blocks.
const MAX_NESTING: u32 = 10_000;
/// Largest array a scene may allocate.
pub(crate) const MAX_ARRAY_ELEMENTS: usize = 64 << 20;

/// A parse error: the diagnostic that stopped parsing.
#[derive(Debug)]
pub struct ParseError(pub Box<Diagnostic>);

/// Result of parser steps.
pub type PResult<T> = Result<T, ParseError>;

#[derive(Debug)]
enum FrameKind {
    File { scope: usize },
    Macro { scope: usize, name: Rc<str> },
}

/// A cursor into one file's tokens.
#[derive(Debug)]
struct Frame {
    tokens: Rc<Vec<Token>>,
    pos: usize,
    kind: FrameKind,
    /// Where this frame was entered from (the `#include` or the macro call).
    entered_at: Option<Span>,
    /// Condition stack depth when the frame was entered.
    cond_base: usize,
}

/// Open conditional or loop directives.
#[derive(Debug, Clone)]
enum Cond {
    /// In a taken `#if`/`#ifdef`/`#else` branch.
    If,
    /// In a `#while` body; `restart` is the position of the `#while` token.
    While { restart: usize },
    /// In a `#for` body.
    For {
        var: Rc<str>,
        end: f64,
        step: f64,
        body: usize,
    },
    /// In a `#switch`, a clause is being parsed.
    Switch,
}

/// One entry of a scope: a value or a reference to a caller's identifier.
#[derive(Debug, Clone)]
pub(crate) enum Binding {
    Value(Value),
    Ref { scope: usize, name: Rc<str> },
}

/// Options for a parse.
#[derive(Clone, Default)]
pub struct ParseOptions {
    /// Answers `trace()` and `inside()`; without it they warn and give 0.
    pub geometry: Option<std::sync::Arc<dyn luz_scene::GeometryQueries>>,
    /// Evaluates functions.inc's internal functions, patterns and pigments in
    /// functions called while parsing; without it they give 0.
    pub functions: Option<std::sync::Arc<dyn luz_scene::func::Host + Send + Sync>>,
    /// Folders searched for `#include` after the scene's own folder.
    pub include_paths: Vec<PathBuf>,
    /// `clock` value.
    pub clock: f64,
    /// Image width (for `image_width`).
    pub image_width: u32,
    /// Image height.
    pub image_height: u32,
    /// Most `#while`/`#for` iterations and macro calls in the whole parse (0: the
    /// default, 5 million).
    pub max_loop_iterations: u64,
    /// The frame being rendered, when the scene is rendered as an animation.
    pub animation: Option<Animation>,
    /// `Declare=NAME=VALUE` options: identifiers declared before the scene is read.
    pub declares: Vec<(String, Declared)>,
    /// `Version=` / `+MV`: the language version the scene starts in (3.7 when `None`).
    pub version: Option<f64>,
    /// `Include_Header=` / `+HI`: a file included before the scene's first line.
    pub include_header: Option<String>,
    /// Folders a scene may read from besides its own folder, the include paths
    /// and the installed library paths (`--allow-read DIR`).
    pub allow_read: Vec<PathBuf>,
    /// Read any file the scene names (POV-Ray's unrestricted mode); by default
    /// reading is confined to the folders above.
    pub read_anywhere: bool,
}

/// One frame of an animation, as POV-Ray's language sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Animation {
    /// `frame_number`.
    pub frame: i64,
    /// `initial_frame`.
    pub initial_frame: i64,
    /// `final_frame` (one more than given for a cyclic animation, as POV-Ray has it).
    pub final_frame: i64,
    /// `initial_clock`.
    pub initial_clock: f64,
    /// `final_clock`.
    pub final_clock: f64,
    /// `clock_delta`: the clock's step from one frame to the next.
    pub clock_delta: f64,
}

/// The value of a `Declare=` option: a float, or a string when given in quotes.
#[derive(Clone, Debug, PartialEq)]
pub enum Declared {
    /// `Declare=N=3.5`.
    Float(f64),
    /// `Declare=S="text"`.
    Str(String),
}

impl std::fmt::Debug for ParseOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParseOptions")
            .field("include_paths", &self.include_paths)
            .field("clock", &self.clock)
            .field("image_width", &self.image_width)
            .field("image_height", &self.image_height)
            .field("max_loop_iterations", &self.max_loop_iterations)
            .field("geometry", &self.geometry.is_some())
            .field("allow_read", &self.allow_read)
            .field("read_anywhere", &self.read_anywhere)
            .finish()
    }
}

/// The parser's state. Builders for scene items live in other modules as
/// `impl Parser` blocks.
pub struct Parser {
    pub(crate) sources: SourceMap,
    file_tokens: HashMap<PathBuf, (FileId, Rc<Vec<Token>>)>,
    frames: Vec<Frame>,
    pub(crate) peeked: Option<Token>,
    /// Where the `pavement` being read got its `number_of_sides`,
    /// `number_of_tiles` and `pattern`, for the checks at its end.
    pub(crate) pavement_spans: HashMap<String, Span>,
    /// `light_group`s read so far (the next one's number).
    pub(crate) light_groups: u32,
    conds: Vec<Cond>,
    pub(crate) scopes: Vec<Names<Binding>>,
    pub(crate) diagnostics: Vec<Diagnostic>,
    pub(crate) options: ParseOptions,
    scene_dir: PathBuf,
    /// Canonical folders the scene may read under (see [`ParseOptions::allow_read`]).
    read_roots: Vec<PathBuf>,
    pub(crate) loop_iterations: u64,
    pub(crate) last_span: Span,
    pub(crate) version: f64,
    pub(crate) version_given: bool,
    /// `global_settings { noise_generator N }`, once read.
    pub(crate) noise_generator: Option<u8>,
    /// `global_settings { number_of_waves }` (10), and whether a `ripples` or
    /// `waves` pattern was read before it was set.
    pub(crate) number_of_waves: u32,
    pub(crate) waves_read: bool,
    /// `global_settings { assumed_gamma G }`, once read (image maps read after it
    /// are converted to its working space).
    pub(crate) assumed_gamma: Option<f64>,
    /// Images already read, by file and gamma: a scene that maps one image many
    /// times reads it once.
    pub(crate) images: HashMap<(PathBuf, u64), std::sync::Arc<luz_scene::Image>>,
    /// Font files read for `text`, by path.
    pub(crate) fonts: HashMap<PathBuf, std::sync::Arc<Vec<u8>>>,
    /// How many more times each warning given once came up.
    pub(crate) repeats: HashMap<String, u32>,
    /// The identifier an include file is declaring now: warnings about what it
    /// holds wait until the scene uses it.
    pub(crate) deferring: Option<Rc<str>>,
    /// Every warning of the declaration waits (an include file's), not only those
    /// about missing features (the scene's own).
    pub(crate) deferring_all: bool,
    /// Warnings waiting for their identifier's first use.
    deferred: std::cell::RefCell<HashMap<Rc<str>, Vec<Diagnostic>>>,
    /// Warnings of identifiers used since the last warning was given.
    released: std::cell::RefCell<Vec<Diagnostic>>,
    /// Every name a `#macro` has been given.
    macro_names: rustc_hash::FxHashSet<Rc<str>>,
    pub(crate) rand_streams: Vec<u32>,
    pub(crate) function_params: Vec<Rc<str>>,
    /// The variables of the `sum`s and `prod`s around the function text
    /// being read, outermost first.
    pub(crate) function_loop_vars: Vec<Rc<str>>,
    /// How deeply expressions and blocks are nested now.
    nesting: u32,
    /// Files opened by `#fopen`, by identifier.
    user_files: HashMap<Rc<str>, fileio::UserFile>,
    /// The objects `trace()` and `inside()` asked about last, made ready once
    /// (held, so that the pointer compared is never another object's).
    pub(crate) prepared: Vec<(
        Rc<crate::objects::PovObject>,
        Rc<dyn luz_scene::PreparedGeometry>,
    )>,
}

impl Parser {
    /// A parser for the scene file at `path` with text `text`.
    pub fn new(path: &Path, text: String, options: ParseOptions) -> PResult<Parser> {
        let mut sources = SourceMap::default();
        let id = sources.add(path.to_path_buf(), text);
        let tokens = match tokenize(id, &sources.file(id).text) {
            Ok(t) => Rc::new(t),
            Err(e) => {
                let p = Parser::empty(sources, options, path);
                return Err(p.error_at(e.span, e.message));
            }
        };
        let mut p = Parser::empty(sources, options, path);
        p.file_tokens
            .insert(path.to_path_buf(), (id, tokens.clone()));
        p.frames.push(Frame {
            tokens,
            pos: 0,
            kind: FrameKind::File { scope: 0 },
            entered_at: None,
            cond_base: 0,
        });
        // `Include_Header` (+HI): read before the scene's first line, as if it began
        // with `#include "header"`.
        if let Some(h) = p.options.include_header.clone() {
            let at = Span {
                file: id,
                start: 0,
                end: 0,
            };
            p.include(&h, at)?;
        }
        Ok(p)
    }

    fn empty(sources: SourceMap, options: ParseOptions, path: &Path) -> Parser {
        let version = options.version;
        let declares = options.declares.clone();
        let mut p = Parser {
            sources,
            file_tokens: HashMap::new(),
            frames: Vec::new(),
            peeked: None,
            pavement_spans: HashMap::new(),
            light_groups: 0,
            conds: Vec::new(),
            scopes: vec![Names::default()],
            diagnostics: Vec::new(),
            options,
            scene_dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
            read_roots: Vec::new(),
            loop_iterations: 0,
            last_span: Span::default(),
            version: 3.7,
            version_given: false,
            noise_generator: None,
            number_of_waves: 10,
            waves_read: false,
            assumed_gamma: None,
            images: HashMap::new(),
            fonts: HashMap::new(),
            repeats: HashMap::new(),
            deferring: None,
            deferring_all: false,
            deferred: Default::default(),
            released: Default::default(),
            macro_names: Default::default(),
            rand_streams: Vec::new(),
            function_params: Vec::new(),
            function_loop_vars: Vec::new(),
            nesting: 0,
            user_files: HashMap::new(),
            prepared: Vec::new(),
        };
        p.read_roots = p.read_roots();
        if let Some(v) = version {
            p.version = v;
            p.version_given = true;
        }
        // `Declare=` options: globals, as if declared before the scene's first line.
        for (name, value) in declares {
            let v = match value {
                Declared::Float(x) => Value::Num(Num::float(x)),
                Declared::Str(t) => Value::Str(Rc::from(t.as_str())),
            };
            p.scopes[0].insert(Rc::from(name.as_str()), Binding::Value(v));
        }
        p
    }

    /// Take the sources (for rendering diagnostics) and the diagnostics.
    pub fn finish(mut self) -> (SourceMap, Vec<Diagnostic>) {
        self.flush_released();
        // A warning given once per kind says how often its kind came up.
        for d in &mut self.diagnostics {
            if let Some(&n) = self.repeats.get(&d.message) {
                d.message = format!("{} ({} times in all)", d.message, n + 1);
            }
        }
        (self.sources, self.diagnostics)
    }

    // ----- diagnostics -------------------------------------------------

    /// The include/macro chain at the current point, outermost first.
    fn chain(&self) -> Vec<(String, Span)> {
        let mut out = Vec::new();
        for f in &self.frames {
            if let Some(at) = f.entered_at {
                let what = match &f.kind {
                    FrameKind::File { .. } => {
                        let file = f.tokens.first().map_or(0, |t| t.span.file);
                        format!("file {} included", self.sources.file(file).path.display())
                    }
                    FrameKind::Macro { name, .. } => format!("macro {name} called"),
                };
                out.push((what, at));
            }
        }
        out
    }

    /// Run `f` one nesting level deeper; too deep a nesting is an error, not a stack overflow.
    pub(crate) fn nested<T>(&mut self, f: impl FnOnce(&mut Parser) -> PResult<T>) -> PResult<T> {
        if self.nesting >= MAX_NESTING {
            let span = self.last_span;
            return Err(self.error_at(
                span,
                format!("expressions or blocks nested more than {MAX_NESTING} deep"),
            ));
        }
        self.nesting += 1;
        let r = f(self);
        self.nesting -= 1;
        r
    }

    /// An error at `span`.
    pub(crate) fn error_at(&self, span: Span, message: impl Into<String>) -> ParseError {
        let mut message = message.into();
        let mut span = span;
        // A block that runs to the end of its file (skipped or read as a whole):
        // the `{` left open is the place to look at.
        if message.starts_with("end of file inside")
            && !message.contains("never closed")
            && self.is_end_of_file(span)
        {
            if let Some(open) = self.unclosed_brace(span.file) {
                span = open;
                message.push_str(": this `{` is never closed");
            }
        }
        ParseError(Box::new(Diagnostic {
            severity: Severity::Error,
            message,
            span: Some(span),
            chain: self.chain(),
            about_scene: false,
        }))
    }

    /// True when `span` is the end-of-file token of its file.
    fn is_end_of_file(&self, span: Span) -> bool {
        self.file_tokens
            .values()
            .find(|(id, _)| *id == span.file)
            .and_then(|(_, tokens)| tokens.last())
            .is_some_and(|t| matches!(t.kind, TokenKind::Eof) && t.span == span)
    }

    /// The last `{` of `file` that no `}` closes.
    fn unclosed_brace(&self, file: FileId) -> Option<Span> {
        let (_, tokens) = self.file_tokens.values().find(|(id, _)| *id == file)?;
        let mut open = Vec::new();
        for t in tokens.iter() {
            match t.kind {
                TokenKind::Punct("{") => open.push(t.span),
                TokenKind::Punct("}") => {
                    open.pop();
                }
                _ => {}
            }
        }
        open.last().copied()
    }

    /// A warning at `span`; parsing goes on.
    pub(crate) fn warn_at(&mut self, span: Span, message: impl Into<String>) {
        self.push_warning(span, message.into(), false);
    }

    /// A warning about the scene itself (see [`Diagnostic::about_scene`]).
    pub(crate) fn warn_scene(&mut self, span: Span, message: impl Into<String>) {
        self.push_warning(span, message.into(), true);
    }

    fn push_warning(&mut self, span: Span, message: String, about_scene: bool) {
        let d = Diagnostic {
            severity: Severity::Warning,
            message,
            span: Some(span),
            chain: self.chain(),
            about_scene,
        };
        if let Some(name) = self
            .deferring
            .as_ref()
            .filter(|_| self.deferring_all || d.is_missing_feature())
        {
            self.deferred
                .borrow_mut()
                .entry(name.clone())
                .or_default()
                .push(d);
            return;
        }
        self.flush_released();
        self.diagnostics.push(d);
    }

    /// Move the warnings of identifiers the scene has used into the diagnostics
    /// (each message once; repeats counted).
    fn flush_released(&mut self) {
        let released = std::mem::take(&mut *self.released.borrow_mut());
        for d in released {
            if self.diagnostics.iter().any(|e| e.message == d.message) {
                *self.repeats.entry(d.message).or_insert(0) += 1;
            } else {
                self.diagnostics.push(d);
            }
        }
    }

    /// True while an include file (not the scene, nor a macro the scene calls) is
    /// being read.
    pub(crate) fn in_include_file(&self) -> bool {
        match self.frames.last() {
            Some(f) if matches!(f.kind, FrameKind::File { .. }) => self.frames.len() > 1,
            _ => false,
        }
    }

    /// A warning once per message text.
    pub(crate) fn warn_once(&mut self, span: Span, message: impl Into<String>) {
        let m = message.into();
        let deferred =
            self.deferring.is_some() && (self.deferring_all || !m.starts_with("#warning"));
        if !deferred && self.diagnostics.iter().any(|d| d.message == m) {
            *self.repeats.entry(m).or_insert(0) += 1;
        } else {
            self.warn_at(span, m);
        }
    }

    // ----- tokens ------------------------------------------------------

    /// The next raw token of the innermost frame, popping finished files.
    fn raw(&mut self) -> PResult<Token> {
        loop {
            let Some(frame) = self.frames.last_mut() else {
                return Ok(Token {
                    kind: TokenKind::Eof,
                    span: self.last_span,
                });
            };
            let tok = frame.tokens[frame.pos].clone();
            if matches!(tok.kind, TokenKind::Eof) {
                if self.frames.len() == 1 {
                    if self.conds.len() > self.frames[0].cond_base {
                        return Err(self.error_at(
                            tok.span,
                            "end of file inside a directive: a `#end` is missing",
                        ));
                    }
                    return Ok(tok);
                }
                let f = self.frames.last().expect("frame");
                if let FrameKind::Macro { name, .. } = &f.kind {
                    return Err(self.error_at(
                        tok.span,
                        format!("end of file inside the body of macro {name}: `#end` missing"),
                    ));
                }
                if self.conds.len() > f.cond_base {
                    return Err(self.error_at(
                        tok.span,
                        "end of included file inside a directive: a `#end` is missing",
                    ));
                }
                self.pop_frame();
                continue;
            }
            frame.pos += 1;
            self.last_span = tok.span;
            return Ok(tok);
        }
    }

    fn pop_frame(&mut self) {
        if let Some(f) = self.frames.pop() {
            let scope = match f.kind {
                FrameKind::File { scope } | FrameKind::Macro { scope, .. } => scope,
            };
            if scope > 0 {
                self.scopes.truncate(scope);
            }
        }
    }

    /// A raw token with macro calls expanded; directives are returned unprocessed.
    fn fetch(&mut self) -> PResult<Token> {
        loop {
            let tok = self.raw()?;
            // A stop signal, or a scene past the memory budget, ends the parse
            // here, at the token it was reading.
            if luz_scene::interrupt::requested() {
                return Err(self.error_at(
                    tok.span,
                    format!("{} while parsing", luz_scene::interrupt::what_stopped()),
                ));
            }
            if luz_scene::budget::exceeded() {
                return Err(self.error_at(
                    tok.span,
                    format!(
                        "the scene has grown to {} here, past the memory budget of {} (what grows is made at or before this point: objects in a loop, arrays, strings; --max-memory SIZE sets the budget)",
                        luz_scene::budget::describe(luz_scene::budget::in_use()),
                        luz_scene::budget::describe(luz_scene::budget::limit())
                    ),
                ));
            }
            if let TokenKind::Ident(name) = &tok.kind {
                // Only names ever given to a macro can be one (most identifiers are not).
                let maybe_macro = self.macro_names.contains(&**name);
                if let Some(Value::Macro(m)) = maybe_macro.then(|| self.lookup(name)).flatten() {
                    self.call_macro(m, tok.span)?;
                    continue;
                }
            }
            // The `#end` of a macro body: the caller's tokens follow seamlessly, so
            // that `F(1) * 2` and `#local X = F(1);` read as one expression.
            if matches!(&tok.kind, TokenKind::Directive(d) if &**d == "end") {
                if let Some(f) = self.frames.last() {
                    if matches!(f.kind, FrameKind::Macro { .. }) && self.conds.len() <= f.cond_base
                    {
                        self.pop_frame();
                        continue;
                    }
                }
            }
            return Ok(tok);
        }
    }

    /// Look at the next token without taking it. A directive is shown as it is,
    /// unprocessed, so that an expression ends before it.
    ///
    /// The `#else`, `#elseif` and `#end` that close a taken `#if` branch are the
    /// exception: they only skip or close, so they are carried out, and an
    /// expression goes on after them (`M(A) * 2` where the macro's value comes
    /// from inside an `#if`).
    pub(crate) fn peek(&mut self) -> PResult<&Token> {
        while self.peeked.is_none() {
            let t = self.fetch()?;
            if let TokenKind::Directive(d) = &t.kind {
                let closes_if = matches!(&**d, "else" | "elseif" | "end")
                    && self.conds.len() > self.frames.last().map_or(0, |f| f.cond_base)
                    && matches!(self.conds.last(), Some(Cond::If));
                if closes_if {
                    let d = d.clone();
                    self.directive(&d, t.span)?;
                    continue;
                }
            }
            self.peeked = Some(t);
        }
        Ok(self.peeked.as_ref().expect("peeked"))
    }

    /// The next token, with directives carried out.
    pub(crate) fn next(&mut self) -> PResult<Token> {
        loop {
            let t = match self.peeked.take() {
                Some(t) => t,
                None => self.fetch()?,
            };
            if let TokenKind::Directive(d) = &t.kind {
                let d = d.clone();
                self.directive(&d, t.span)?;
                continue;
            }
            return Ok(t);
        }
    }

    /// Peek past any directives (carrying them out).
    pub(crate) fn peek_token(&mut self) -> PResult<&Token> {
        loop {
            let is_directive = matches!(self.peek()?.kind, TokenKind::Directive(_));
            if !is_directive {
                break;
            }
            let t = self.peeked.take().expect("peeked");
            if let TokenKind::Directive(d) = &t.kind {
                let d = d.clone();
                self.directive(&d, t.span)?;
            }
        }
        self.peek()
    }

    /// True when the next token is the punctuation `p` (directives carried out first).
    pub(crate) fn peek_is(&mut self, p: &str) -> PResult<bool> {
        Ok(matches!(&self.peek_token()?.kind, TokenKind::Punct(q) if *q == p))
    }

    /// True when the very next token is the punctuation `p`, without carrying out
    /// a directive that may stand there (an expression or statement ends before it).
    pub(crate) fn peek_raw_is(&mut self, p: &str) -> PResult<bool> {
        Ok(self.next_raw_punct() == Some(p))
    }

    /// The punctuation that comes next, looked at without fetching (no macro call is
    /// expanded, no directive carried out); `None` for anything else.
    pub(crate) fn next_raw_punct(&self) -> Option<&'static str> {
        match self.next_raw_kind()? {
            TokenKind::Punct(p) => Some(p),
            _ => None,
        }
    }

    /// The kind of the raw token after the next one (used to tell `<a,b,c>, 5` from `<a,b,c>, <d,e,f>`).
    pub(crate) fn raw_kind_after_comma(&self) -> Option<&TokenKind> {
        if self.peeked.is_some() {
            return None;
        }
        let f = self.frames.last()?;
        Some(&f.tokens.get(f.pos + 1)?.kind)
    }

    /// The next token's kind, looked at without fetching (no macro expansion).
    pub(crate) fn next_raw_kind(&self) -> Option<&TokenKind> {
        match &self.peeked {
            Some(t) => Some(&t.kind),
            None => Some(&self.frames.last()?.tokens[self.frames.last()?.pos].kind),
        }
    }

    /// Take the punctuation `p` if it is the very next token (no directive processing).
    pub(crate) fn eat_raw(&mut self, p: &str) -> PResult<bool> {
        if self.peek_raw_is(p)? {
            self.next()?;
            Ok(true)
        } else {
            Ok(false)
        }
    }

    /// Take the punctuation `p` if it is next.
    pub(crate) fn eat(&mut self, p: &str) -> PResult<bool> {
        if self.peek_is(p)? {
            self.next()?;
            Ok(true)
        } else {
            Ok(false)
        }
    }

    /// An optional comma (POV-Ray's `Parse_Comma` accepts its absence).
    pub(crate) fn comma(&mut self) -> PResult<()> {
        self.eat(",")?;
        Ok(())
    }

    /// The next keyword of a `{ }` block with its token; `None` at the block's closing
    /// `}`; anything else is an error saying "`expected`, found ...".
    pub(crate) fn next_block_word(&mut self, expected: &str) -> PResult<Option<(Token, Rc<str>)>> {
        let t = self.next()?;
        match &t.kind {
            TokenKind::Ident(k) => {
                let k = k.clone();
                Ok(Some((t, k)))
            }
            TokenKind::Punct("}") => Ok(None),
            // A block that runs to the end of its file: point at the `{` left open.
            // The `{` may be in an include file whose tokens ran on into this one.
            TokenKind::Eof => match self.unclosed_brace(t.span.file).or_else(|| {
                self.file_tokens
                    .values()
                    .filter(|(id, _)| *id != t.span.file)
                    .filter_map(|(id, _)| self.unclosed_brace(*id))
                    .max_by_key(|s| (s.file, s.start))
            }) {
                Some(open) => Err(self.error_at(
                    open,
                    format!("{expected}, found the end of the file: this `{{` is never closed"),
                )),
                None => {
                    Err(self.error_at(t.span, format!("{expected}, found the end of the file")))
                }
            },
            other => Err(self.error_at(t.span, format!("{expected}, found {}", describe(other)))),
        }
    }

    /// Require the punctuation `p`.
    pub(crate) fn expect(&mut self, p: &str, context: &str) -> PResult<Span> {
        let t = self.next()?;
        match &t.kind {
            TokenKind::Punct(q) if *q == p => Ok(t.span),
            _ => Err(self.error_at(
                t.span,
                format!("expected `{p}` {context}, found {}", describe(&t.kind)),
            )),
        }
    }

    /// True when the next token is the keyword `k` (and not a declared identifier).
    pub(crate) fn peek_keyword(&mut self, k: &str) -> PResult<bool> {
        Ok(matches!(&self.peek_token()?.kind, TokenKind::Ident(n) if &**n == k))
    }

    /// Take the keyword `k` if it is next.
    pub(crate) fn eat_keyword(&mut self, k: &str) -> PResult<bool> {
        if self.peek_keyword(k)? {
            self.next()?;
            Ok(true)
        } else {
            Ok(false)
        }
    }

    /// Fast path for the long literal lists of meshes: if the very next raw tokens are
    /// `[,] < n , n , n >` with plain numbers (optionally signed), take them and return
    /// the vector; otherwise take nothing. Directives, macros and expressions fall back
    /// to the general parser.
    /// The spans of the three components (sign and number) of the literal vector
    /// [`Parser::try_literal_vector3`] has just taken, for errors about one of them.
    pub(crate) fn literal_vector3_spans(&self) -> Option<[Span; 3]> {
        let f = self.frames.last()?;
        let toks = &f.tokens[..f.pos];
        let mut i = toks.len().checked_sub(1)?;
        if !matches!(toks[i].kind, TokenKind::Punct(">")) {
            return None;
        }
        let mut spans = [toks[i].span; 3];
        for k in (0..3).rev() {
            i = i.checked_sub(1)?;
            let number = toks[i].span;
            let mut start = number;
            if i > 0
                && matches!(
                    toks[i - 1].kind,
                    TokenKind::Punct("-") | TokenKind::Punct("+")
                )
            {
                i -= 1;
                start = toks[i].span;
            }
            spans[k] = Span {
                file: number.file,
                start: start.start,
                end: number.end,
            };
            i = i.checked_sub(1)?;
        }
        Some(spans)
    }

    pub(crate) fn try_literal_vector3(&mut self) -> Option<[f64; 3]> {
        if self.peeked.is_some() {
            return None;
        }
        let f = self.frames.last_mut()?;
        let toks = &f.tokens;
        let mut i = f.pos;
        if matches!(toks.get(i)?.kind, TokenKind::Punct(",")) {
            i += 1;
        }
        if !matches!(toks.get(i)?.kind, TokenKind::Punct("<")) {
            return None;
        }
        i += 1;
        let mut v = [0.0f64; 3];
        for (k, slot) in v.iter_mut().enumerate() {
            let sign = match toks.get(i)?.kind {
                TokenKind::Punct("-") => {
                    i += 1;
                    -1.0
                }
                TokenKind::Punct("+") => {
                    i += 1;
                    1.0
                }
                _ => 1.0,
            };
            let TokenKind::Number(x) = toks.get(i)?.kind else {
                return None;
            };
            *slot = sign * x;
            i += 1;
            let want = if k < 2 { "," } else { ">" };
            if !matches!(toks.get(i)?.kind, TokenKind::Punct(p) if p == want) {
                return None;
            }
            i += 1;
        }
        // A following operator would make this the start of an expression.
        if matches!(
            toks.get(i)?.kind,
            TokenKind::Punct(
                "*" | "/" | "+" | "-" | "." | "?" | "<" | "=" | "!=" | "<=" | ">=" | "&" | "|"
            )
        ) {
            return None;
        }
        f.pos = i;
        self.last_span = toks[i - 1].span;
        Some(v)
    }

    /// Give a peeked token back to its frame, so that a new frame can start before it.
    fn unpeek(&mut self) {
        if let Some(t) = &self.peeked {
            if let Some(f) = self.frames.last_mut() {
                if f.pos > 0 && f.tokens[f.pos - 1].span == t.span {
                    f.pos -= 1;
                    self.peeked = None;
                }
            }
        }
    }

    /// Put a token back (only one).
    pub(crate) fn unget(&mut self, t: Token) {
        debug_assert!(self.peeked.is_none());
        self.peeked = Some(t);
    }

    // ----- symbols -----------------------------------------------------

    /// The value bound to `name`, following references.
    pub(crate) fn lookup(&self, name: &str) -> Option<Value> {
        let (scope, key) = self.find_binding(name)?;
        // The first use of an identifier an include file declared: its warnings
        // are the scene's now (or those of the declaration that uses it).
        if !self.deferred.borrow().is_empty() {
            let taken = self.deferred.borrow_mut().remove(name);
            if let Some(ws) = taken {
                match &self.deferring {
                    Some(outer) => self
                        .deferred
                        .borrow_mut()
                        .entry(outer.clone())
                        .or_default()
                        .extend(ws),
                    None => self.released.borrow_mut().extend(ws),
                }
            }
        }
        match self.scopes[scope].get(&*key)? {
            Binding::Value(v) => Some(v.clone()),
            Binding::Ref { .. } => None,
        }
    }

    /// The array bound to `name`, moved out of its binding (an empty string is
    /// left there until the caller binds it again); `None`, and the binding left
    /// as it is, when `name` is not an array.
    pub(crate) fn take_array(&mut self, name: &str) -> Option<Value> {
        let (scope, key) = self.find_binding(name)?;
        match self.scopes[scope].get_mut(&*key)? {
            Binding::Value(v @ Value::Array(_)) => {
                Some(std::mem::replace(v, Value::Str(Rc::from(""))))
            }
            _ => None,
        }
    }

    /// Where `name` is finally bound: (scope index, name there).
    fn find_binding(&self, name: &str) -> Option<(usize, Rc<str>)> {
        for i in (0..self.scopes.len()).rev() {
            if let Some((k, b)) = self.scopes[i].get_key_value(name) {
                return match b {
                    Binding::Value(_) => Some((i, k.clone())),
                    Binding::Ref { scope, name } => {
                        let (s, n) = (*scope, name.clone());
                        self.follow(s, &n)
                    }
                };
            }
        }
        None
    }

    fn follow(&self, scope: usize, name: &Rc<str>) -> Option<(usize, Rc<str>)> {
        for i in (0..=scope.min(self.scopes.len() - 1)).rev() {
            if let Some(b) = self.scopes[i].get(&**name) {
                return match b {
                    Binding::Value(_) => Some((i, name.clone())),
                    Binding::Ref { scope, name } => self.follow(*scope, &name.clone()),
                };
            }
        }
        None
    }

    /// The value of an identifier whose token was just taken, with the array
    /// indices `[i][j]` that may follow it.
    pub(crate) fn lookup_at(&mut self, name: &str) -> PResult<Option<Value>> {
        let Some(v) = self.lookup(name) else {
            return Ok(None);
        };
        let Value::Array(a) = &v else {
            return Ok(Some(v));
        };
        if !self.peek_raw_is("[")? {
            return Ok(Some(v));
        }
        let span = self.last_span;
        let mut idx = Vec::new();
        while idx.len() < a.dims.len() && self.eat_raw("[")? {
            idx.push(self.parse_float_full()?);
            self.expect("]", "after an array index")?;
        }
        let Some(off) = crate::expr::array_offset(a, &idx) else {
            return Err(self.error_at(
                span,
                format!(
                    "array index {idx:?} out of range for {name} of size {:?}",
                    a.dims
                ),
            ));
        };
        match &a.items[off] {
            Some(e) => Ok(Some(e.clone())),
            None => {
                Err(self.error_at(span, format!("element {name}{idx:?} was never initialised")))
            }
        }
    }

    /// The value an identifier stands for, looking into arrays at their first element
    /// (to decide what kind of item follows; no token is taken).
    pub(crate) fn lookup_through(&self, name: &str) -> Option<Value> {
        match self.lookup(name)? {
            Value::Array(a) => a.items.iter().flatten().next().cloned(),
            v => Some(v),
        }
    }

    /// `#declare`: update the innermost existing binding, else create a global one.
    pub(crate) fn declare(&mut self, name: Rc<str>, value: Value) {
        for i in (0..self.scopes.len()).rev() {
            if let Some(b) = self.scopes[i].get(&*name) {
                match b {
                    Binding::Value(_) => {
                        self.scopes[i].insert(name, Binding::Value(value));
                        return;
                    }
                    Binding::Ref { scope, name: n } => {
                        let (s, n) = (*scope, n.clone());
                        self.assign_through(s, n, value);
                        return;
                    }
                }
            }
        }
        self.scopes[0].insert(name, Binding::Value(value));
    }

    /// Assign `value` to the variable a by-reference parameter names (`name`
    /// in scope `scope`, or what that refers to in turn).
    fn assign_through(&mut self, scope: usize, name: Rc<str>, value: Value) {
        if let Some((si, key)) = self.follow(scope, &name) {
            self.scopes[si].insert(key, Binding::Value(value));
        } else {
            let last = self.scopes.len() - 1;
            self.scopes[scope.min(last)].insert(name, Binding::Value(value));
        }
    }

    /// `#local`: bind in the innermost scope. A macro's parameter passed by
    /// reference (a lone identifier) stays one: assigning to it assigns to
    /// the caller's variable, as in POV-Ray.
    pub(crate) fn declare_local(&mut self, name: Rc<str>, value: Value) {
        let top = self.scopes.len() - 1;
        self.declare_local_in(top, name, value);
    }

    /// `#local` into scope `scope` (or the innermost, if that one has closed).
    pub(crate) fn declare_local_in(&mut self, scope: usize, name: Rc<str>, value: Value) {
        let at = scope.min(self.scopes.len() - 1);
        if let Some(Binding::Ref { scope: s, name: n }) = self.scopes[at].get(&*name) {
            let (s, n) = (*s, n.clone());
            self.assign_through(s, n, value);
            return;
        }
        self.scopes[at].insert(name, Binding::Value(value));
    }

    // ----- directives --------------------------------------------------

    fn directive(&mut self, name: &str, span: Span) -> PResult<()> {
        match name {
            "declare" | "local" => self.parse_declare(name == "local", span),
            "undef" => {
                let (n, _) = self.expect_identifier_name("after #undef")?;
                for s in self.scopes.iter_mut().rev() {
                    if s.remove(&*n).is_some() {
                        break;
                    }
                }
                Ok(())
            }
            "if" => {
                let c = self.parse_condition("#if")?;
                self.enter_if(c, span)
            }
            "ifdef" | "ifndef" => {
                self.expect("(", "after #ifdef")?;
                let t = self.raw_ident()?;
                let mut defined = self.lookup_defined(&t)?;
                self.expect(")", "to close #ifdef")?;
                if name == "ifndef" {
                    defined = !defined;
                }
                self.enter_if(defined, span)
            }
            "else" | "elseif" => {
                // A macro's body or an include file sees only its own conditions.
                let base = self.frames.last().map_or(0, |f| f.cond_base);
                match self.conds.last().filter(|_| self.conds.len() > base) {
                    Some(Cond::If) => {
                        self.conds.pop();
                        self.skip_to_end(span)
                    }
                    Some(Cond::Switch) => {
                        // A taken clause ends at #else.
                        self.conds.pop();
                        self.skip_to_end(span)
                    }
                    _ => Err(self.error_at(span, format!("#{name} without a matching #if"))),
                }
            }
            "end" => self.end_directive(span),
            "while" => {
                let restart = self.frames.last().map_or(0, |f| f.pos - 1);
                let c = self.parse_condition("#while")?;
                if c {
                    self.count_iteration(span)?;
                    self.conds.push(Cond::While { restart });
                    Ok(())
                } else {
                    self.skip_to_end(span)
                }
            }
            "for" => self.parse_for(span),
            "switch" => {
                self.expect("(", "after #switch")?;
                let v = self.parse_float_full()?;
                self.expect(")", "to close #switch")?;
                self.switch_find_clause(v, span)
            }
            "case" | "range" => match self
                .conds
                .last()
                .filter(|_| self.conds.len() > self.frames.last().map_or(0, |f| f.cond_base))
            {
                Some(Cond::Switch) => {
                    // Fall through from the clause above: skip the label.
                    self.expect("(", "after #case")?;
                    self.parse_float_full()?;
                    if name == "range" {
                        self.expect(",", "in #range")?;
                        self.parse_float_full()?;
                    }
                    self.expect(")", "to close #case")?;
                    Ok(())
                }
                _ => Err(self.error_at(span, format!("#{name} outside a #switch"))),
            },
            "break" => {
                let base = self.frames.last().map_or(0, |f| f.cond_base);
                let Some(pos) = self.conds[base..]
                    .iter()
                    .rposition(|c| !matches!(c, Cond::If))
                    .map(|p| p + base)
                else {
                    // In a macro's body, outside its own loops: the macro ends here,
                    // as in POV-Ray 3.7.
                    if matches!(
                        self.frames.last(),
                        Some(Frame {
                            kind: FrameKind::Macro { .. },
                            ..
                        })
                    ) {
                        self.conds.truncate(base);
                        self.pop_frame();
                        return Ok(());
                    }
                    return Err(self.error_at(span, "#break outside #switch, #while or #for"));
                };
                let n_if = self.conds.len() - 1 - pos;
                self.conds.truncate(pos);
                // Skip past the #end of each enclosing #if, then the loop's own.
                for _ in 0..=n_if {
                    self.skip_to_end(span)?;
                }
                Ok(())
            }
            "macro" => self.define_macro(span),
            "include" => {
                let s = self.parse_string()?;
                self.unpeek();
                self.include(&s, span)
            }
            "version" => {
                let v = self.parse_float_full()?;
                self.eat_raw(";")?;
                self.version = v;
                self.version_given = true;
                Ok(())
            }
            "default" => self.parse_default(),
            "debug" | "warning" | "error" => {
                let s = self.parse_string()?;
                match name {
                    "error" => Err(self.error_at(span, format!("#error: {s}"))),
                    "warning" => {
                        self.warn_at(span, format!("#warning: {s}"));
                        Ok(())
                    }
                    _ => {
                        self.diagnostics.push(Diagnostic {
                            severity: Severity::Note,
                            message: s.to_string(),
                            span: None,
                            chain: Vec::new(),
                            about_scene: false,
                        });
                        Ok(())
                    }
                }
            }
            "render" | "statistics" => {
                self.parse_string()?;
                Ok(())
            }
            "fopen" => self.parse_fopen(),
            "fclose" => self.parse_fclose(),
            "read" => self.parse_read(),
            "write" => self.parse_write(),
            _ => Err(self.error_at(span, format!("unknown directive #{name}"))),
        }
    }

    fn lookup_defined(&mut self, t: &Token) -> PResult<bool> {
        let TokenKind::Ident(n) = &t.kind else {
            return Err(self.error_at(t.span, "expected an identifier"));
        };
        let mut defined = self.lookup(n).is_some();
        // `#ifdef (A[i])`: an array element.
        if self.peek_is("[")? {
            let arr = self.lookup(n);
            let mut idx = Vec::new();
            while self.eat("[")? {
                idx.push(self.parse_float_full()?);
                self.expect("]", "after an array index")?;
            }
            defined = match arr {
                Some(Value::Array(a)) => crate::expr::array_offset(&a, &idx)
                    .and_then(|o| a.items.get(o))
                    .is_some_and(|e| e.is_some()),
                _ => false,
            };
        }
        Ok(defined)
    }

    /// An identifier token, macros not expanded.
    fn raw_ident(&mut self) -> PResult<Token> {
        let t = match self.peeked.take() {
            Some(t) => t,
            None => self.raw()?,
        };
        if matches!(t.kind, TokenKind::Ident(_)) {
            Ok(t)
        } else {
            Err(self.error_at(
                t.span,
                format!("expected an identifier, found {}", describe(&t.kind)),
            ))
        }
    }

    pub(crate) fn expect_identifier_name(&mut self, context: &str) -> PResult<(Rc<str>, Span)> {
        let t = self.raw_ident().map_err(|e| {
            let mut d = e.0;
            d.message = format!("expected an identifier {context}");
            ParseError(d)
        })?;
        match t.kind {
            TokenKind::Ident(n) => Ok((n, t.span)),
            _ => unreachable!(),
        }
    }

    fn count_iteration(&mut self, span: Span) -> PResult<()> {
        self.loop_iterations += 1;
        let max = match self.options.max_loop_iterations {
            0 => DEFAULT_MAX_LOOP_ITERATIONS,
            n => n,
        };
        if self.loop_iterations > max {
            return Err(self.error_at(
                span,
                format!("more than {max} loop iterations and macro calls: is a loop endless? (--max-loop-iterations N allows more)"),
            ));
        }
        Ok(())
    }

    fn parse_condition(&mut self, what: &str) -> PResult<bool> {
        self.expect("(", &format!("after {what}"))?;
        let v = self.parse_float_full()?;
        self.expect(")", &format!("to close the condition of {what}"))?;
        Ok(v != 0.0)
    }

    fn enter_if(&mut self, cond: bool, span: Span) -> PResult<()> {
        if cond {
            self.conds.push(Cond::If);
            return Ok(());
        }
        // Skip to #else, #elseif (true) or #end.
        loop {
            let (d, at) = self.skip(&["else", "elseif", "end"], span)?;
            match &*d {
                "else" => {
                    self.conds.push(Cond::If);
                    return Ok(());
                }
                "elseif" => {
                    if self.parse_condition("#elseif")? {
                        self.conds.push(Cond::If);
                        return Ok(());
                    }
                }
                _ => {
                    let _ = at;
                    return Ok(());
                }
            }
        }
    }

    fn end_directive(&mut self, span: Span) -> PResult<()> {
        let base = self.frames.last().map_or(0, |f| f.cond_base);
        if self.conds.len() <= base {
            // The end of a macro body?
            if let Some(Frame {
                kind: FrameKind::Macro { .. },
                ..
            }) = self.frames.last()
            {
                self.pop_frame();
                return Ok(());
            }
            return Err(self.error_at(
                span,
                "#end without a matching #if, #while, #for, #switch or #macro",
            ));
        }
        match self.conds.pop().expect("cond") {
            Cond::If | Cond::Switch => Ok(()),
            Cond::While { restart } => {
                if let Some(f) = self.frames.last_mut() {
                    f.pos = restart;
                }
                Ok(())
            }
            Cond::For {
                var,
                end,
                step,
                body,
            } => {
                let cur = match self.lookup(&var) {
                    Some(Value::Num(n)) => n.c[0],
                    _ => {
                        return Err(self.error_at(
                            span,
                            format!("#for variable {var} was undefined in the loop"),
                        ))
                    }
                };
                let nv = cur + step;
                if (step > 0.0 && nv <= end + 1e-12) || (step < 0.0 && nv >= end - 1e-12) {
                    self.count_iteration(span)?;
                    self.declare_local_or_global(var.clone(), Value::Num(Num::float(nv)));
                    self.conds.push(Cond::For {
                        var,
                        end,
                        step,
                        body,
                    });
                    if let Some(f) = self.frames.last_mut() {
                        f.pos = body;
                    }
                }
                Ok(())
            }
        }
    }

    fn declare_local_or_global(&mut self, name: Rc<str>, v: Value) {
        if self.lookup(&name).is_some() {
            self.declare(name, v);
        } else {
            self.declare_local(name, v);
        }
    }

    fn parse_for(&mut self, span: Span) -> PResult<()> {
        self.expect("(", "after #for")?;
        let (var, _) = self.expect_identifier_name("as the #for variable")?;
        self.expect(",", "after the #for variable")?;
        let start = self.parse_float_full()?;
        self.expect(",", "after the start of #for")?;
        let end = self.parse_float_full()?;
        let step = if self.eat(",")? {
            self.parse_float_full()?
        } else {
            1.0
        };
        self.expect(")", "to close #for")?;
        if step == 0.0 {
            return Err(self.error_at(span, "#for with a step of 0 never ends"));
        }
        let body = self.frames.last().map_or(0, |f| f.pos) - usize::from(self.peeked.is_some());
        if (step > 0.0 && start <= end) || (step < 0.0 && start >= end) {
            self.declare_local_or_global(var.clone(), Value::Num(Num::float(start)));
            self.conds.push(Cond::For {
                var,
                end,
                step,
                body,
            });
            Ok(())
        } else {
            self.peeked = None;
            if let Some(f) = self.frames.last_mut() {
                f.pos = body;
            }
            self.skip_to_end(span)
        }
    }

    fn switch_find_clause(&mut self, value: f64, span: Span) -> PResult<()> {
        loop {
            let (d, _) = self.skip(&["case", "range", "else", "end"], span)?;
            match &*d {
                "case" => {
                    self.expect("(", "after #case")?;
                    let v = self.parse_float_full()?;
                    self.expect(")", "to close #case")?;
                    if (v - value).abs() < 1e-12 {
                        self.conds.push(Cond::Switch);
                        return Ok(());
                    }
                }
                "range" => {
                    self.expect("(", "after #range")?;
                    let a = self.parse_float_full()?;
                    self.expect(",", "in #range")?;
                    let b = self.parse_float_full()?;
                    self.expect(")", "to close #range")?;
                    if value >= a && value <= b {
                        self.conds.push(Cond::Switch);
                        return Ok(());
                    }
                }
                "else" => {
                    self.conds.push(Cond::Switch);
                    return Ok(());
                }
                _ => return Ok(()),
            }
        }
    }

    /// Skip raw tokens to the matching `#end`.
    fn skip_to_end(&mut self, span: Span) -> PResult<()> {
        self.skip(&["end"], span).map(|_| ())
    }

    /// Skip raw tokens, keeping count of nested directives, until one of
    /// `targets` at depth 0 (which is consumed and returned).
    fn skip(&mut self, targets: &[&str], span: Span) -> PResult<(Rc<str>, Span)> {
        self.peeked = None;
        let mut depth = 0usize;
        let Some(frame) = self.frames.last_mut() else {
            return Err(self.error_at(span, "nothing to skip"));
        };
        loop {
            let tok = &frame.tokens[frame.pos];
            match &tok.kind {
                TokenKind::Eof => {
                    let s = tok.span;
                    let msg = "end of file while skipping: the `#end` of this directive is missing";
                    let _ = s;
                    return Err(self.error_at(span, msg));
                }
                TokenKind::Directive(d) => {
                    let d = d.clone();
                    let s = tok.span;
                    frame.pos += 1;
                    match &*d {
                        "if" | "ifdef" | "ifndef" | "while" | "for" | "switch" | "macro" => {
                            depth += 1
                        }
                        "end" if depth > 0 => depth -= 1,
                        _ if depth == 0 && targets.contains(&&*d) => return Ok((d, s)),
                        _ => {}
                    }
                }
                _ => frame.pos += 1,
            }
        }
    }

    fn define_macro(&mut self, span: Span) -> PResult<()> {
        let (name, nspan) = self.expect_identifier_name("as the macro name")?;
        if crate::keywords::is_reserved(&name) {
            return Err(self.error_at(
                nspan,
                format!("`{name}` is a reserved word and cannot name a macro"),
            ));
        }
        self.expect("(", "after the macro name")?;
        let mut params = Vec::new();
        // Parameter names are read raw: a name may also be a macro's (`Str` in strings.inc).
        if !self.eat_raw(")")? {
            loop {
                let optional =
                    matches!(self.next_raw_kind(), Some(TokenKind::Ident(n)) if &**n == "optional");
                if optional {
                    self.raw()?;
                }
                let (p, _) = self.expect_identifier_name("as a macro parameter")?;
                params.push((p, optional));
                if self.eat_raw(")")? {
                    break;
                }
                // POV-Ray accepts a missing comma here (shapes3.inc has one).
                if !matches!(self.next_raw_kind(), Some(TokenKind::Ident(_)))
                    && !self.eat_raw(",")?
                {
                    let t = self.raw()?;
                    return Err(self.error_at(
                        t.span,
                        format!(
                            "expected `,` between macro parameters, found {}",
                            describe(&t.kind)
                        ),
                    ));
                }
                // A trailing comma is accepted, as POV-Ray does.
                if self.eat_raw(")")? {
                    break;
                }
            }
        }
        let frame = self.frames.last().expect("frame");
        let tokens = frame.tokens.clone();
        let body = frame.pos - usize::from(self.peeked.is_some());
        self.peeked = None;
        if let Some(f) = self.frames.last_mut() {
            f.pos = body;
        }
        let m = MacroDef {
            name: name.clone(),
            params,
            tokens,
            body,
            span: nspan,
        };
        self.skip_to_end(span)?;
        self.macro_names.insert(name.clone());
        self.declare(name, Value::Macro(Rc::new(m)));
        Ok(())
    }

    fn call_macro(&mut self, m: Rc<MacroDef>, span: Span) -> PResult<()> {
        let depth = self
            .frames
            .iter()
            .filter(|f| matches!(f.kind, FrameKind::Macro { .. }))
            .count();
        if depth >= MAX_MACRO_DEPTH {
            return Err(self.error_at(
                span,
                format!(
                    "macro {} nested more than {MAX_MACRO_DEPTH} deep: unbounded recursion?",
                    m.name
                ),
            ));
        }
        // A macro call is work like a loop iteration (a loop of macro calls that
        // never ends must stop as soon as an empty one).
        self.count_iteration(span)?;
        // Arguments.
        let open = self.raw()?;
        if !matches!(open.kind, TokenKind::Punct("(")) {
            return Err(self.error_at(
                open.span,
                format!("expected `(` after macro name {}", m.name),
            ));
        }
        let mut scope: Names<Binding> = Names::default();
        let mut i = 0;
        let closed_empty = self.eat(")")?;
        if !closed_empty {
            loop {
                if i >= m.params.len() {
                    let t = self.peek()?.span;
                    return Err(self.error_at(
                        t,
                        format!(
                            "too many arguments to macro {} (it takes {})",
                            m.name,
                            m.params.len()
                        ),
                    ));
                }
                // An empty argument for an optional parameter.
                if self.peek_is(",")? || self.peek_is(")")? {
                    if !m.params[i].1 {
                        let t = self.peek()?.span;
                        return Err(self.error_at(
                            t,
                            format!("missing argument {} of macro {}", m.params[i].0, m.name),
                        ));
                    }
                } else {
                    let b = self.parse_macro_argument()?;
                    scope.insert(m.params[i].0.clone(), b);
                }
                i += 1;
                if self.eat(")")? {
                    break;
                }
                // POV-Ray's Parse_Comma: the comma may be left out (an object
                // argument then `-y`, as incdemo/shapes.pov writes it).
                self.eat(",")?;
            }
        }
        for (p, optional) in m.params.iter().skip(i) {
            if !optional {
                return Err(self.error_at(span, format!("macro {} needs argument {p}", m.name)));
            }
        }
        self.scopes.push(scope);
        let cond_base = self.conds.len();
        self.frames.push(Frame {
            tokens: m.tokens.clone(),
            pos: m.body,
            kind: FrameKind::Macro {
                scope: self.scopes.len() - 1,
                name: m.name.clone(),
            },
            entered_at: Some(span),
            cond_base,
        });
        Ok(())
    }

    /// An argument: a lone identifier is passed by reference, anything else by value.
    fn parse_macro_argument(&mut self) -> PResult<Binding> {
        let t = self.peek_token()?.clone();
        if let TokenKind::Ident(n) = &t.kind {
            // The raw token after the identifier, in the same frame.
            let lone = self.frames.last().is_some_and(|f| {
                matches!(
                    f.tokens[f.pos].kind,
                    TokenKind::Punct(",") | TokenKind::Punct(")")
                )
            });
            if lone {
                if let Some((scope, name)) = self.find_binding(n) {
                    self.peeked = None;
                    return Ok(Binding::Ref { scope, name });
                }
            }
        }
        Ok(Binding::Value(self.parse_rvalue()?))
    }

    fn include(&mut self, name: &str, span: Span) -> PResult<()> {
        let depth = self
            .frames
            .iter()
            .filter(|f| matches!(f.kind, FrameKind::File { .. }))
            .count();
        if depth >= MAX_INCLUDE_DEPTH {
            return Err(self.error_at(
                span,
                format!("includes nested more than {MAX_INCLUDE_DEPTH} deep"),
            ));
        }
        let Some(path) = self.find_readable(name, span)? else {
            return Err(self.error_at(
                span,
                format!(
                    "cannot find include file \"{name}\" (searched the scene's folder, {}the installed POV-Ray's Library_Path and luz's bundled includes)",
                    if self.options.include_paths.is_empty() { String::new() } else { format!("{}, ", self.options.include_paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")) }
                ),
            ));
        };
        let tokens = if let Some((_, t)) = self.file_tokens.get(&path) {
            t.clone()
        } else {
            let text = match &path {
                p if p.starts_with(BUNDLED_PREFIX) => {
                    crate::includes::bundled(&p.to_string_lossy()[BUNDLED_PREFIX.len()..])
                        .unwrap_or_default()
                        .to_string()
                }
                p if std::fs::metadata(p).is_ok_and(|m| {
                    m.len() > u64::from(u32::MAX)
                        || luz_scene::budget::would_exceed(m.len() as usize * 12)
                }) =>
                {
                    let len = std::fs::metadata(p).map_or(0, |m| m.len()) as usize;
                    return Err(self.error_at(
                        span,
                        luz_scene::budget::refusal(
                            &format!(
                                "include file {} ({}, as tokens)",
                                p.display(),
                                luz_scene::budget::describe(len)
                            ),
                            len.saturating_mul(12),
                        ),
                    ));
                }
                p => match std::fs::read(p) {
                    Ok(b) => String::from_utf8(b)
                        .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned()),
                    Err(e) => {
                        return Err(self.error_at(
                            span,
                            format!("cannot read include file {}: {e}", p.display()),
                        ))
                    }
                },
            };
            let id = self.sources.add(path.clone(), text);
            let toks = match tokenize(id, &self.sources.file(id).text) {
                Ok(t) => Rc::new(t),
                Err(e) => {
                    let mut err = self.error_at(e.span, e.message);
                    err.0
                        .chain
                        .push((format!("file {} included", path.display()), span));
                    return Err(err);
                }
            };
            self.file_tokens.insert(path.clone(), (id, toks.clone()));
            toks
        };
        self.scopes.push(Names::default());
        let cond_base = self.conds.len();
        self.frames.push(Frame {
            tokens,
            pos: 0,
            kind: FrameKind::File {
                scope: self.scopes.len() - 1,
            },
            entered_at: Some(span),
            cond_base,
        });
        Ok(())
    }

    /// A data file (a mesh, an image) searched like an include file; an error
    /// (at `span`) when it lies outside the folders the scene may read.
    pub(crate) fn find_file(&self, name: &str, span: Span) -> PResult<Option<PathBuf>> {
        Ok(self
            .find_readable(name, span)?
            .filter(|p| !p.starts_with(BUNDLED_PREFIX)))
    }

    /// [`Parser::find_include`], refusing (with an error at `span` that names the
    /// rule, and nothing of the file) what lies outside the readable folders.
    fn find_readable(&self, name: &str, span: Span) -> PResult<Option<PathBuf>> {
        self.find_readable_with(name, span, false)
    }

    /// A font file for `text`, found as an include is: a link to it that sits in
    /// an allowed folder may lead elsewhere (Debian links POV-Ray's fonts into its
    /// include folder from the system's font folder). Only fonts: a link shipped
    /// with a scene cannot make `#include` or an image read outside the rule.
    pub(crate) fn find_font(&self, name: &str, span: Span) -> PResult<Option<PathBuf>> {
        Ok(self
            .find_readable_with(name, span, true)?
            .filter(|p| !p.starts_with(BUNDLED_PREFIX)))
    }

    fn find_readable_with(
        &self,
        name: &str,
        span: Span,
        follow_links: bool,
    ) -> PResult<Option<PathBuf>> {
        let Some(path) = self.find_include(name) else {
            return Ok(None);
        };
        if self.options.read_anywhere || path.starts_with(BUNDLED_PREFIX) {
            return Ok(Some(path));
        }
        let under = |c: &Path| self.read_roots.iter().any(|r| c.starts_with(r));
        let inside = std::fs::canonicalize(&path).is_ok_and(|c| under(&c))
            || (follow_links
                && path.is_symlink()
                && path
                    .parent()
                    .and_then(|d| std::fs::canonicalize(d).ok())
                    .is_some_and(|d| under(&d)));
        if !inside {
            return Err(self.error_at(
                span,
                format!(
                    "refusing to read {}: a scene may read only under its own folder, the include and library paths, and folders given with --allow-read DIR",
                    crate::source::printable(&path.display().to_string(), false)
                ),
            ));
        }
        Ok(Some(path))
    }

    /// The canonical folders the scene may read under.
    fn read_roots(&self) -> Vec<PathBuf> {
        let mut roots = vec![self.scene_dir.clone()];
        roots.extend(self.options.include_paths.iter().cloned());
        roots.extend(crate::includes::installed_library_paths());
        roots.extend(self.options.allow_read.iter().cloned());
        // The header the user named on the command line.
        if let Some(h) = &self.options.include_header {
            if let Some(d) = Path::new(h).parent().filter(|_| Path::new(h).is_absolute()) {
                roots.push(d.to_path_buf());
            }
        }
        roots
            .iter()
            .map(|r| {
                let r = if r.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    r
                };
                std::fs::canonicalize(r).unwrap_or_else(|_| r.to_path_buf())
            })
            .collect()
    }

    fn find_include(&self, name: &str) -> Option<PathBuf> {
        let p = Path::new(name);
        if p.is_absolute() {
            return p.is_file().then(|| p.to_path_buf());
        }
        // The folder of the including file first, then the scene's.
        let mut dirs: Vec<PathBuf> = Vec::new();
        if let Some(f) = self.frames.last() {
            if let Some(t) = f.tokens.first() {
                if let Some(d) = self.sources.file(t.span.file).path.parent() {
                    dirs.push(d.to_path_buf());
                }
            }
        }
        dirs.push(self.scene_dir.clone());
        dirs.extend(self.options.include_paths.iter().cloned());
        dirs.extend(crate::includes::installed_library_paths());
        for d in dirs {
            let c = d.join(p);
            if c.is_file() {
                return Some(c);
            }
        }
        if crate::includes::bundled(name).is_some() {
            return Some(PathBuf::from(format!("{BUNDLED_PREFIX}{name}")));
        }
        None
    }
}

/// Paths of luz's own bundled includes start with this.
pub(crate) const BUNDLED_PREFIX: &str = "<luz>/";

/// A token described for messages.
pub(crate) fn describe(k: &TokenKind) -> String {
    match k {
        TokenKind::Ident(n) => format!("`{n}`"),
        TokenKind::Number(v) => format!("the number {v}"),
        TokenKind::Str(s) => format!("the string \"{s}\""),
        TokenKind::Punct(p) => format!("`{p}`"),
        TokenKind::Directive(d) => format!("`#{d}`"),
        TokenKind::Eof => "the end of the file".to_string(),
    }
}
