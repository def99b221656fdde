//! Mistakes in the goal: replaced by atoms that already hold initially, or a memory
//! predicate's conjunct left out (with the effects that set it, when nothing needs them).

use std::collections::BTreeSet;

use pddl::ast::{Atom, Condition, ConditionKind, EffectKind, EffectUse};

use super::FileKind;
use super::candidate::{Candidate, Change};
use super::parsed::{Parsed, key, span_range, squash};

impl Parsed<'_> {
    /// Whether a goal conjunct holds in the initial state (closed world).
    fn holds_initially(&self, c: &Condition, stated: &BTreeSet<String>) -> bool {
        match &c.kind {
            ConditionKind::Atom(a) => stated.contains(&a.to_string().to_ascii_lowercase()),
            ConditionKind::Not(inner) => match &inner.kind {
                ConditionKind::Atom(a) => !stated.contains(&a.to_string().to_ascii_lowercase()),
                _ => false,
            },
            _ => false,
        }
    }

    pub(super) fn trivial_goal(&self) -> Vec<Candidate> {
        let Some(goal) = &self.problem.goal else { return Vec::new() };
        let init: Vec<&Atom> = self.problem.init_atoms().collect();
        let stated: BTreeSet<String> =
            init.iter().map(|a| a.to_string().to_ascii_lowercase()).collect();
        let wrap = |kind| Condition { kind, span: pddl::Span::default() };
        let mut goals: Vec<Condition> = Vec::new();
        // The goal's own conjuncts that already hold: the task's change forgotten.
        let kept: Vec<Condition> =
            goal.conjuncts().iter().filter(|c| self.holds_initially(c, &stated)).cloned().collect();
        if !kept.is_empty() && kept.len() < goal.conjuncts().len() {
            goals.push(if kept.len() == 1 {
                kept[0].clone()
            } else {
                wrap(ConditionKind::And(kept))
            });
        }
        // Or one fact of the initial state.
        goals.extend(init.iter().map(|a| wrap(ConditionKind::Atom((*a).clone()))));
        let original = squash(&self.text(FileKind::Problem, span_range(goal.span)));
        goals
            .into_iter()
            .map(|g| {
                let text = pddl::printer::print_condition(&g);
                let atoms = g.atoms();
                Candidate {
                    changes: vec![Change {
                        file: FileKind::Problem,
                        range: span_range(goal.span),
                        text: text.clone(),
                    }],
                    description: format!("replaced the goal by `{text}`, which holds initially"),
                    predicates: atoms
                        .iter()
                        .map(|a| key(&a.pred))
                        .collect::<BTreeSet<_>>()
                        .into_iter()
                        .collect(),
                    atoms: vec![original.clone()],
                    introduced: Some(text),
                    ..Candidate::default()
                }
            })
            .collect()
    }

    pub(super) fn missing_memory_predicate(&self) -> Vec<Candidate> {
        let Some(goal) = &self.problem.goal else { return Vec::new() };
        let is_and = matches!(goal.kind, ConditionKind::And(_));
        let mut out = Vec::new();
        for c in goal.conjuncts() {
            let ConditionKind::Atom(atom) = &c.kind else { continue };
            let pred = key(&atom.pred);
            let setters = self.actions_changing(&pred, Some(EffectUse::Add));
            // It only records that a step happened: set, never unset, false at first, and
            // never required to be false (`on` in a task that only ever puts things down is
            // not a memory predicate: grasping needs nothing on top).
            let memory = !setters.is_empty()
                && self.actions_changing(&pred, Some(EffectUse::Delete)).is_empty()
                && !self.problem.init_atoms().any(|a| a.pred.is(&pred))
                && !self.needed_false(&pred);
            if !memory {
                continue;
            }
            let r = span_range(c.span);
            let written = self.text(FileKind::Problem, r.clone());
            let mut changes = vec![if is_and {
                self.removal(FileKind::Problem, r)
            } else {
                Change { file: FileKind::Problem, range: r, text: "(and)".into() }
            }];
            // Nothing needs it: the draft never had it, so its effects go too.
            let needed = !self.actions_needing(&pred).is_empty();
            let mut effects = 0;
            if !needed {
                for action in &self.domain.actions {
                    let Some(eff) = &action.effect else { continue };
                    let is_and = matches!(eff.kind, EffectKind::And(_));
                    for e in eff.conjuncts() {
                        if matches!(&e.kind, EffectKind::Add(a) if a.pred.is(&pred)) {
                            changes.push(if is_and {
                                self.removal(FileKind::Domain, span_range(e.span))
                            } else {
                                Change {
                                    file: FileKind::Domain,
                                    range: span_range(e.span),
                                    text: "(and)".into(),
                                }
                            });
                            effects += 1;
                        }
                    }
                }
            }
            let also = match effects {
                0 => String::new(),
                1 => format!(" and the effect of `{}` that sets it", setters.join("`, `")),
                _ => {
                    format!(" and the {effects} effects of `{}` that set it", setters.join("`, `"))
                }
            };
            out.push(Candidate {
                changes,
                description: format!(
                    "left the memory predicate `{pred}` out of the goal (`{written}`){also}"
                ),
                predicates: vec![pred],
                atoms: vec![written],
                related_actions: setters,
                ..Candidate::default()
            });
        }
        out
    }
}
