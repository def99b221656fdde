//! Checks of conditions, effects, atoms, terms and numeric expressions.

use super::{Checker, Requirement};
use crate::ast::{
    Atom, Condition, ConditionKind, Effect, EffectKind, NumExpr, NumericOp, Term, Typed,
};
use crate::diagnostic::{DiagnosticKind, FileRole, Note};
use crate::suggest::did_you_mean;
use crate::types::{OBJECT, TypeId};

impl Checker<'_> {
    pub(crate) fn check_condition(&mut self, c: &Condition) {
        match &c.kind {
            ConditionKind::Atom(a) => self.check_atom(a, false),
            ConditionKind::Equal(a, b) => {
                self.uses(Requirement::Equality, c.span, "`(= ...)`");
                self.check_term(a);
                self.check_term(b);
            }
            ConditionKind::Not(inner) => {
                if !matches!(inner.kind, ConditionKind::Equal(..) | ConditionKind::Error) {
                    self.uses(
                        Requirement::NegativePreconditions,
                        c.span,
                        "`(not ...)` in a condition",
                    );
                }
                self.check_condition(inner);
            }
            ConditionKind::And(parts) => {
                for p in parts {
                    self.check_condition(p);
                }
            }
            ConditionKind::Or(parts) => {
                self.uses(Requirement::DisjunctivePreconditions, c.span, "`(or ...)`");
                for p in parts {
                    self.check_condition(p);
                }
            }
            ConditionKind::Imply(a, b) => {
                self.uses(Requirement::DisjunctivePreconditions, c.span, "`(imply ...)`");
                self.check_condition(a);
                self.check_condition(b);
            }
            ConditionKind::Exists(vars, body) | ConditionKind::Forall(vars, body) => {
                let (req, what) = if matches!(c.kind, ConditionKind::Exists(..)) {
                    (Requirement::ExistentialPreconditions, "`(exists ...)`")
                } else {
                    (Requirement::UniversalPreconditions, "`(forall ...)` in a condition")
                };
                self.uses(req, c.span, what);
                let mark = self.scope.len();
                self.bind_quantified(vars);
                self.check_condition(body);
                self.scope.truncate(mark);
            }
            ConditionKind::Compare(_, a, b) => {
                self.uses(Requirement::NumericFluents, c.span, "a numeric comparison");
                self.check_num(a);
                self.check_num(b);
            }
            ConditionKind::Error => {}
        }
    }

    fn bind_quantified(&mut self, vars: &[Typed]) {
        for v in vars {
            if let Some((_, _, outer)) = self.scope.iter().find(|(k, _, _)| *k == v.name.key()) {
                let loc = self.loc(*outer);
                let w = self.warning(
                    DiagnosticKind::Suspicious,
                    v.name.span,
                    format!("`?{}` shadows a variable of the same name", v.name),
                );
                w.notes.push(Note { location: loc, message: "the outer variable".into() });
            }
        }
        self.bind(vars, "quantified variable");
    }

    pub(crate) fn check_effect(&mut self, e: &Effect) {
        match &e.kind {
            EffectKind::And(parts) => {
                for p in parts {
                    self.check_effect(p);
                }
            }
            EffectKind::Add(a) | EffectKind::Delete(a) => {
                self.check_atom(a, true);
            }
            EffectKind::Forall(vars, body) => {
                self.uses(Requirement::ConditionalEffects, e.span, "`(forall ...)` in an effect");
                let mark = self.scope.len();
                self.bind_quantified(vars);
                self.check_effect(body);
                self.scope.truncate(mark);
            }
            EffectKind::When(cond, body) => {
                self.uses(Requirement::ConditionalEffects, e.span, "`(when ...)`");
                self.check_condition(cond);
                self.check_effect(body);
            }
            EffectKind::Numeric(op, target, value) => {
                if target.pred.is("total-cost") {
                    self.uses(Requirement::ActionCosts, e.span, "`(total-cost)`");
                    if *op != NumericOp::Increase {
                        self.error(
                            DiagnosticKind::UnsupportedConstruct,
                            e.span,
                            format!(
                                "`(total-cost)` can only be increased, not changed with `{}`",
                                op.keyword()
                            ),
                        );
                    }
                    if let NumExpr::Number(v, span) = value
                        && *v < 0.0
                    {
                        self.error(
                            DiagnosticKind::InvalidNumber,
                            *span,
                            "action costs must not be negative",
                        );
                    }
                } else {
                    self.uses(Requirement::NumericFluents, e.span, "a numeric effect");
                }
                self.check_fluent(target);
                self.check_num(value);
            }
            EffectKind::Error => {}
        }
    }

    fn check_num(&mut self, e: &NumExpr) {
        match e {
            NumExpr::Fluent(a) => self.check_fluent(a),
            NumExpr::Binary(_, a, b, _) => {
                self.check_num(a);
                self.check_num(b);
            }
            NumExpr::Neg(a, _) => self.check_num(a),
            NumExpr::Number(..) | NumExpr::Error(_) => {}
        }
    }

    fn check_fluent(&mut self, a: &Atom) {
        let d = self.domain;
        let Some(&i) = self.functions.get(&a.pred.key()) else {
            let hint = did_you_mean(&a.pred.text, d.functions.iter().map(|f| f.name.as_str()));
            let is_pred = self.predicates.contains_key(&a.pred.key());
            let declare = if a.pred.is("total-cost") {
                "declare it: `(:functions (total-cost) - number)`".to_string()
            } else {
                format!("declare it in `(:functions ...)`, e.g. `({}) - number`", a.pred)
            };
            let e = self.error(
                DiagnosticKind::UndeclaredFunction,
                a.pred.span,
                format!("undeclared function `{}`", a.pred),
            );
            e.hints.extend(hint);
            if is_pred {
                e.hints.push(format!("`{}` is a predicate, not a function", a.pred));
            }
            e.hints.push(declare);
            for t in &a.args {
                self.check_term(t);
            }
            return;
        };
        let decl = &d.functions[i];
        self.check_args(a, &decl.params, decl.span, "function");
    }

    /// Checks an atom: declared predicate, arity, argument types.
    pub(crate) fn check_atom(&mut self, a: &Atom, in_effect: bool) {
        let d = self.domain;
        let key = a.pred.key();
        let Some(&i) = self.predicates.get(&key) else {
            self.undeclared_predicate(a);
            for t in &a.args {
                self.check_term(t);
            }
            return;
        };
        if in_effect && self.derived.contains_key(&key) {
            self.error(
                DiagnosticKind::UnsupportedConstruct,
                a.span,
                format!("`{}` is a derived predicate: actions cannot change it", a.pred),
            );
        }
        let decl = &d.predicates[i];
        self.check_args(a, &decl.params, decl.span, "predicate");
    }

    fn undeclared_predicate(&mut self, a: &Atom) {
        let d = self.domain;
        let hint = did_you_mean(&a.pred.text, d.predicates.iter().map(|p| p.name.as_str()));
        let mut hints: Vec<String> = hint.into_iter().collect();
        if self.functions.contains_key(&a.pred.key()) {
            hints.push(format!("`{}` is a function, not a predicate", a.pred));
        }
        if self.actions.contains_key(&a.pred.key()) {
            hints.push(format!("`{}` is an action, not a predicate", a.pred));
        }
        if d.predicates.len() <= 15 && !d.predicates.is_empty() {
            let sigs: Vec<String> = d.predicates.iter().map(signature).collect();
            hints.push(format!("declared predicates: {}", sigs.join(" ")));
        }
        let in_domain = self.file == FileRole::Domain;
        let e = self.error(
            DiagnosticKind::UndeclaredPredicate,
            a.pred.span,
            format!("undeclared predicate `{}`", a.pred),
        );
        e.label = Some("not in `(:predicates ...)`".into());
        e.hints.extend(hints);
        if in_domain {
            let params: Vec<String> = (0..a.args.len()).map(|i| format!("?x{}", i + 1)).collect();
            let sig = if params.is_empty() {
                format!("({})", a.pred)
            } else {
                format!("({} {})", a.pred, params.join(" "))
            };
            e.hints.push(format!("if it is new, declare it in `(:predicates ...)`, e.g. `{sig}`"));
        }
    }

    fn check_args(&mut self, a: &Atom, params: &[Typed], decl_span: crate::span::Span, what: &str) {
        let decl_loc = self.loc_in(FileRole::Domain, decl_span);
        if a.args.len() != params.len() {
            let sig = signature_of(&a.pred.text, params);
            let e = self.error(
                DiagnosticKind::ArityMismatch,
                a.span,
                format!(
                    "{what} `{}` takes {} argument{}, but {} {} given",
                    a.pred,
                    params.len(),
                    if params.len() == 1 { "" } else { "s" },
                    a.args.len(),
                    if a.args.len() == 1 { "is" } else { "are" }
                ),
            );
            e.hints.push(format!("declared as `{sig}`"));
            e.notes.push(Note {
                location: decl_loc,
                message: format!("`{}` is declared here", a.pred),
            });
            for t in &a.args {
                self.check_term(t);
            }
            return;
        }
        for (idx, (t, p)) in a.args.iter().zip(params).enumerate() {
            let Some(term_types) = self.check_term(t) else { continue };
            let want = self.types.resolve(p.ty.as_ref());
            if want.is_empty() || term_types.is_empty() || want == [OBJECT] {
                continue;
            }
            self.check_arg_type(a, idx, t, &term_types, &want, decl_loc);
        }
    }

    fn check_arg_type(
        &mut self,
        a: &Atom,
        idx: usize,
        t: &Term,
        have: &[TypeId],
        want: &[TypeId],
        decl_loc: crate::diagnostic::Location,
    ) {
        let is_var = matches!(t, Term::Var(_));
        let fits = if is_var {
            self.types.variable_fits(have, want)
        } else {
            self.types.object_fits(have, want)
        };
        if fits {
            return;
        }
        let want_s = self.types.show(want);
        let have_s = self.types.show(have);
        let message = format!(
            "argument {} of `{}` must be of type `{want_s}`, but `{t}` is of type `{have_s}`",
            idx + 1,
            a.pred
        );
        let note = Note { location: decl_loc, message: format!("`{}` is declared here", a.pred) };
        if is_var && self.types.overlaps(have, want) {
            let w = self.warning(DiagnosticKind::TypeMismatch, t.span(), message);
            w.hints.push(format!(
                "the atom can only hold for `{t}` of type `{want_s}`; declare `{t}` as `{want_s}` if that is meant"
            ));
            w.notes.push(note);
        } else {
            let e = self.error(DiagnosticKind::TypeMismatch, t.span(), message);
            e.notes.push(note);
        }
    }

    /// Checks a term and returns its types (`None` if undeclared).
    pub(crate) fn check_term(&mut self, t: &Term) -> Option<Vec<TypeId>> {
        match t {
            Term::Var(n) => {
                let key = n.key();
                if let Some((_, types, _)) = self.scope.iter().rev().find(|(k, _, _)| *k == key) {
                    let types = types.clone();
                    if !self.used_vars.contains(&key) {
                        self.used_vars.push(key);
                    }
                    return Some(types);
                }
                let mut names: Vec<String> = Vec::new();
                for (k, _, _) in &self.scope {
                    if !names.iter().any(|n| n == k.as_str()) {
                        names.push(k.to_string());
                    }
                }
                let hint = did_you_mean(&n.text, names.iter().map(String::as_str))
                    .map(|h| h.replacen('`', "`?", 1));
                let file = self.file;
                let e = self.error(
                    DiagnosticKind::UndeclaredVariable,
                    n.span,
                    format!("undeclared variable `?{n}`"),
                );
                e.hints.extend(hint);
                if !names.is_empty() {
                    let shown: Vec<String> = names.iter().map(|n| format!("?{n}")).collect();
                    e.hints.push(format!("variables in scope: {}", shown.join(" ")));
                }
                match file {
                    FileRole::Domain => {
                        e.hints.push(format!("add `?{n}` to the action's `:parameters` or bind it with `exists`/`forall`"));
                    }
                    _ => e.hints.push("the goal is ground: use object names, or bind the variable with `exists`/`forall`".to_string()),
                }
                None
            }
            Term::Const(n) => {
                let key = n.key();
                if let Some(info) = self.objects.get(&key) {
                    return Some(info.types.clone());
                }
                let names: Vec<&str> =
                    self.domain.constants.iter().map(|c| c.name.as_str()).collect();
                let all: Vec<String> = self.objects.keys().map(|k| k.to_string()).collect();
                if self.file == FileRole::Domain {
                    let hint = did_you_mean(&n.text, names.iter().copied());
                    let e = self.error(
                        DiagnosticKind::UndeclaredConstant,
                        n.span,
                        format!("`{n}` is neither a variable nor a constant of the domain"),
                    );
                    e.hints.extend(hint);
                    e.hints.push(format!(
                        "write `?{n}` for a parameter, or declare `{n}` in `(:constants ...)`"
                    ));
                } else {
                    let hint = did_you_mean(&n.text, all.iter().map(String::as_str));
                    let e = self.error(
                        DiagnosticKind::UndeclaredObject,
                        n.span,
                        format!("undeclared object `{n}`"),
                    );
                    e.label = Some("not in `(:objects ...)` nor a domain constant".into());
                    e.hints.extend(hint);
                    if all.len() <= 20 && !all.is_empty() {
                        let mut sorted = all.clone();
                        sorted.sort();
                        e.hints.push(format!("declared objects: {}", sorted.join(" ")));
                    }
                }
                None
            }
        }
    }
}

/// `(name ?a - t ?b)` for a predicate declaration.
pub(crate) fn signature(p: &crate::ast::PredicateDecl) -> String {
    signature_of(&p.name.text, &p.params)
}

pub(crate) fn signature_of(name: &str, params: &[Typed]) -> String {
    let mut s = format!("({name}");
    for p in params {
        s.push_str(&format!(" ?{}", p.name));
        if let Some(ty) = &p.ty {
            s.push_str(&format!(" - {ty}"));
        }
    }
    s.push(')');
    s
}
