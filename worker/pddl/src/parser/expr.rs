//! Parsing typed lists, conditions, effects, atoms and numeric expressions.

use super::cursor::{Frame, Parser, abbreviate, name_problem};
use crate::ast::{
    Atom, BinaryOp, CompareOp, Condition, ConditionKind, Effect, EffectKind, Name, NumExpr,
    NumericOp, Term, TypeRef, Typed,
};
use crate::diagnostic::{Diagnostic, DiagnosticKind};
use crate::span::Span;
use crate::suggest::did_you_mean;

const CONDITION_HEADS: &[&str] =
    &["and", "or", "not", "imply", "exists", "forall", "=", "<", "<=", ">", ">="];
const EFFECT_HEADS: &[&str] =
    &["and", "not", "forall", "when", "increase", "decrease", "assign", "scale-up", "scale-down"];

impl<'s> Parser<'s> {
    /// A typed list of names (`vars == false`) or variables (`vars == true`) up to the end of
    /// the current list: `a b - t c`, `?x ?y - (either t u)`.
    pub(crate) fn typed_list(&mut self, vars: bool, what: &str) -> Vec<Typed> {
        let mut out: Vec<Typed> = Vec::new();
        let mut untyped_from = 0;
        while !self.at_end() {
            if self.at_open() {
                let span = self.here();
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("expected {what}, found {found}"),
                );
                self.skip_item();
                continue;
            }
            let Some((text, span)) = self.word() else { break };
            if text == "-" {
                let ty = if self.at_end() {
                    if !self.recovering() {
                        self.error(
                            DiagnosticKind::UnexpectedToken,
                            span,
                            "`-` must be followed by a type",
                        );
                    }
                    None
                } else {
                    self.type_ref()
                };
                if untyped_from == out.len() {
                    self.error(
                        DiagnosticKind::UnexpectedToken,
                        span,
                        format!("`-` with no {what} before it"),
                    );
                }
                if let Some(ty) = ty {
                    for t in &mut out[untyped_from..] {
                        t.ty = Some(ty.clone());
                    }
                }
                untyped_from = out.len();
                continue;
            }
            if let Some(name) = self.list_entry(text, span, vars, what) {
                out.push(Typed { name, ty: None });
            }
        }
        out
    }

    fn list_entry(&mut self, text: &str, span: Span, vars: bool, what: &str) -> Option<Name> {
        if vars {
            if let Some(v) = text.strip_prefix('?') {
                if v.is_empty() {
                    self.error(
                        DiagnosticKind::ExpectedVariable,
                        span,
                        "`?` without a variable name",
                    );
                    return None;
                }
                return Some(Name::from_source(v, span));
            }
            let d = Diagnostic::error(
                DiagnosticKind::ExpectedVariable,
                self.loc(span),
                format!("expected {what}, found `{text}`: variables start with `?`"),
            )
            .with_hint(format!("write `?{text}`"));
            self.push(d);
            // Read it as the variable it was meant to be, so its uses do not cascade.
            return Some(Name::from_source(text, span));
        }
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

    /// A type after `-`: a name or `(either ...)`.
    pub(crate) fn type_ref(&mut self) -> Option<TypeRef> {
        if let Some(open) = self.open(Frame::List) {
            if self.too_deep() {
                return None;
            }
            if !self.eat_keyword("either") {
                let span = self.here();
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("expected a type or `(either t1 t2 ...)`, found `(` and {found}"),
                );
                self.skip_rest("in the type");
                self.close();
                return None;
            }
            let mut names = Vec::new();
            while !self.at_end() {
                if let Some(n) = self.name("a type name") {
                    names.push(n);
                }
            }
            let end = self.close();
            if names.is_empty() {
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    open.to(end),
                    "`(either)` names no types",
                );
                return None;
            }
            return Some(TypeRef::Either(names, open.to(end)));
        }
        self.name("a type name").map(TypeRef::Name)
    }

    /// A term: `?x` or a name.
    fn term(&mut self, context: &str) -> Option<Term> {
        if self.at_open() {
            let span = self.here();
            let found = self.found();
            self.error(
                DiagnosticKind::UnexpectedToken,
                span,
                format!("expected a variable or object as {context}, found {found}"),
            );
            self.skip_item();
            return None;
        }
        let (text, span) = self.word()?;
        if let Some(v) = text.strip_prefix('?') {
            if v.is_empty() {
                self.error(DiagnosticKind::ExpectedVariable, span, "`?` without a variable name");
                return None;
            }
            return Some(Term::Var(Name::new(v, span)));
        }
        if text.starts_with(':') || text == "-" {
            let problem = name_problem(text).unwrap_or("not a term");
            self.error(
                DiagnosticKind::UnexpectedToken,
                span,
                format!("expected a variable or object as {context}, found `{text}` ({problem})"),
            );
            return None;
        }
        Some(Term::Const(Name::from_source(text, span)))
    }

    /// The rest of an atom after `(` (already consumed, frame open): name and terms, then `)`.
    pub(crate) fn atom_after_open(&mut self, open: Span) -> Option<Atom> {
        self.atom_rest(open)
    }

    fn atom_rest(&mut self, open: Span) -> Option<Atom> {
        if let Some(atom) = self.plain_atom(open) {
            return Some(atom);
        }
        let pred = self.name("a predicate name");
        let mut args = Vec::new();
        let mut ok = pred.is_some();
        while !self.at_end() {
            match self.term("an argument") {
                Some(t) => args.push(t),
                None => ok = false,
            }
        }
        let end = self.close();
        if !ok {
            return None;
        }
        Some(Atom { pred: pred?, args: args.into_boxed_slice(), span: open.to(end) })
    }

    /// The fast path for the common atom: a predicate and plain terms, then `)`. Returns
    /// `None` (consuming nothing) for anything else, which the general path then reads.
    fn plain_atom(&mut self, open: Span) -> Option<Atom> {
        let n = self.plain_atom_len(0)?;
        let (pred, args) = self.build_plain_atom(0, n);
        self.skip_tokens(n);
        let end = self.close();
        Some(Atom { pred, args, span: open.to(end) })
    }

    /// An atom in parentheses, e.g. the argument of `(not ...)` in an effect.
    pub(crate) fn atom(&mut self, what: &str) -> Option<Atom> {
        let Some(open) = self.open(Frame::List) else {
            if !self.recovering() {
                let span = self.here();
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("expected {what}, found {found}"),
                );
                if !self.at_end() {
                    self.skip_item();
                }
            }
            return None;
        };
        if self.too_deep() {
            return None;
        }
        if let Some(head) = self.peek_word() {
            let lower = super::cursor::Lower::new(head);
            if CONDITION_HEADS.contains(&lower.as_str()) || EFFECT_HEADS.contains(&lower.as_str()) {
                let span = self.here();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("expected {what}, found `({head}`: only a single atom can stand here"),
                );
                self.skip_rest_quiet();
                self.close();
                return None;
            }
        }
        self.atom_rest(open)
    }

    /// A goal description.
    pub(crate) fn condition(&mut self) -> Condition {
        let start = self.here();
        let Some(open) = self.open(Frame::List) else {
            if self.at_end() {
                if !self.recovering() {
                    let found = self.found();
                    self.error(
                        DiagnosticKind::UnexpectedToken,
                        start,
                        format!("expected a condition, found {found}"),
                    );
                }
                return Condition { kind: ConditionKind::Error, span: start };
            }
            self.bump();
            let text = self.text_of(start).to_string();
            self.error(
                DiagnosticKind::UnexpectedToken,
                start,
                format!("expected a condition in parentheses, found `{}`", abbreviate(&text)),
            );
            return Condition { kind: ConditionKind::Error, span: start };
        };
        if self.too_deep() {
            return Condition { kind: ConditionKind::Error, span: open.to(self.prev_span()) };
        }
        if self.at_close_token() {
            let end = self.close();
            return Condition { kind: ConditionKind::And(Vec::new()), span: open.to(end) };
        }
        let head_lower = super::cursor::Lower::new(self.peek_word().unwrap_or(""));
        let head = head_lower.as_str();
        let head_span = self.here();
        let kind = match head {
            "and" | "or" => {
                self.bump();
                let mut parts = Vec::new();
                while !self.at_end() {
                    parts.push(self.condition());
                }
                if head == "and" { ConditionKind::And(parts) } else { ConditionKind::Or(parts) }
            }
            "not" => {
                self.bump();
                let inner = self.single_condition("not", open);
                ConditionKind::Not(Box::new(inner))
            }
            "imply" => {
                self.bump();
                let a = self.condition();
                let b = self.condition();
                self.skip_rest("after the two parts of `(imply`");
                ConditionKind::Imply(Box::new(a), Box::new(b))
            }
            "exists" | "forall" => {
                self.bump();
                let vars = self.quantified_vars(head);
                let body = self.single_condition(head, open);
                if head == "exists" {
                    ConditionKind::Exists(vars, Box::new(body))
                } else {
                    ConditionKind::Forall(vars, Box::new(body))
                }
            }
            "=" | "<" | "<=" | ">" | ">=" => {
                self.bump();
                self.comparison(head, head_span)
            }
            "when" | "increase" | "decrease" | "assign" | "scale-up" | "scale-down" => {
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    head_span,
                    format!("`({head}` is an effect, not a condition"),
                );
                self.skip_rest_quiet();
                ConditionKind::Error
            }
            _ => {
                let end_kind = match self.atom_rest(open) {
                    Some(atom) => ConditionKind::Atom(atom),
                    None => ConditionKind::Error,
                };
                let span = open.to(self.prev_span());
                return Condition { kind: end_kind, span };
            }
        };
        let end = self.close();
        Condition { kind, span: open.to(end) }
    }

    /// Exactly one condition, then the end of the list (extra parts are reported).
    fn single_condition(&mut self, head: &str, open: Span) -> Condition {
        if self.at_end() {
            if !self.recovering() {
                let span = open.to(self.prev_span());
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("`({head}` has no condition"),
                );
            }
            return Condition { kind: ConditionKind::Error, span: open };
        }
        let c = self.condition();
        if !self.at_end() {
            let start = self.here();
            let mut extra = Vec::new();
            while !self.at_end() {
                extra.push(self.condition());
            }
            let end = self.prev_span();
            let d = Diagnostic::error(
                DiagnosticKind::UnexpectedToken,
                self.loc(start.to(end)),
                format!("`({head}` takes one condition, but more follow"),
            )
            .with_hint("wrap several conditions in `(and ...)`");
            self.push(d);
        }
        c
    }

    fn quantified_vars(&mut self, head: &str) -> Vec<Typed> {
        if self.open(Frame::List).is_some() {
            if self.too_deep() {
                return Vec::new();
            }
            let vars = self.typed_list(true, "a quantified variable");
            self.close();
            return vars;
        }
        let span = self.here();
        let found = self.found();
        self.error(
            DiagnosticKind::UnexpectedToken,
            span,
            format!("expected the variables of `({head}` like `(?x - block)`, found {found}"),
        );
        Vec::new()
    }

    /// `(= a b)` between terms is equality; with a number or function term it is numeric.
    fn comparison(&mut self, head: &str, head_span: Span) -> ConditionKind {
        let numeric = head != "="
            || self.at_open()
            || self.peek_word().is_some_and(is_number)
            || matches!(self.peek_at(1), Some(t) if t.kind == crate::lexer::TokenKind::Open)
            || self.peek_at(1).is_some_and(|t| {
                t.kind == crate::lexer::TokenKind::Word && is_number(self.text_of(t.span))
            });
        if !numeric {
            let a = self.term("the left side of `=`");
            let b = self.term("the right side of `=`");
            self.skip_rest("after the two sides of `(=`");
            return match (a, b) {
                (Some(a), Some(b)) => ConditionKind::Equal(a, b),
                _ => {
                    if !self.recovering() && self.at_end() {
                        self.error(
                            DiagnosticKind::UnexpectedToken,
                            head_span,
                            "`(=` compares two terms: `(= ?x ?y)`",
                        );
                    }
                    ConditionKind::Error
                }
            };
        }
        let op = match head {
            "<" => CompareOp::Less,
            "<=" => CompareOp::LessEq,
            ">" => CompareOp::Greater,
            ">=" => CompareOp::GreaterEq,
            _ => CompareOp::Eq,
        };
        let a = self.num_expr();
        let b = self.num_expr();
        self.skip_rest("after the two sides of the comparison");
        ConditionKind::Compare(op, a, b)
    }

    /// A numeric expression.
    pub(crate) fn num_expr(&mut self) -> NumExpr {
        let start = self.here();
        if self.at_end() {
            if !self.recovering() {
                let found = self.found();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    start,
                    format!("expected a number or function term, found {found}"),
                );
            }
            return NumExpr::Error(start);
        }
        let Some(open) = self.open(Frame::List) else {
            let (text, span) = self.word().unwrap_or(("", start));
            if is_number(text) {
                return match parse_number(text) {
                    Some(v) => NumExpr::Number(v, span),
                    None => {
                        self.error(
                            DiagnosticKind::InvalidNumber,
                            span,
                            format!("`{text}` is not a finite number"),
                        );
                        NumExpr::Error(span)
                    }
                };
            }
            self.error(
                DiagnosticKind::UnexpectedToken,
                span,
                format!(
                    "expected a number or function term like `(total-cost)`, found `{}`",
                    abbreviate(text)
                ),
            );
            return NumExpr::Error(span);
        };
        if self.too_deep() {
            return NumExpr::Error(open);
        }
        let head = self.peek_word().unwrap_or("");
        let op = match head {
            "+" => Some(BinaryOp::Add),
            "-" => Some(BinaryOp::Sub),
            "*" => Some(BinaryOp::Mul),
            "/" => Some(BinaryOp::Div),
            _ => None,
        };
        if let Some(op) = op {
            self.bump();
            let mut args = Vec::new();
            while !self.at_end() {
                args.push(self.num_expr());
            }
            let end = self.close();
            let span = open.to(end);
            let mut args = args.into_iter();
            let Some(first) = args.next() else {
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("`({head})` has no operands"),
                );
                return NumExpr::Error(span);
            };
            let Some(second) = args.next() else {
                if op == BinaryOp::Sub {
                    return NumExpr::Neg(Box::new(first), span);
                }
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    span,
                    format!("`({head}` needs two operands"),
                );
                return NumExpr::Error(span);
            };
            let mut acc = NumExpr::Binary(op, Box::new(first), Box::new(second), span);
            for next in args {
                acc = NumExpr::Binary(op, Box::new(acc), Box::new(next), span);
            }
            return acc;
        }
        match self.atom_rest(open) {
            Some(atom) => NumExpr::Fluent(Box::new(atom)),
            None => NumExpr::Error(open.to(self.prev_span())),
        }
    }

    /// An effect.
    pub(crate) fn effect(&mut self) -> Effect {
        let start = self.here();
        let Some(open) = self.open(Frame::List) else {
            if !self.at_end() {
                self.bump();
            }
            if !self.recovering() {
                let text = self.text_of(start).to_string();
                self.error(
                    DiagnosticKind::UnexpectedToken,
                    start,
                    format!("expected an effect in parentheses, found `{}`", abbreviate(&text)),
                );
            }
            return Effect { kind: EffectKind::Error, span: start };
        };
        if self.too_deep() {
            return Effect { kind: EffectKind::Error, span: open.to(self.prev_span()) };
        }
        if self.at_close_token() {
            let end = self.close();
            return Effect { kind: EffectKind::And(Vec::new()), span: open.to(end) };
        }
        let head_lower = super::cursor::Lower::new(self.peek_word().unwrap_or(""));
        let head = head_lower.as_str();
        let head_span = self.here();
        let kind = match head {
            "and" => {
                self.bump();
                let mut parts = Vec::new();
                while !self.at_end() {
                    parts.push(self.effect());
                }
                EffectKind::And(parts)
            }
            "not" => {
                self.bump();
                let atom = self.atom("the atom to delete, like `(not (holding ?x))`");
                self.skip_rest("after the deleted atom");
                match atom {
                    Some(a) => EffectKind::Delete(a),
                    None => EffectKind::Error,
                }
            }
            "forall" => {
                self.bump();
                let vars = self.quantified_vars("forall");
                let body = if self.at_end() {
                    if !self.recovering() {
                        self.error(
                            DiagnosticKind::UnexpectedToken,
                            open,
                            "`(forall` has no effect",
                        );
                    }
                    Effect { kind: EffectKind::Error, span: open }
                } else {
                    self.effect()
                };
                self.skip_rest("after the effect of `(forall`");
                EffectKind::Forall(vars, Box::new(body))
            }
            "when" => {
                self.bump();
                let cond = self.condition();
                let body = if self.at_end() {
                    if !self.recovering() {
                        self.error(DiagnosticKind::UnexpectedToken, open, "`(when` has no effect");
                    }
                    Effect { kind: EffectKind::Error, span: open }
                } else {
                    self.effect()
                };
                self.skip_rest("after the effect of `(when`");
                EffectKind::When(cond, Box::new(body))
            }
            "increase" | "decrease" | "assign" | "scale-up" | "scale-down" => {
                self.bump();
                let op = match head {
                    "increase" => NumericOp::Increase,
                    "decrease" => NumericOp::Decrease,
                    "assign" => NumericOp::Assign,
                    "scale-up" => NumericOp::ScaleUp,
                    _ => NumericOp::ScaleDown,
                };
                let target = self.atom("the function term to update, like `(total-cost)`");
                let value = self.num_expr();
                self.skip_rest("after the numeric effect");
                match target {
                    Some(t) => EffectKind::Numeric(op, t, value),
                    None => EffectKind::Error,
                }
            }
            "or" | "imply" | "exists" | "=" | "<" | "<=" | ">" | ">=" => {
                let d = Diagnostic::error(
                    DiagnosticKind::UnexpectedToken,
                    self.loc(head_span),
                    format!("`({head}` is a condition, not an effect"),
                )
                .with_hint("conditional effects are written `(when CONDITION EFFECT)`");
                self.push(d);
                self.skip_rest_quiet();
                EffectKind::Error
            }
            _ => {
                if head.starts_with(':') || self.at_open() {
                    let found = self.found();
                    let d = Diagnostic::error(
                        DiagnosticKind::UnexpectedToken,
                        self.loc(head_span),
                        format!(
                            "expected an effect like `(holding ?x)` or `(and ...)`, found {found}"
                        ),
                    )
                    .with_hint_opt(did_you_mean(head, EFFECT_HEADS.iter().copied()));
                    self.push(d);
                    self.skip_rest_quiet();
                    EffectKind::Error
                } else {
                    let kind = match self.atom_rest(open) {
                        Some(atom) => EffectKind::Add(atom),
                        None => EffectKind::Error,
                    };
                    return Effect { kind, span: open.to(self.prev_span()) };
                }
            }
        };
        let end = self.close();
        Effect { kind, span: open.to(end) }
    }
}

/// Whether a word is meant as a number (starts like one).
pub(crate) fn is_number(text: &str) -> bool {
    let b = text.as_bytes();
    match b.first() {
        Some(c) if c.is_ascii_digit() => true,
        Some(b'-' | b'+' | b'.') => b.get(1).is_some_and(|c| c.is_ascii_digit() || *c == b'.'),
        _ => false,
    }
}

/// Parses a finite number.
pub(crate) fn parse_number(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}
