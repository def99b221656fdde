//! Plan steps written as text, resolved to the ground operators that run them.
//!
//! Grounding splits an action whose precondition has a disjunction (`or`, or an `exists`
//! with several witnesses) into one operator per way it can hold, and those operators share
//! one name: `(place cap side_table)` may be several operators. A step therefore names a
//! set of operators, and the one that runs it is the first of them (in operator order) that
//! is applicable in the state the earlier steps reach. Their effects are the same; only the
//! preconditions (the witness) differ.

use std::collections::HashMap;

use crate::search::state::{applicable, initial_state, successor};
use crate::task::{OpId, Task};

/// Why a plan does not run in the ground task.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ResolveError {
    /// A step names no operator of the task.
    #[error("step {step}, `{action}`, is not an action of the grounded task")]
    UnknownStep {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        action: String,
    },
    /// No operator of the step's name is applicable.
    #[error("step {step}, `{action}`, is not applicable in the state the plan reaches")]
    Inapplicable {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        action: String,
    },
}

/// A step's lookup key: whitespace collapsed, lower case (PDDL names are case-insensitive).
pub fn step_key(text: &str) -> String {
    let spaced = text.replace('(', " ( ").replace(')', " ) ");
    let words: Vec<&str> = spaced.split_whitespace().collect();
    words.join(" ").replace("( ", "(").replace(" )", ")").to_ascii_lowercase()
}

/// The ground operators that run `plan` from the initial state, one per step: for each
/// step the first operator of its name that is applicable where the plan has got to.
pub fn resolve_plan(task: &Task, plan: &[String]) -> Result<Vec<OpId>, ResolveError> {
    let mut by_name: HashMap<String, Vec<OpId>> = HashMap::new();
    for (k, op) in task.ops.iter().enumerate() {
        if !op.artificial {
            by_name.entry(step_key(&task.op_name(k as OpId))).or_default().push(k as OpId);
        }
    }
    let mut state = initial_state(task);
    let mut next = Vec::new();
    let mut ops = Vec::with_capacity(plan.len());
    for (k, text) in plan.iter().enumerate() {
        let step = k + 1;
        let candidates = by_name
            .get(&step_key(text))
            .ok_or_else(|| ResolveError::UnknownStep { step, action: text.clone() })?;
        let (id, op) = candidates
            .iter()
            .filter_map(|&o| Some((o, task.ops.get(o as usize)?)))
            .find(|(_, op)| applicable(op, &state))
            .ok_or_else(|| ResolveError::Inapplicable { step, action: text.clone() })?;
        successor(task, op, &state, &mut next);
        std::mem::swap(&mut state, &mut next);
        ops.push(id);
    }
    Ok(ops)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // Tests fail by panicking.

    use super::*;

    fn task(domain: &str, problem: &str) -> Task {
        let a = pddl::analyze(pddl::Input { domain, problem: Some(problem), plan: None });
        assert!(!a.has_errors(), "{:?}", a.diagnostics);
        crate::ground(&a.domain, a.problem.as_ref().unwrap()).unwrap()
    }

    /// `place` needs the target to be a base (an `or`) or to rest on something (an
    /// `exists` with a witness per support): several operators share each name.
    const DOMAIN: &str = "(define (domain stack)
      (:requirements :typing :existential-preconditions :disjunctive-preconditions)
      (:types thing)
      (:predicates (on ?x - thing ?y - thing) (held ?x - thing) (base ?x - thing))
      (:action place :parameters (?x - thing ?y - thing)
        :precondition (and (held ?x)
                           (or (base ?y) (exists (?z - thing) (on ?y ?z))))
        :effect (and (on ?x ?y) (not (held ?x)))))";

    const PROBLEM: &str = "(define (problem p) (:domain stack)
      (:objects a b c t - thing)
      (:init (held a) (held c) (on b t) (base t))
      (:goal (and (on c t) (on a c))))";

    fn check(plan: &[&str], expected: Result<usize, ResolveError>) {
        let t = task(DOMAIN, PROBLEM);
        let plan: Vec<String> = plan.iter().map(|s| s.to_string()).collect();
        match (resolve_plan(&t, &plan), expected) {
            (Ok(ops), Ok(n)) => {
                assert_eq!(ops.len(), n);
                let mut state = initial_state(&t);
                for (o, text) in ops.iter().zip(&plan) {
                    assert_eq!(step_key(&t.op_name(*o)), step_key(text));
                    let op = &t.ops[*o as usize];
                    assert!(applicable(op, &state), "{text}");
                    let mut next = Vec::new();
                    successor(&t, op, &state, &mut next);
                    state = next;
                }
            }
            (got, want) => assert_eq!(got.map(|o| o.len()), want),
        }
    }

    #[test]
    fn a_step_resolves_to_a_variant_applicable_where_it_runs() {
        let t = task(DOMAIN, PROBLEM);
        let variants: Vec<&crate::task::Operator> = (0..t.ops.len())
            .filter(|&k| step_key(&t.op_name(k as OpId)) == "(place a c)")
            .map(|k| &t.ops[k])
            .collect();
        // The witnesses of `(exists (?z) (on c ?z))` are split (`(base c)` is static false).
        assert!(variants.len() >= 2, "{}", variants.len());
        // After step 1 only the witness `t` holds, and it is not the first variant: a lookup
        // that takes any one operator of the name gets this step wrong.
        let step1 = resolve_plan(&t, &["(place c t)".to_string()]).unwrap();
        let mut after = Vec::new();
        successor(&t, &t.ops[step1[0] as usize], &initial_state(&t), &mut after);
        let usable = variants.iter().filter(|op| applicable(op, &after)).count();
        assert_eq!(usable, 1);
        assert!(!applicable(variants[0], &after));
        check(&["(place c t)", "(PLACE  a C)"], Ok(2));
    }

    #[test]
    fn unknown_and_inapplicable_steps_say_which() {
        check(
            &["(place c t)", "(fly a)"],
            Err(ResolveError::UnknownStep { step: 2, action: "(fly a)".into() }),
        );
        check(
            &["(place a c)"],
            Err(ResolveError::Inapplicable { step: 1, action: "(place a c)".into() }),
        );
    }
}
