//! Parsing `(define (problem ...) ...)`.

use super::cursor::{Frame, Parser, abbreviate};
use crate::ast::{InitEntry, Metric, NumExpr, Optimization, Problem};
use crate::diagnostic::{Diagnostic, DiagnosticKind};

const PROBLEM_SECTIONS: &[&str] =
    &[":domain", ":requirements", ":objects", ":init", ":goal", ":metric"];

impl<'s> Parser<'s> {
    pub(crate) fn problem(&mut self) -> Problem {
        let (open, name) = self.define_header("problem");
        let mut p = Problem { name, ..Problem::default() };
        let mut seen: Vec<&'static str> = Vec::new();
        let mut domain_seen = false;
        loop {
            if self.at_end() {
                if self.extra_close_in_define() {
                    continue;
                }
                break;
            }
            if !self.at_open() {
                let span = self.here();
                let text = self.peek_word().unwrap_or("");
                let message = format!(
                    "unexpected `{}` in the problem: expected a section like `(:init ...)`",
                    abbreviate(text)
                );
                self.error(DiagnosticKind::UnexpectedToken, span, message);
                self.bump();
                continue;
            }
            let head = self.peek_head().unwrap_or("");
            let section =
                match PROBLEM_SECTIONS.iter().copied().find(|s| s.eq_ignore_ascii_case(head)) {
                    Some(s) => s,
                    None => match self.unknown_section(head, "problem", PROBLEM_SECTIONS) {
                        Some(s) => s,
                        None => continue,
                    },
                };
            let head_span = self.peek_at(1).map_or(self.here(), |t| t.span);
            if seen.contains(&section) {
                self.error(
                    DiagnosticKind::DuplicateSection,
                    head_span,
                    format!("`({section}` is given twice; its entries are merged"),
                );
            } else {
                seen.push(section);
            }
            let sec_open = self.open(Frame::Section).unwrap_or(head_span);
            if self.too_deep() {
                continue;
            }
            self.bump(); // the keyword
            match section {
                ":domain" => {
                    if let Some(n) = self.name("the domain name") {
                        p.domain = n;
                        domain_seen = true;
                    }
                    self.skip_rest("after the domain name");
                }
                ":requirements" => {
                    let reqs = self.requirements();
                    p.requirements.extend(reqs);
                }
                ":objects" => {
                    let objs = self.typed_list(false, "an object name");
                    p.objects.extend(objs);
                }
                ":init" => self.init(&mut p),
                ":goal" => {
                    if self.at_end() {
                        if !self.recovering() {
                            self.error(
                                DiagnosticKind::UnexpectedToken,
                                head_span,
                                "`(:goal` is empty",
                            );
                        }
                    } else {
                        p.goal = Some(self.condition());
                    }
                    self.skip_rest("after the goal condition (wrap several in `(and ...)`)");
                }
                _ => {
                    let m = self.metric(sec_open);
                    if m.is_some() {
                        p.metric = m;
                    }
                }
            }
            let end = self.close();
            if section == ":metric"
                && let Some(m) = p.metric.as_mut()
            {
                m.span = sec_open.to(end);
            }
        }
        let end = self.close();
        p.span = open.to(end);
        if !domain_seen && !p.name.text.is_empty() {
            let d = Diagnostic::error(
                DiagnosticKind::UnexpectedToken,
                self.loc(p.name.span),
                "the problem does not say its domain: add `(:domain NAME)`",
            );
            self.push(d);
        }
        if p.goal.is_none() && !p.name.text.is_empty() && !seen.contains(&":goal") {
            let d = Diagnostic::error(
                DiagnosticKind::UnexpectedToken,
                self.loc(p.name.span),
                "the problem has no `(:goal ...)`",
            );
            self.push(d);
        }
        p
    }

    fn init(&mut self, p: &mut Problem) {
        while !self.at_end() {
            if let Some(atom) = self.plain_fact() {
                p.init.push(InitEntry::Atom(atom));
                continue;
            }
            let Some(open) = self.open(Frame::List) else {
                let span = self.here();
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("expected an initial fact like `(on a b)`, found {found}"),
                );
                self.bump();
                continue;
            };
            if self.too_deep() {
                continue;
            }
            // Facts are most of a problem: only words that may be keywords are lowered.
            let word = self.peek_word().unwrap_or("");
            let maybe_keyword = word.len() <= 6
                && matches!(
                    word.as_bytes().first(),
                    Some(
                        b'n' | b'N'
                            | b'='
                            | b'a'
                            | b'A'
                            | b'o'
                            | b'O'
                            | b'f'
                            | b'F'
                            | b'e'
                            | b'E'
                            | b'w'
                            | b'W'
                    )
                );
            let head_lower = super::cursor::Lower::new(if maybe_keyword { word } else { "" });
            let head = head_lower.as_str();
            match head {
                "not" => {
                    self.bump();
                    let atom = self.atom("the negated fact");
                    self.skip_rest("after the negated fact");
                    let end = self.close();
                    if let Some(a) = atom {
                        p.init.push(InitEntry::Not(a, open.to(end)));
                    } else {
                        p.init.push(InitEntry::Error(open.to(end)));
                    }
                }
                "=" => {
                    self.bump();
                    let fluent = self.atom("the function term, like `(total-cost)`");
                    let value = self.num_expr();
                    self.skip_rest("after the value");
                    let end = self.close();
                    match (fluent, value) {
                        (Some(f), v @ NumExpr::Number(..)) => {
                            p.init.push(InitEntry::Assign(f, v, open.to(end)))
                        }
                        (Some(_), NumExpr::Error(_)) | (None, _) => {
                            p.init.push(InitEntry::Error(open.to(end)))
                        }
                        (Some(f), v) => {
                            self.error(
                                DiagnosticKind::UnexpectedToken,
                                v.span(),
                                "an initial value must be a number",
                            );
                            p.init.push(InitEntry::Assign(
                                f,
                                NumExpr::Error(v.span()),
                                open.to(end),
                            ));
                        }
                    }
                }
                "and" | "or" | "forall" | "exists" | "when" => {
                    let span = self.here();
                    self.error(
                        DiagnosticKind::UnexpectedToken,
                        span,
                        format!(
                            "`({head}` cannot stand in `(:init`: list the true facts one by one"
                        ),
                    );
                    self.skip_rest_quiet();
                    let end = self.close();
                    p.init.push(InitEntry::Error(open.to(end)));
                }
                "at" if self.peek_at(1).is_some_and(|t| {
                    t.kind == crate::lexer::TokenKind::Word
                        && super::expr::is_number(self.text_of(t.span))
                }) =>
                {
                    let span = self.here();
                    self.error(
                        DiagnosticKind::UnsupportedConstruct,
                        span,
                        "timed initial literals `(at TIME fact)` are not supported",
                    );
                    self.skip_rest_quiet();
                    let end = self.close();
                    p.init.push(InitEntry::Error(open.to(end)));
                }
                _ => {
                    let atom = self.init_atom_rest(open);
                    p.init.push(atom);
                }
            }
        }
    }

    /// A fact after its `(`: name and terms, then `)`.
    fn init_atom_rest(&mut self, open: crate::span::Span) -> InitEntry {
        match self.atom_after_open(open) {
            Some(a) => InitEntry::Atom(a),
            None => InitEntry::Error(open.to(self.prev_span())),
        }
    }

    /// The fast path for the usual fact `(pred obj ...)`: read whole, without opening a
    /// frame. Anything else (keywords, nested lists, errors) goes the general way.
    fn plain_fact(&mut self) -> Option<crate::ast::Atom> {
        if !self.at_open() {
            return None;
        }
        let n = self.plain_atom_len(1)?;
        let head = self.word_at(1);
        let special = ["not", "=", "and", "or", "forall", "exists", "when", "at"];
        if head.len() <= 6 && special.iter().any(|k| k.eq_ignore_ascii_case(head)) {
            return None;
        }
        let (pred, args) = self.build_plain_atom(1, n);
        let open = self.here();
        self.skip_tokens(n + 1);
        let close = self.here();
        self.skip_tokens(1);
        Some(crate::ast::Atom { pred, args, span: open.to(close) })
    }

    fn metric(&mut self, open: crate::span::Span) -> Option<Metric> {
        let direction = match self
            .peek_word()
            .map(super::cursor::Lower::new)
            .as_ref()
            .map(super::cursor::Lower::as_str)
        {
            Some("minimize") => Optimization::Minimize,
            Some("maximize") => Optimization::Maximize,
            _ => {
                let span = self.here();
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("expected `minimize` or `maximize` after `:metric`, found {found}"),
                );
                self.skip_rest("in the metric");
                return None;
            }
        };
        self.bump();
        let expr = self.num_expr();
        self.skip_rest("after the metric expression");
        Some(Metric { direction, expr, span: open })
    }
}
