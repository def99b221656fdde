//! Checks of a problem against its domain: name, objects, initial state, goal, metric.

use rustc_hash::FxHashMap;

use super::{Checker, Requirement, RequirementSet};
use crate::ast::{InitEntry, NumExpr, Problem, Term};
use crate::diagnostic::{Diagnostic, DiagnosticKind, FileRole, Note};
use crate::span::Span;

impl Checker<'_> {
    pub(crate) fn check_problem(&mut self, p: &Problem) {
        self.file = FileRole::Problem;
        self.declared = self.declared.union(RequirementSet::from_names(&p.requirements));
        if !p.domain.text.is_empty()
            && !self.domain.name.text.is_empty()
            && p.domain != self.domain.name
        {
            let loc = self.loc_in(FileRole::Domain, self.domain.name.span);
            let d = Diagnostic::error(
                DiagnosticKind::DomainNameMismatch,
                self.loc(p.domain.span),
                format!(
                    "the problem is for domain `{}`, but the domain is called `{}`",
                    p.domain, self.domain.name
                ),
            )
            .with_hint(format!("write `(:domain {})`", self.domain.name))
            .with_note(loc, "the domain's name");
            self.diags.push(d);
        }
        self.declare_objects(p, true);
        self.file = FileRole::Problem;
        self.scope.clear();
        // Spans, located only when a duplicate is reported: locating every atom is a scan of
        // its line each, quadratic in a problem written on one line.
        let mut seen: FxHashMap<String, Span> = FxHashMap::default();
        for entry in &p.init {
            match entry {
                InitEntry::Atom(a) => {
                    let mut ground = true;
                    for t in &a.args {
                        if let Term::Var(v) = t {
                            ground = false;
                            self.error(
                                DiagnosticKind::NonGroundInit,
                                v.span,
                                format!("the initial state is ground: `?{v}` is a variable"),
                            )
                            .hints
                            .push("list the true facts with object names".into());
                        }
                    }
                    if !ground {
                        continue;
                    }
                    if self.derived.contains_key(&a.pred.key()) {
                        self.error(
                            DiagnosticKind::UnsupportedConstruct,
                            a.span,
                            format!("`{}` is a derived predicate: its truth follows from its rule, not from `(:init`", a.pred),
                        );
                    }
                    self.check_atom(a, false);
                    let key = a.to_string().to_ascii_lowercase();
                    if let Some(first) = seen.get(&key) {
                        let first = self.loc(*first);
                        let w = self.warning(
                            DiagnosticKind::Suspicious,
                            a.span,
                            format!("`{a}` is listed twice in the initial state"),
                        );
                        w.notes.push(Note { location: first, message: "first listed here".into() });
                    } else {
                        seen.insert(key, a.span);
                    }
                }
                InitEntry::Not(a, span) => {
                    self.check_atom(a, false);
                    self.warning(
                        DiagnosticKind::Suspicious,
                        *span,
                        format!("`(not {a})` in the initial state has no effect: facts not listed are false"),
                    );
                }
                InitEntry::Assign(f, value, span) => {
                    if f.pred.is("total-cost") {
                        self.uses(Requirement::ActionCosts, *span, "`(total-cost)`");
                    } else if !self.declared.has(Requirement::ActionCosts) {
                        self.uses(Requirement::NumericFluents, *span, "a numeric fluent");
                    }
                    if let (NumExpr::Number(v, vspan), true) = (value, f.pred.is("total-cost"))
                        && *v != 0.0
                    {
                        self.warning(
                            DiagnosticKind::Suspicious,
                            *vspan,
                            "`(total-cost)` usually starts at 0",
                        );
                    }
                    let atom = crate::ast::Atom {
                        pred: f.pred.clone(),
                        args: f.args.clone(),
                        span: f.span,
                    };
                    self.check_init_fluent(&atom);
                }
                InitEntry::Error(_) => {}
            }
        }
        if let Some(goal) = &p.goal {
            self.check_condition(goal);
        }
        if let Some(m) = &p.metric
            && let NumExpr::Fluent(a) = &m.expr
            && a.pred.is("total-cost")
        {
            self.uses(Requirement::ActionCosts, m.span, "`(:metric ...)` on `(total-cost)`");
        }
        self.scope.clear();
    }

    fn check_init_fluent(&mut self, a: &crate::ast::Atom) {
        let cond = crate::ast::Condition {
            kind: crate::ast::ConditionKind::Compare(
                crate::ast::CompareOp::Eq,
                NumExpr::Fluent(Box::new(a.clone())),
                NumExpr::Number(0.0, a.span),
            ),
            span: a.span,
        };
        // A comparison checks its function term like any other use; the requirement was
        // already recorded above, so only the declaration checks speak.
        let before = self.reported_reqs.clone();
        self.reported_reqs.push(Requirement::NumericFluents);
        self.check_condition(&cond);
        self.reported_reqs = before;
    }
}
