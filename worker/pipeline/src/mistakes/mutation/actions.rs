//! Mistakes in an action's precondition or effect: one top-level conjunct left out.

use std::collections::BTreeSet;

use pddl::ast::{Action, ConditionKind, EffectKind};

use super::FileKind;
use super::candidate::{Candidate, Change};
use super::parsed::{Parsed, key, span_range, squash};

impl Parsed<'_> {
    pub(super) fn drop_precondition(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        for action in &self.domain.actions {
            let Some(pre) = &action.precondition else { continue };
            let in_and = matches!(pre.kind, ConditionKind::And(_));
            for c in pre.conjuncts() {
                let predicates: BTreeSet<String> = c.atoms().iter().map(|a| key(&a.pred)).collect();
                // Whoever makes a dropped precondition true is affected by the mistake.
                let related =
                    predicates.iter().flat_map(|p| self.actions_changing(p, None)).collect();
                out.push(self.conjunct_removal(
                    action,
                    c.span,
                    in_and,
                    "precondition",
                    predicates,
                    related,
                ));
            }
        }
        out
    }

    pub(super) fn drop_effect(&self) -> Vec<Candidate> {
        let mut out = Vec::new();
        for action in &self.domain.actions {
            let Some(eff) = &action.effect else { continue };
            let in_and = matches!(eff.kind, EffectKind::And(_));
            for e in eff.conjuncts() {
                let mut predicates = BTreeSet::new();
                e.for_each_atom(|a, u| {
                    if u.is_change() {
                        predicates.insert(key(&a.pred));
                    }
                });
                // Whoever needs a dropped effect is affected by the mistake.
                let related = predicates.iter().flat_map(|p| self.actions_needing(p)).collect();
                out.push(
                    self.conjunct_removal(action, e.span, in_and, "effect", predicates, related),
                );
            }
        }
        out
    }

    /// The candidate that removes the conjunct at `span` from `action`'s `what`
    /// (`precondition` or `effect`); a lone conjunct (not in an `and`) becomes `(and)`.
    fn conjunct_removal(
        &self,
        action: &Action,
        span: pddl::Span,
        in_and: bool,
        what: &str,
        predicates: BTreeSet<String>,
        mut related: BTreeSet<String>,
    ) -> Candidate {
        let r = span_range(span);
        let written = squash(&self.text(FileKind::Domain, r.clone()));
        let change = if in_and {
            self.removal(FileKind::Domain, r)
        } else {
            Change { file: FileKind::Domain, range: r, text: "(and)".into() }
        };
        related.remove(action.name.as_str());
        Candidate {
            changes: vec![change],
            description: format!("dropped the {what} `{written}` of `{}`", action.name),
            action: Some(action.name.to_string()),
            predicates: predicates.into_iter().collect(),
            atoms: vec![written],
            related_actions: related.into_iter().collect(),
            ..Candidate::default()
        }
    }
}
