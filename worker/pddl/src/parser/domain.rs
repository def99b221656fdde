//! Parsing `(define (domain ...) ...)` and the file-level structure shared with problems.

use super::PddlFile;
use super::cursor::{Frame, Parser, SECTIONS, abbreviate};
use crate::ast::{Action, Derived, Domain, FunctionDecl, Name, PredicateDecl, Problem, TypeDecl};
use crate::diagnostic::{Diagnostic, DiagnosticKind};
use crate::span::Span;
use crate::suggest::did_you_mean;

/// The requirement flags PDDL 3.1 knows (Fast Downward accepts the same set).
pub(crate) const REQUIREMENTS: &[&str] = &[
    "strips",
    "typing",
    "negative-preconditions",
    "disjunctive-preconditions",
    "equality",
    "existential-preconditions",
    "universal-preconditions",
    "quantified-preconditions",
    "conditional-effects",
    "fluents",
    "numeric-fluents",
    "object-fluents",
    "adl",
    "durative-actions",
    "duration-inequalities",
    "continuous-effects",
    "derived-predicates",
    "timed-initial-literals",
    "preferences",
    "constraints",
    "action-costs",
];

const DOMAIN_SECTIONS: &[&str] =
    &[":requirements", ":types", ":constants", ":predicates", ":functions", ":action", ":derived"];

/// Which kind of definition a `(define (KIND name))` header announces.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum DefineKind {
    Domain,
    Problem,
}

impl<'s> Parser<'s> {
    /// A file that must hold one domain.
    pub(crate) fn domain_file(&mut self) -> Domain {
        let file = self.definitions(Some(DefineKind::Domain));
        file.domain.unwrap_or_default()
    }

    /// A file that must hold one problem.
    pub(crate) fn problem_file(&mut self) -> Problem {
        let file = self.definitions(Some(DefineKind::Problem));
        file.problem.unwrap_or_default()
    }

    /// A file holding a domain, a problem, or one of each.
    pub(crate) fn any_file(&mut self) -> PddlFile {
        self.definitions(None)
    }

    /// Every `(define ...)` form of the text.
    pub(crate) fn all_definitions(&mut self) -> Vec<super::Definition> {
        let mut out = Vec::new();
        while !self.at_eof() {
            if !self.at_open()
                || !self.peek_head().is_some_and(|h| h.eq_ignore_ascii_case("define"))
            {
                self.stray_top_level(!out.is_empty(), None);
                continue;
            }
            match self.peek_define_kind() {
                Some(DefineKind::Problem) => out.push(super::Definition::Problem(self.problem())),
                _ => out.push(super::Definition::Domain(self.domain())),
            }
        }
        out
    }

    /// Reads `(define ...)` forms until the end of the text. `want` restricts what may appear.
    fn definitions(&mut self, want: Option<DefineKind>) -> PddlFile {
        let mut file = PddlFile::default();
        let mut seen_any = false;
        while !self.at_eof() {
            if !self.at_open()
                || !self.peek_head().is_some_and(|h| h.eq_ignore_ascii_case("define"))
            {
                self.stray_top_level(seen_any, want);
                continue;
            }
            let kind = self.peek_define_kind();
            let allowed = match (want, kind) {
                (None, _) => true,
                (Some(w), Some(k)) => w == k,
                (Some(_), None) => true,
            };
            if !allowed
                || (kind == Some(DefineKind::Domain) && file.domain.is_some())
                || (kind == Some(DefineKind::Problem) && file.problem.is_some())
            {
                let span = self.here();
                let what = match kind {
                    Some(DefineKind::Domain) => "a domain",
                    _ => "a problem",
                };
                let message = if seen_any {
                    format!("{what} definition follows; this file should hold only one definition")
                } else {
                    format!("expected {}, found {what} definition", expected_what(want))
                };
                self.error(DiagnosticKind::TrailingText, span, message);
                self.skip_item();
                continue;
            }
            seen_any = true;
            match kind {
                Some(DefineKind::Problem) => file.problem = Some(self.problem()),
                _ => {
                    let domain = self.domain();
                    file.domain = Some(domain);
                }
            }
        }
        if !seen_any {
            let span = Span::at(self.text.len());
            self.error(
                DiagnosticKind::EmptyInput,
                span,
                format!("expected {}, but the text holds no `(define ...)`", expected_what(want)),
            );
        }
        file
    }

    /// Text at the top level that is not a `(define`.
    fn stray_top_level(&mut self, seen_any: bool, want: Option<DefineKind>) {
        let start = self.here();
        if self.at_close_token() {
            self.bump();
            let message = if seen_any {
                "extra `)` after the end of the definition"
            } else {
                "`)` with no matching `(`"
            };
            self.error(DiagnosticKind::ExtraCloseParen, start, message);
            return;
        }
        if seen_any && self.at_section_start() {
            // `(define ...) (:action ...)`: a `)` too many ended the definition early.
            self.skip_item();
            let end = self.prev_span();
            self.error(
                DiagnosticKind::ExtraCloseParen,
                start.to(end),
                "this section comes after the end of the definition: a `)` too many before it \
                 closed the `(define` early",
            );
            return;
        }
        self.skip_item();
        // Take the whole run of stray text up to the next `(define` as one diagnostic.
        while !self.at_eof() && !self.at_define() {
            self.skip_item();
        }
        let end = self.prev_span();
        let text = abbreviate(self.text_of(start.to(end)));
        let message = if seen_any {
            format!("unexpected `{text}` after the end of the definition")
        } else {
            format!("expected `(define ...` for {}, found `{text}`", expected_what(want))
        };
        self.error(DiagnosticKind::TrailingText, start.to(end), message);
    }

    /// Whether a `(define` starts here.
    fn at_define(&self) -> bool {
        self.at_open() && self.peek_head().is_some_and(|h| h.eq_ignore_ascii_case("define"))
    }

    /// Looks ahead in `(define (domain` / `(define (problem` without consuming.
    fn peek_define_kind(&self) -> Option<DefineKind> {
        let open = self.peek_at(2)?;
        let word = self.peek_at(3)?;
        if open.kind != crate::lexer::TokenKind::Open || word.kind != crate::lexer::TokenKind::Word
        {
            return None;
        }
        let w = self.text_of(word.span);
        if w.eq_ignore_ascii_case("domain") {
            Some(DefineKind::Domain)
        } else if w.eq_ignore_ascii_case("problem") {
            Some(DefineKind::Problem)
        } else {
            None
        }
    }

    /// Reads `(define (KIND name)` and returns the `(define`'s span and the name.
    pub(crate) fn define_header(&mut self, kind: &str) -> (Span, Name) {
        let open = self.open(Frame::Define).unwrap_or_else(|| self.here());
        self.eat_keyword("define");
        let mut name = Name::new("", self.here());
        if let Some(h) = self.open(Frame::List) {
            if !self.eat_keyword(kind) {
                let span = self.here();
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("expected `({kind} NAME)` after `(define`, found {found}"),
                );
                if self.peek_word().is_some() {
                    self.bump();
                }
            }
            if let Some(n) = self.name(&format!("the {kind} name")) {
                name = n;
            }
            self.skip_rest(&format!("after the {kind} name"));
            let span = self.close();
            if name.text.is_empty() {
                name.span = h.to(span);
            }
        } else {
            let span = self.here();
            let found = self.found();
            self.error(
                DiagnosticKind::UnexpectedToken,
                span,
                format!("expected `({kind} NAME)` after `(define`, found {found}"),
            );
        }
        (open, name)
    }

    /// At the top of a `(define`: a `)`. Returns whether it is an extra `)` (sections follow)
    /// that was reported and skipped, rather than the end of the definition.
    pub(crate) fn extra_close_in_define(&mut self) -> bool {
        if !self.at_close_token() {
            return false;
        }
        let follows_section = matches!(
            (self.peek_at(1), self.peek_at(2)),
            (Some(o), Some(w)) if o.kind == crate::lexer::TokenKind::Open
                && w.kind == crate::lexer::TokenKind::Word
                && SECTIONS.iter().any(|s| s.eq_ignore_ascii_case(self.text_of(w.span)))
        );
        if !follows_section {
            return false;
        }
        let span = self.here();
        let next = self.peek_at(2).map_or(span, |t| t.span);
        let next_text = self.text_of(next).to_string();
        let d = Diagnostic::error(
            DiagnosticKind::ExtraCloseParen,
            self.loc(span),
            format!(
                "extra `)`: it closes the `(define`, but the definition goes on with \
                 `({next_text}` at {}",
                self.lines().line_col(next.start)
            ),
        )
        .with_label("one `)` too many at or before here")
        .with_hint("remove one `)` so the following sections stay inside the `(define`");
        self.push(d);
        self.bump();
        true
    }

    fn domain(&mut self) -> Domain {
        let (open, name) = self.define_header("domain");
        let mut d = Domain { name, ..Domain::default() };
        let mut seen: Vec<&'static str> = Vec::new();
        // Where the last action was closed, for "`:effect` outside an action" recovery.
        let mut last_action_close: Option<Span> = None;
        loop {
            if self.at_end() {
                if self.extra_close_in_define() {
                    continue;
                }
                break;
            }
            if !self.at_open() {
                self.domain_stray_word(&mut d, &mut last_action_close);
                continue;
            }
            let head = self.peek_head().unwrap_or("");
            let section =
                match DOMAIN_SECTIONS.iter().copied().find(|s| s.eq_ignore_ascii_case(head)) {
                    Some(s) => Some(s),
                    None => match self.unknown_section(head, "domain", DOMAIN_SECTIONS) {
                        Some(s) => Some(s),
                        None => continue,
                    },
                };
            match section {
                Some(":action") => {
                    let action = self.action();
                    last_action_close = Some(self.prev_span());
                    d.actions.push(action);
                    continue;
                }
                Some(":derived") => {
                    if let Some(dp) = self.derived() {
                        d.derived.push(dp);
                    }
                }
                Some(s) => {
                    let head_span = self.peek_at(1).map_or(self.here(), |t| t.span);
                    if seen.contains(&s) {
                        self.error(
                            DiagnosticKind::DuplicateSection,
                            head_span,
                            format!("`({s}` is given twice; its entries are merged"),
                        );
                    } else {
                        seen.push(s);
                    }
                    self.domain_section(s, &mut d);
                }
                None => {}
            }
            last_action_close = None;
        }
        let span = self.close();
        d.span = open.to(span);
        d
    }

    /// A word at the top of a domain: usually an action keyword after a `)` too many.
    fn domain_stray_word(&mut self, d: &mut Domain, last_action_close: &mut Option<Span>) {
        let (text, span) = self.word().unwrap_or(("", self.here()));
        let is_action_kw =
            super::cursor::ACTION_KEYWORDS.iter().any(|k| k.eq_ignore_ascii_case(text));
        if let (true, Some(close), Some(action)) =
            (is_action_kw, *last_action_close, d.actions.last_mut())
        {
            let d2 = Diagnostic::error(
                DiagnosticKind::ExtraCloseParen,
                self.loc(close),
                format!(
                    "extra `)`: it closes `(:action {}` before its `{text}` at {}",
                    action.name,
                    self.lines().line_col(span.start)
                ),
            )
            .with_label("one `)` too many at or before here")
            .with_hint(format!("remove one `)` so that `{text}` stays inside the action"));
            self.push(d2);
            // Read the rest of the action as if the stray `)` were not there.
            self.back_one();
            self.reopen(Frame::Action, action.span);
            let mut action = std::mem::replace(action, empty_action());
            self.action_body(&mut action);
            let end = self.close();
            action.span = action.span.to(end);
            if let Some(slot) = d.actions.last_mut() {
                *slot = action;
            }
            *last_action_close = Some(self.prev_span());
            return;
        }
        let message = if is_action_kw {
            format!("`{text}` outside any `(:action ...)`")
        } else {
            format!(
                "unexpected `{}` in the domain: expected a section like `(:predicates ...)`",
                abbreviate(text)
            )
        };
        self.error(DiagnosticKind::UnexpectedToken, span, message);
    }

    /// Reports a `(:section` that `kind` does not have. A close misspelling of a known section
    /// is read as that section (returned) so its contents are not lost; anything else is
    /// skipped.
    pub(crate) fn unknown_section(
        &mut self,
        head: &str,
        kind: &str,
        known: &[&'static str],
    ) -> Option<&'static str> {
        let span = self.peek_at(1).map_or(self.here(), |t| t.span);
        let typo_of = crate::suggest::closest(head, known.iter().copied());
        let other_kind = match kind {
            "domain" => [":objects", ":init", ":goal", ":metric", ":domain"].as_slice(),
            _ => [":predicates", ":action", ":types", ":constants", ":functions", ":derived"]
                .as_slice(),
        };
        let d = if other_kind.iter().any(|s| s.eq_ignore_ascii_case(head)) {
            let hint = match head.to_ascii_lowercase().as_str() {
                ":objects" => Some("a domain declares its fixed objects in `(:constants ...)`"),
                ":constants" => Some("a problem declares its objects in `(:objects ...)`"),
                _ => None,
            };
            let other = if kind == "domain" { "problem" } else { "domain" };
            Diagnostic::error(
                DiagnosticKind::UnknownSection,
                self.loc(span),
                format!("`({head}` belongs in a {other}, not in a {kind}"),
            )
            .with_hint_opt(hint.map(str::to_string))
        } else if head.eq_ignore_ascii_case(":durative-action")
            || head.eq_ignore_ascii_case(":constraints")
        {
            Diagnostic::error(
                DiagnosticKind::UnsupportedConstruct,
                self.loc(span),
                format!(
                    "`({head}` is not supported (temporal planning and constraints are out of scope); it is skipped"
                ),
            )
        } else if head.is_empty() {
            let found = self.found();
            Diagnostic::error(
                DiagnosticKind::UnexpectedToken,
                self.loc(self.here()),
                format!("expected a section like `({})`, found {found}", known[0]),
            )
        } else if let (Some(section), true) = (typo_of, head.starts_with(':')) {
            let d = Diagnostic::error(
                DiagnosticKind::UnknownSection,
                self.loc(span),
                format!("unknown section `({head}` in a {kind}; read as `({section}`"),
            )
            .with_hint(format!("did you mean `{section}`?"));
            self.push(d);
            return Some(section);
        } else {
            Diagnostic::error(
                DiagnosticKind::UnknownSection,
                self.loc(span),
                format!("unknown section `({head}` in a {kind}"),
            )
            .with_hint_opt(did_you_mean(head, known.iter().copied()))
            .with_hint(format!("{kind} sections: {}", known.join(" ")))
        };
        self.push(d);
        self.skip_item();
        None
    }

    fn domain_section(&mut self, section: &str, d: &mut Domain) {
        self.open(Frame::Section);
        if self.too_deep() {
            return;
        }
        self.bump(); // the keyword
        match section {
            ":requirements" => {
                let reqs = self.requirements();
                d.requirements.extend(reqs);
            }
            ":types" => {
                let list = self.typed_list(false, "a type name");
                d.types.extend(list.into_iter().map(|t| TypeDecl { name: t.name, parent: t.ty }));
            }
            ":constants" => {
                let list = self.typed_list(false, "a constant name");
                d.constants.extend(list);
            }
            ":predicates" => {
                while !self.at_end() {
                    if let Some(p) = self.predicate_decl() {
                        d.predicates.push(p);
                    }
                }
            }
            ":functions" => self.functions(d),
            _ => self.skip_rest("in this section"),
        }
        self.close();
    }

    pub(crate) fn requirements(&mut self) -> Vec<Name> {
        let mut out = Vec::new();
        while !self.at_end() {
            if self.at_open() {
                let span = self.here();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    "expected a requirement like `:strips`, found a `(`",
                );
                self.skip_item();
                continue;
            }
            let Some((text, span)) = self.word() else { break };
            let Some(flag) = text.strip_prefix(':') else {
                let d = Diagnostic::error(
                    DiagnosticKind::UnknownRequirement,
                    self.loc(span),
                    format!("requirements start with `:`: write `:{text}`"),
                );
                self.push(d);
                continue;
            };
            if !REQUIREMENTS.iter().any(|r| r.eq_ignore_ascii_case(flag)) {
                let d = Diagnostic::error(
                    DiagnosticKind::UnknownRequirement,
                    self.loc(span),
                    format!("unknown requirement `{text}`"),
                )
                .with_hint_opt(
                    did_you_mean(flag, REQUIREMENTS.iter().copied())
                        .map(|h| h.replacen('`', "`:", 1)),
                );
                self.push(d);
                continue;
            }
            out.push(Name::from_source(
                flag,
                Span::new(span.start as usize + 1, span.end as usize),
            ));
        }
        out
    }

    fn predicate_decl(&mut self) -> Option<PredicateDecl> {
        let Some(open) = self.open(Frame::List) else {
            let span = self.here();
            let found = self.found();
            self.error(
                DiagnosticKind::UnexpectedToken,
                span,
                format!("expected a predicate declaration like `(on ?x ?y)`, found {found}"),
            );
            self.skip_item();
            return None;
        };
        if self.too_deep() {
            return None;
        }
        let name = self.name("a predicate name");
        let params = self.typed_list(true, "a parameter variable");
        let end = self.close();
        Some(PredicateDecl { name: name?, params, span: open.to(end) })
    }

    fn functions(&mut self, d: &mut Domain) {
        while !self.at_end() {
            let Some(open) = self.open(Frame::List) else {
                let span = self.here();
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("expected a function declaration like `(total-cost)`, found {found}"),
                );
                self.skip_item();
                continue;
            };
            if self.too_deep() {
                continue;
            }
            let name = self.name("a function name");
            let params = self.typed_list(true, "a parameter variable");
            let end = self.close();
            let mut decl =
                name.map(|name| FunctionDecl { name, params, ty: None, span: open.to(end) });
            if self.peek_word() == Some("-") {
                self.bump();
                let ty = self.type_ref();
                if let (Some(decl), Some(ty)) = (decl.as_mut(), ty) {
                    decl.span = decl.span.to(ty.span());
                    decl.ty = Some(ty);
                }
            }
            if let Some(decl) = decl {
                d.functions.push(decl);
            }
        }
    }

    fn action(&mut self) -> Action {
        let open = self.open(Frame::Action).unwrap_or_else(|| self.here());
        let mut action = empty_action();
        action.span = open;
        if self.too_deep() {
            return action;
        }
        self.bump(); // `:action`
        if let Some(name) = self.name("the action name") {
            action.name = name;
        } else {
            action.name.span = open;
        }
        self.action_body(&mut action);
        let end = self.close();
        action.span = open.to(end);
        action
    }

    /// The `:keyword value` pairs of an action.
    fn action_body(&mut self, action: &mut Action) {
        let mut seen_params = !action.params.is_empty();
        let mut seen_pre = action.precondition.is_some();
        let mut seen_eff = action.effect.is_some();
        while !self.at_end() {
            let Some((kw, kw_span)) = self.peek_word().map(|w| (w, self.here())) else {
                let span = self.here();
                let found = self.found();
                let d = Diagnostic::error(
                    DiagnosticKind::UnexpectedToken,
                    self.loc(span),
                    format!(
                        "expected `:parameters`, `:precondition` or `:effect` in `(:action {}`, found {found}",
                        action.name
                    ),
                );
                self.push(d);
                self.skip_item();
                continue;
            };
            self.bump();
            let lower = super::cursor::Lower::new(kw);
            let dup = |seen: &mut bool| std::mem::replace(seen, true);
            let mut keyword = lower.as_str();
            if !super::cursor::ACTION_KEYWORDS.contains(&keyword)
                && let Some(k) =
                    crate::suggest::closest(kw, super::cursor::ACTION_KEYWORDS.iter().copied())
            {
                let d = Diagnostic::error(
                    DiagnosticKind::UnknownKeyword,
                    self.loc(kw_span),
                    format!("unknown keyword `{kw}` in `(:action {}`; read as `{k}`", action.name),
                )
                .with_hint(format!("did you mean `{k}`?"));
                self.push(d);
                keyword = k;
            }
            match keyword {
                ":parameters" => {
                    if dup(&mut seen_params) {
                        self.error(
                            DiagnosticKind::DuplicateSection,
                            kw_span,
                            "`:parameters` is given twice",
                        );
                    }
                    if self.open(Frame::List).is_some() {
                        if !self.too_deep() {
                            let params = self.typed_list(true, "a parameter variable");
                            self.close();
                            action.params.extend(params);
                        }
                    } else if !self.recovering() {
                        let span = self.here();
                        let found = self.found();
                        self.error(
                            DiagnosticKind::UnexpectedToken,
                            span,
                            format!("expected a parameter list like `(?x - block)` after `:parameters`, found {found}"),
                        );
                        if !self.at_end() {
                            self.skip_item();
                        }
                    }
                }
                ":precondition" => {
                    if dup(&mut seen_pre) {
                        self.error(
                            DiagnosticKind::DuplicateSection,
                            kw_span,
                            "`:precondition` is given twice",
                        );
                    }
                    if let Some(c) = self.keyword_value(kw, |p| p.condition()) {
                        action.precondition = Some(c);
                    }
                }
                ":effect" => {
                    if dup(&mut seen_eff) {
                        self.error(
                            DiagnosticKind::DuplicateSection,
                            kw_span,
                            "`:effect` is given twice",
                        );
                    }
                    if let Some(e) = self.keyword_value(kw, |p| p.effect()) {
                        action.effect = Some(e);
                    }
                }
                _ => {
                    let d = Diagnostic::error(
                        DiagnosticKind::UnknownKeyword,
                        self.loc(kw_span),
                        format!("unknown keyword `{kw}` in `(:action {}`", action.name),
                    )
                    .with_hint_opt(did_you_mean(
                        kw,
                        super::cursor::ACTION_KEYWORDS.iter().copied(),
                    ));
                    self.push(d);
                    if !self.at_end() && self.peek_word().is_none_or(|w| !w.starts_with(':')) {
                        self.skip_item();
                    }
                }
            }
        }
    }

    /// The value after `:precondition` / `:effect`, with a diagnostic if it is missing.
    fn keyword_value<T>(&mut self, kw: &str, read: impl FnOnce(&mut Self) -> T) -> Option<T> {
        if self.at_end() || self.peek_word().is_some_and(|w| w.starts_with(':')) {
            if !self.recovering() {
                let span = self.prev_span();
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("`{kw}` has no value: expected a list after it, found {found}"),
                );
            }
            return None;
        }
        Some(read(self))
    }

    fn derived(&mut self) -> Option<Derived> {
        let open = self.open(Frame::Section)?;
        if self.too_deep() {
            return None;
        }
        self.bump(); // `:derived`
        let head = if self.open(Frame::List).is_some() {
            if self.too_deep() {
                None
            } else {
                let name = self.name("the derived predicate's name");
                let params = self.typed_list(true, "a parameter variable");
                self.close();
                name.map(|n| (n, params))
            }
        } else {
            let span = self.here();
            let found = self.found();
            self.error(
                DiagnosticKind::UnexpectedToken,
                span,
                format!(
                    "expected the derived predicate like `(p ?x)` after `:derived`, found {found}"
                ),
            );
            None
        };
        let body = if self.at_end() {
            if !self.recovering() {
                let span = self.here();
                self.error(DiagnosticKind::UnexpectedToken, span, "`(:derived` has no condition");
            }
            None
        } else {
            Some(self.condition())
        };
        self.skip_rest("after the derived predicate's condition");
        let end = self.close();
        let (name, params) = head?;
        Some(Derived { name, params, body: body?, span: open.to(end) })
    }
}

fn empty_action() -> Action {
    Action {
        name: Name::default(),
        params: Vec::new(),
        precondition: None,
        effect: None,
        span: Span::default(),
    }
}

fn expected_what(want: Option<DefineKind>) -> &'static str {
    match want {
        Some(DefineKind::Domain) => "a domain",
        Some(DefineKind::Problem) => "a problem",
        None => "a domain or problem",
    }
}
