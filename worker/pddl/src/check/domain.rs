//! Checks of a domain's declarations and action schemas.

use rustc_hash::FxHashMap;
use smol_str::SmolStr;

use super::{Checker, Requirement};
use crate::ast::{Action, Name, Typed};
use crate::diagnostic::{Diagnostic, DiagnosticKind, FileRole, Location};
use crate::span::Span;
use crate::types::TypeId;

impl Checker<'_> {
    pub(crate) fn check_domain(&mut self) {
        self.file = FileRole::Domain;
        let d = self.domain;
        self.check_types();
        let mut first: FxHashMap<SmolStr, Span> = FxHashMap::default();
        for c in &d.constants {
            self.resolve_type(c.ty.as_ref());
            self.first_or_duplicate(&mut first, "constant", &c.name);
        }
        let mut first: FxHashMap<SmolStr, Span> = FxHashMap::default();
        for p in &d.predicates {
            self.first_or_duplicate(&mut first, "predicate", &p.name);
            if p.name.is("=") {
                self.error(
                    DiagnosticKind::DuplicateDeclaration,
                    p.name.span,
                    "`=` is built in and cannot be declared",
                );
            }
            self.check_declared_params(&p.params);
        }
        let mut first: FxHashMap<SmolStr, Span> = FxHashMap::default();
        for f in &d.functions {
            self.first_or_duplicate(&mut first, "function", &f.name);
            self.check_declared_params(&f.params);
            if let Some(ty) = &f.ty
                && !ty.names().iter().all(|n| n.is("number"))
            {
                self.error(
                        DiagnosticKind::UnsupportedConstruct,
                        ty.span(),
                        format!("function `{}` has type `{ty}`: only numeric functions (`- number`) are supported", f.name),
                    );
            }
            if f.name.is("total-cost") {
                self.uses(Requirement::ActionCosts, f.name.span, "`(total-cost)`");
            } else if !self.declared.has(Requirement::ActionCosts) {
                // With `:action-costs`, static functions may give costs (as in IPC domains).
                self.uses(Requirement::NumericFluents, f.name.span, "a numeric function");
            }
        }
        let mut first: FxHashMap<SmolStr, Span> = FxHashMap::default();
        for a in &d.actions {
            if a.name.text.is_empty() {
                continue;
            }
            self.first_or_duplicate(&mut first, "action", &a.name);
            self.check_action(a);
        }
        for dp in &d.derived {
            self.uses(Requirement::DerivedPredicates, dp.span, "`(:derived ...)`");
            match self.predicates.get(&dp.name.key()).copied() {
                None => {
                    let hint = crate::suggest::did_you_mean(
                        &dp.name.text,
                        d.predicates.iter().map(|p| p.name.as_str()),
                    );
                    let e = self.error(
                        DiagnosticKind::UndeclaredPredicate,
                        dp.name.span,
                        format!(
                            "derived predicate `{}` is not declared in `(:predicates ...)`",
                            dp.name
                        ),
                    );
                    e.hints.extend(hint);
                }
                Some(i) => {
                    let decl = &d.predicates[i];
                    if decl.params.len() != dp.params.len() {
                        let loc = self.loc(decl.span);
                        let msg = format!(
                            "derived predicate `{}` has {} parameters, but is declared with {}",
                            dp.name,
                            dp.params.len(),
                            decl.params.len()
                        );
                        let e = self.error(DiagnosticKind::ArityMismatch, dp.name.span, msg);
                        e.notes.push(crate::diagnostic::Note {
                            location: loc,
                            message: "declared here".into(),
                        });
                    }
                }
            }
            self.scope.clear();
            self.bind(&dp.params, "derived predicate parameter");
            self.check_condition(&dp.body);
            self.scope.clear();
        }
    }

    fn first_or_duplicate(
        &mut self,
        first: &mut FxHashMap<SmolStr, Span>,
        what: &str,
        name: &Name,
    ) {
        if name.text.is_empty() {
            return;
        }
        let key = name.key();
        match first.get(&key) {
            Some(span) => {
                let loc = self.loc(*span);
                self.duplicate(what, name, loc);
            }
            // Located only when a duplicate is reported (see `check_problem`).
            None => {
                first.insert(key, name.span);
            }
        }
    }

    fn check_types(&mut self) {
        let d = self.domain;
        let mut first: FxHashMap<SmolStr, (Location, Option<String>)> = FxHashMap::default();
        for decl in &d.types {
            self.uses(Requirement::Typing, decl.name.span, "`(:types ...)`");
            if decl.name.is("object") && decl.parent.is_some() {
                self.error(
                    DiagnosticKind::CyclicType,
                    decl.name.span,
                    "`object` is the root type and cannot have a parent",
                );
            }
            let parent = decl.parent.as_ref().map(|p| p.to_string().to_ascii_lowercase());
            let key = decl.name.key();
            match first.get(&key) {
                Some((loc, p)) if *p != parent => {
                    let loc = *loc;
                    let msg = format!(
                        "type `{}` is declared twice, with different parents; it gets both",
                        decl.name
                    );
                    let e = self.warning(DiagnosticKind::DuplicateDeclaration, decl.name.span, msg);
                    e.notes.push(crate::diagnostic::Note {
                        location: loc,
                        message: "first declared here".into(),
                    });
                }
                Some(_) => {}
                None => {
                    first.insert(key, (self.loc(decl.name.span), parent));
                }
            }
            if let Some(crate::ast::TypeRef::Either(_, span)) = &decl.parent {
                self.warning(
                    DiagnosticKind::Suspicious,
                    *span,
                    format!(
                        "`{}` has an `(either ...)` parent: it becomes a subtype of each",
                        decl.name
                    ),
                );
            }
        }
        let cyclic: Vec<TypeId> = self.types.cyclic().to_vec();
        for ty in cyclic {
            let name = self.types.name(ty).to_string();
            let span =
                d.types.iter().find(|t| t.name.is(&name)).map_or(d.name.span, |t| t.name.span);
            self.error(
                DiagnosticKind::CyclicType,
                span,
                format!("type `{name}` is its own ancestor: the type hierarchy has a cycle"),
            );
        }
    }

    /// Checks a parameter list: declared types, distinct names.
    pub(crate) fn check_params(&mut self, params: &[Typed], what: &str) {
        let mut seen: Vec<(SmolStr, Span)> = Vec::new();
        for p in params {
            self.resolve_type(p.ty.as_ref());
            let key = p.name.key();
            if let Some((_, first)) = seen.iter().find(|(k, _)| *k == key) {
                let loc = self.loc(*first);
                let e = self.error(
                    DiagnosticKind::DuplicateDeclaration,
                    p.name.span,
                    format!("{what} `?{}` is declared twice", p.name),
                );
                e.notes.push(crate::diagnostic::Note {
                    location: loc,
                    message: "first declared here".into(),
                });
            } else {
                seen.push((key, p.name.span));
            }
        }
    }

    /// Checks a predicate's or function's parameters: their names only document the
    /// arguments, so a repeated name is a warning (Fast Downward accepts it).
    fn check_declared_params(&mut self, params: &[Typed]) {
        let mut seen: Vec<SmolStr> = Vec::new();
        for p in params {
            self.resolve_type(p.ty.as_ref());
            let key = p.name.key();
            if seen.contains(&key) {
                self.warning(
                    DiagnosticKind::DuplicateDeclaration,
                    p.name.span,
                    format!("parameter name `?{}` is used twice in this declaration", p.name),
                );
            } else {
                seen.push(key);
            }
        }
    }

    /// Pushes variables into scope (after checking them as parameters).
    pub(crate) fn bind(&mut self, params: &[Typed], what: &str) {
        self.check_params(params, what);
        for p in params {
            let types = self.types.resolve(p.ty.as_ref());
            self.scope.push((p.name.key(), types, p.name.span));
        }
    }

    fn check_action(&mut self, a: &Action) {
        self.scope.clear();
        self.used_vars.clear();
        self.bind(&a.params, "parameter");
        if let Some(pre) = &a.precondition {
            self.check_condition(pre);
        }
        match &a.effect {
            Some(eff) => {
                self.check_effect(eff);
                if eff.is_empty() {
                    self.warning(
                        DiagnosticKind::Suspicious,
                        a.name.span,
                        format!("action `{}` has no effects: applying it changes nothing", a.name),
                    );
                }
            }
            None => {
                let d = Diagnostic::warning(
                    DiagnosticKind::Suspicious,
                    self.loc(a.name.span),
                    format!("action `{}` has no `:effect`: applying it changes nothing", a.name),
                );
                self.diags.push(d);
            }
        }
        for p in &a.params {
            if !self.used_vars.contains(&p.name.key()) {
                self.warning(
                    DiagnosticKind::Suspicious,
                    p.name.span,
                    format!("parameter `?{}` of `{}` is never used", p.name, a.name),
                );
            }
        }
        self.scope.clear();
    }
}
