//! The parser's cursor over tokens: the open-list stack, recovery rules and diagnostics.

use crate::ast::Name;
use crate::diagnostic::{Diagnostic, DiagnosticKind, FileRole, Location};
use crate::lexer::{Lexer, Token, TokenKind};
use crate::span::{LineIndex, Span};

/// Lists nested deeper than this are skipped with a diagnostic (no stack overflow).
const MAX_DEPTH: usize = 200;

/// Tokens always lexed ahead of the cursor (what `peek_at` may ask for).
const LOOKAHEAD: usize = 4;
/// Tokens kept behind the cursor (for `prev_span` and `back_one`).
const HISTORY: usize = 16;
/// Tokens the window may grow to before old ones are dropped.
const WINDOW: usize = 4096;
/// Tokens lexed at a time.
const BATCH: usize = 512;

/// Keywords that open a top-level section of a domain or problem.
pub(crate) const SECTIONS: &[&str] = &[
    ":requirements",
    ":types",
    ":constants",
    ":predicates",
    ":functions",
    ":action",
    ":durative-action",
    ":derived",
    ":constraints",
    ":domain",
    ":objects",
    ":init",
    ":goal",
    ":metric",
];

/// Keywords inside an `(:action ...)`.
pub(crate) const ACTION_KEYWORDS: &[&str] = &[":parameters", ":precondition", ":effect"];

/// What kind of list a stack frame is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Frame {
    /// `(define ...`
    Define,
    /// `(:section ...` (not an action).
    Section,
    /// `(:action ...`
    Action,
    /// Any other list.
    List,
}

#[derive(Clone, Copy, Debug)]
struct Open {
    frame: Frame,
    /// The `(`.
    span: Span,
    /// The token after `(`, if a word (for messages like "`(and` opened at 3:5").
    head: Option<Span>,
    /// For `(:action NAME`-like lists, the word after the keyword.
    name: Option<Span>,
}

pub(crate) struct Parser<'s> {
    pub(crate) text: &'s str,
    /// Built on the first diagnostic: most texts have none.
    lines: std::cell::OnceCell<LineIndex<'s>>,
    pub(crate) file: FileRole,
    /// A window of tokens: `toks[0]` is token number `base`. Tokens are lexed on demand
    /// and old ones dropped, so the window stays small (and in cache) for any text size.
    toks: Vec<Token>,
    base: usize,
    lexer: Lexer<'s>,
    pos: usize,
    diags: Vec<Diagnostic>,
    stack: Vec<Open>,
    /// Token index where a missing `)` was reported; enclosing lists close there silently.
    recovering_at: Option<usize>,
    eof_reported: bool,
    too_deep_reported: bool,
}

impl<'s> Parser<'s> {
    pub(crate) fn new(text: &'s str, file: FileRole) -> Parser<'s> {
        let mut p = Parser {
            text,
            lines: std::cell::OnceCell::new(),
            file,
            toks: Vec::with_capacity(WINDOW + 2 * BATCH),
            base: 0,
            lexer: Lexer::new(text),
            pos: 0,
            diags: Vec::new(),
            stack: Vec::new(),
            recovering_at: None,
            eof_reported: false,
            too_deep_reported: false,
        };
        p.ensure(LOOKAHEAD);
        p
    }

    /// Makes sure the tokens up to `abs` are lexed (unless the text ends first).
    fn ensure(&mut self, abs: usize) {
        while self.base + self.toks.len() <= abs {
            if self.lexer.fill(&mut self.toks, BATCH) == 0 {
                return;
            }
        }
    }

    /// Moves the cursor, keeping `LOOKAHEAD` tokens ahead lexed and the window small.
    #[inline]
    fn set_pos(&mut self, pos: usize) {
        self.pos = pos;
        if pos - self.base > WINDOW {
            let keep_from = pos - HISTORY;
            self.toks.drain(..keep_from - self.base);
            self.base = keep_from;
        }
        if self.base + self.toks.len() <= pos + LOOKAHEAD {
            self.ensure(pos + LOOKAHEAD);
        }
    }

    /// Steps back one token (recovery re-reads a keyword).
    pub(crate) fn back_one(&mut self) {
        if self.pos > self.base {
            self.pos -= 1;
        }
    }

    #[inline]
    fn tok(&self, abs: usize) -> Option<Token> {
        self.toks.get(abs.checked_sub(self.base)?).copied()
    }

    pub(crate) fn finish(mut self) -> Vec<Diagnostic> {
        crate::diagnostic::sort_diagnostics(&mut self.diags);
        self.diags
    }

    // Diagnostics.

    pub(crate) fn lines(&self) -> &LineIndex<'s> {
        self.lines.get_or_init(|| LineIndex::new(self.text))
    }

    pub(crate) fn loc(&self, span: Span) -> Location {
        Location::new(self.file, self.lines(), span)
    }

    pub(crate) fn push(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    pub(crate) fn error(&mut self, kind: DiagnosticKind, span: Span, message: impl Into<String>) {
        let d = Diagnostic::error(kind, self.loc(span), message);
        self.diags.push(d);
    }

    /// Whether the cursor stands where a missing `)` was already reported: messages about
    /// what the unfinished list lacks would only repeat that.
    pub(crate) fn recovering(&self) -> bool {
        self.recovering_at == Some(self.pos) || (self.at_eof() && self.eof_reported)
    }

    // Tokens.

    pub(crate) fn peek(&self) -> Option<Token> {
        self.tok(self.pos)
    }

    /// The token `ahead` places after the cursor (`ahead` at most `LOOKAHEAD`).
    pub(crate) fn peek_at(&self, ahead: usize) -> Option<Token> {
        debug_assert!(ahead <= LOOKAHEAD);
        self.tok(self.pos + ahead)
    }

    pub(crate) fn text_of(&self, span: Span) -> &'s str {
        &self.text[span.range()]
    }

    /// The text of the word at the cursor, if the next token is a word.
    pub(crate) fn peek_word(&self) -> Option<&'s str> {
        match self.peek() {
            Some(t) if t.kind == TokenKind::Word => Some(self.text_of(t.span)),
            _ => None,
        }
    }

    /// The head word of the list at the cursor, if the next tokens are `(` and a word.
    pub(crate) fn peek_head(&self) -> Option<&'s str> {
        match (self.peek(), self.peek_at(1)) {
            (Some(o), Some(w)) if o.kind == TokenKind::Open && w.kind == TokenKind::Word => {
                Some(self.text_of(w.span))
            }
            _ => None,
        }
    }

    /// Looks ahead, without consuming, at an atom's body starting `offset` tokens after the
    /// cursor: how many plain words (a predicate, then names or variables) come before a
    /// `)`, or `None` if anything else does.
    pub(crate) fn plain_atom_len(&mut self, offset: usize) -> Option<usize> {
        let mut n = 0;
        loop {
            let abs = self.pos + offset + n;
            if abs >= self.base + self.toks.len() {
                self.ensure(abs);
            }
            let t = self.tok(abs)?;
            match t.kind {
                TokenKind::Close => return (n > 0).then_some(n),
                TokenKind::Open => return None,
                TokenKind::Word => {
                    let w = &self.text.as_bytes()[t.span.range()];
                    if w[0] == b':' || w == b"-" || w == b"?" || (n == 0 && w[0] == b'?') {
                        return None;
                    }
                    n += 1;
                }
            }
        }
    }

    /// The text of the word `offset` tokens after the cursor (lexed already).
    pub(crate) fn word_at(&self, offset: usize) -> &'s str {
        self.tok(self.pos + offset).map_or("", |t| self.text_of(t.span))
    }

    /// Builds the atom whose `n` plain words start `offset` tokens after the cursor (checked
    /// by [`Parser::plain_atom_len`]), without consuming them.
    pub(crate) fn build_plain_atom(
        &self,
        offset: usize,
        n: usize,
    ) -> (Name, Box<[crate::ast::Term]>) {
        use crate::ast::Term;
        let start = self.pos + offset - self.base;
        let toks = &self.toks[start..start + n];
        let pred = Name::from_source(&self.text[toks[0].span.range()], toks[0].span);
        let args: Box<[Term]> = toks[1..]
            .iter()
            .map(|t| {
                let w = &self.text[t.span.range()];
                match w.strip_prefix('?') {
                    Some(v) => Term::Var(Name::from_source(v, t.span)),
                    None => Term::Const(Name::from_source(w, t.span)),
                }
            })
            .collect();
        (pred, args)
    }

    /// Consumes `n` tokens.
    pub(crate) fn skip_tokens(&mut self, n: usize) {
        self.set_pos(self.pos + n);
    }

    pub(crate) fn at_open(&self) -> bool {
        matches!(self.peek(), Some(t) if t.kind == TokenKind::Open)
    }

    pub(crate) fn at_close_token(&self) -> bool {
        matches!(self.peek(), Some(t) if t.kind == TokenKind::Close)
    }

    pub(crate) fn at_eof(&self) -> bool {
        self.tok(self.pos).is_none()
    }

    /// The span of the token at the cursor, or the empty span at the end of the text.
    pub(crate) fn here(&self) -> Span {
        self.peek().map_or(Span::at(self.text.len()), |t| t.span)
    }

    /// The span of the last token consumed.
    pub(crate) fn prev_span(&self) -> Span {
        match self.pos.checked_sub(1).and_then(|i| self.tok(i)) {
            Some(t) => t.span,
            None => Span::at(0),
        }
    }

    pub(crate) fn bump(&mut self) -> Option<Token> {
        let t = self.peek();
        if t.is_some() {
            self.set_pos(self.pos + 1);
        }
        t
    }

    /// Whether the next tokens start a top-level section `(:keyword`.
    pub(crate) fn at_section_start(&self) -> bool {
        match self.peek_head() {
            Some(w) => w.starts_with(':') && SECTIONS.iter().any(|s| s.eq_ignore_ascii_case(w)),
            None => false,
        }
    }

    fn at_action_keyword(&self) -> bool {
        match self.peek_word() {
            Some(w) => {
                w.starts_with(':') && ACTION_KEYWORDS.iter().any(|k| k.eq_ignore_ascii_case(w))
            }
            None => false,
        }
    }

    /// Whether the list being read ends here: at its `)`, at the end of the text, or where
    /// a construct begins that cannot stand inside it (then a `)` is missing).
    pub(crate) fn at_end(&self) -> bool {
        if self.at_eof() || self.at_close_token() {
            return true;
        }
        let depth = self.stack.len();
        if depth >= 2 && self.at_section_start() {
            return true;
        }
        if depth >= 3 && self.stack[1].frame == Frame::Action && self.at_action_keyword() {
            return true;
        }
        false
    }

    // Lists.

    /// Consumes a `(` and opens a frame. Returns its span, or `None` (nothing consumed) if
    /// the next token is not `(`.
    pub(crate) fn open(&mut self, frame: Frame) -> Option<Span> {
        let t = self.peek()?;
        if t.kind != TokenKind::Open {
            return None;
        }
        self.set_pos(self.pos + 1);
        let head = match self.peek() {
            Some(w) if w.kind == TokenKind::Word => Some(w.span),
            _ => None,
        };
        let name = match (head, self.peek_at(1)) {
            (Some(h), Some(n)) if n.kind == TokenKind::Word && self.text_of(h).starts_with(':') => {
                Some(n.span)
            }
            _ => None,
        };
        self.stack.push(Open { frame, span: t.span, head, name });
        Some(t.span)
    }

    /// Whether the list just opened is nested too deep to be read; if so it is skipped (flat,
    /// without recursion) and closed, with one diagnostic.
    pub(crate) fn too_deep(&mut self) -> bool {
        if self.stack.len() <= MAX_DEPTH {
            return false;
        }
        if !self.too_deep_reported {
            self.too_deep_reported = true;
            let span = self.stack.last().map_or(self.here(), |o| o.span);
            self.error(
                DiagnosticKind::TooDeep,
                span,
                format!("lists nested more than {MAX_DEPTH} deep; the rest of this one is skipped"),
            );
        }
        let mut depth = 1usize;
        while let Some(t) = self.bump() {
            match t.kind {
                TokenKind::Open => depth += 1,
                TokenKind::Close => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                TokenKind::Word => {}
            }
        }
        self.stack.pop();
        true
    }

    fn describe(&self, open: &Open) -> String {
        let at = self.lines().line_col(open.span.start);
        match (open.head, open.name) {
            (Some(h), Some(n)) => {
                format!("`({} {}` opened at {at}", self.text_of(h), self.text_of(n))
            }
            (Some(h), None) => format!("`({}` opened at {at}", self.text_of(h)),
            _ => format!("`(` opened at {at}"),
        }
    }

    /// Closes the innermost frame: consumes its `)` or reports it missing. Returns the span
    /// of the whole list.
    pub(crate) fn close(&mut self) -> Span {
        let Some(open) = self.stack.pop() else { return self.here() };
        if let Some(t) = self.peek().filter(|t| t.kind == TokenKind::Close) {
            self.set_pos(self.pos + 1);
            return open.span.to(t.span);
        }
        let end = self.prev_span();
        let whole = open.span.to(end);
        if self.at_eof() {
            if !self.eof_reported {
                self.eof_reported = true;
                let mut message = format!("missing `)`: {} is not closed", self.describe(&open));
                let outer: Vec<String> =
                    self.stack.iter().rev().map(|o| self.describe(o)).collect();
                if !outer.is_empty() {
                    message.push_str(&format!(" (nor are {})", outer.join(", ")));
                }
                message.push_str(" when the text ends");
                let hint = if self.stack.is_empty() && open.frame == Frame::Define {
                    "every section is closed, so the `)` that closes the `(define` is probably the one \
                     missing: add it at the end of the text"
                        .to_string()
                } else {
                    "add the missing `)` where the list should end".to_string()
                };
                let d =
                    Diagnostic::error(DiagnosticKind::UnclosedParen, self.loc(open.span), message)
                        .with_label("this `(` has no matching `)`")
                        .with_hint(hint);
                self.diags.push(d);
            }
            return whole;
        }
        if self.recovering_at != Some(self.pos) {
            self.recovering_at = Some(self.pos);
            let next = self.here();
            let what = if self.at_open() {
                let head = self.peek_head().unwrap_or("");
                match self.peek_at(2) {
                    Some(n) if n.kind == TokenKind::Word && head.starts_with(':') => {
                        format!("`({head} {}`", self.text_of(n.span))
                    }
                    _ => format!("`({head}`"),
                }
            } else {
                format!("`{}`", self.text_of(next))
            };
            let next_at = self.lines().line_col(next.start);
            let message = format!(
                "missing `)`: {} is still open where {what} begins at {next_at}",
                self.describe(&open)
            );
            let d = Diagnostic::error(DiagnosticKind::UnclosedParen, self.loc(open.span), message)
                .with_label("this `(` is not closed")
                .with_hint(format!("add a `)` before {what}"))
                .with_note(self.loc(next), format!("{what} cannot stand inside that list"));
            self.diags.push(d);
        }
        whole
    }

    /// Reopens a frame (recovery: more of a list that a stray `)` closed early).
    pub(crate) fn reopen(&mut self, frame: Frame, span: Span) {
        self.stack.push(Open { frame, span, head: None, name: None });
    }

    /// Skips one item: a word, or a whole list.
    pub(crate) fn skip_item(&mut self) {
        if self.open(Frame::List).is_some() {
            if self.too_deep() {
                return;
            }
            while !self.at_end() {
                self.skip_item();
            }
            self.close();
        } else {
            self.bump();
        }
    }

    /// Skips every item up to the end of the current list without a diagnostic (one was
    /// already given).
    pub(crate) fn skip_rest_quiet(&mut self) {
        while !self.at_end() {
            self.skip_item();
        }
    }

    /// Reports every item up to the end of the current list as unexpected (one diagnostic)
    /// and skips them.
    pub(crate) fn skip_rest(&mut self, context: &str) {
        if self.at_end() {
            return;
        }
        let start = self.here();
        let mut end = start;
        while !self.at_end() {
            self.skip_item();
            end = self.prev_span();
        }
        let text = self.text_of(start.to(end));
        let shown = abbreviate(text);
        self.error(
            DiagnosticKind::UnexpectedToken,
            start.to(end),
            format!("unexpected `{shown}` {context}"),
        );
    }

    // Words.

    /// Consumes a word and returns it with its span.
    pub(crate) fn word(&mut self) -> Option<(&'s str, Span)> {
        let t = self.peek()?;
        if t.kind != TokenKind::Word {
            return None;
        }
        self.set_pos(self.pos + 1);
        Some((self.text_of(t.span), t.span))
    }

    /// Consumes the keyword `kw` (case-insensitive) if it is next.
    pub(crate) fn eat_keyword(&mut self, kw: &str) -> bool {
        match self.peek_word() {
            Some(w) if w.eq_ignore_ascii_case(kw) => {
                self.set_pos(self.pos + 1);
                true
            }
            _ => false,
        }
    }

    /// Reads a plain name (not a variable, keyword or `-`); reports what was found instead.
    pub(crate) fn name(&mut self, what: &str) -> Option<Name> {
        if self.at_end() {
            if !self.recovering() {
                let span = self.here();
                self.error(
                    DiagnosticKind::ExpectedName,
                    span,
                    format!("expected {what}, found {}", self.found()),
                );
            }
            return None;
        }
        if self.at_open() {
            let span = self.here();
            self.error(DiagnosticKind::ExpectedName, span, format!("expected {what}, found a `(`"));
            self.skip_item();
            return None;
        }
        let (text, span) = self.word()?;
        if let Some(problem) = name_problem(text) {
            self.error(
                DiagnosticKind::ExpectedName,
                span,
                format!("expected {what}, found `{text}` ({problem})"),
            );
            return None;
        }
        Some(Name::from_source(text, span))
    }

    /// Describes the token at the cursor for "expected X, found Y" messages.
    pub(crate) fn found(&self) -> String {
        match self.peek() {
            None => "the end of the text".to_string(),
            Some(t) => match t.kind {
                TokenKind::Close => "`)`".to_string(),
                TokenKind::Open => match self.peek_head() {
                    Some(h) => format!("`({h}`"),
                    None => "`(`".to_string(),
                },
                TokenKind::Word => format!("`{}`", abbreviate(self.text_of(t.span))),
            },
        }
    }
}

/// Why a word cannot be a name, if it cannot.
pub(crate) fn name_problem(text: &str) -> Option<&'static str> {
    if text.starts_with('?') {
        Some("a variable")
    } else if text.starts_with(':') {
        Some("a keyword")
    } else if text == "-" {
        Some("the type separator")
    } else {
        None
    }
}

/// Shortens a text for a message: its first line, at most 40 characters.
pub(crate) fn abbreviate(text: &str) -> String {
    let first = text.lines().next().unwrap_or("");
    let mut out: String = first.chars().take(40).collect();
    if out.len() < text.len() {
        out.push_str(" ...");
    }
    out
}

/// A keyword-sized word, lowercased on the stack (longer words become empty: no keyword is
/// that long).
pub(crate) struct Lower {
    buf: [u8; 16],
    len: usize,
}

impl Lower {
    pub(crate) fn new(word: &str) -> Lower {
        let mut buf = [0u8; 16];
        let bytes = word.as_bytes();
        if bytes.len() > buf.len() {
            return Lower { buf, len: 0 };
        }
        for (d, s) in buf.iter_mut().zip(bytes) {
            *d = s.to_ascii_lowercase();
        }
        Lower { buf, len: bytes.len() }
    }

    pub(crate) fn as_str(&self) -> &str {
        std::str::from_utf8(&self.buf[..self.len]).unwrap_or("")
    }
}
