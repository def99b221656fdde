//! The plan's symbolic trajectory on the ground task: per step the operator's grounded
//! preconditions and effects (conditional effects that fire included), and the state after
//! each step. It answers the temporal tool (the most recent truth value of an atom up to a
//! step) and gives cross-validation its predicates.

use std::collections::HashMap;

use planner::Task;
use planner::search::state;
use serde::{Deserialize, Serialize};

/// One step, symbolically.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SymbolicStep {
    /// The step, `(action arg ...)`.
    pub step: String,
    /// Atoms that must hold before (`(not ...)` for negative preconditions); static atoms
    /// were compiled away by grounding and are not listed.
    pub preconditions: Vec<String>,
    /// Atoms made true, and `(not ...)` for atoms made false.
    pub effects: Vec<String>,
}

/// The plan's symbolic trajectory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Symbolic {
    /// The steps.
    pub steps: Vec<SymbolicStep>,
    /// Fact names.
    facts: Vec<String>,
    /// The state before step 1, then after each step (bit sets over facts).
    states: Vec<Vec<u64>>,
}

/// Why the plan does not run symbolically (the planner produced it, so this is a bug or a
/// plan from elsewhere).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SymbolicError {
    /// A step names no operator of the task.
    #[error("step {step}, `{action}`, is not an action of the grounded task")]
    UnknownStep {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        action: String,
    },
    /// A step is not applicable.
    #[error("step {step}, `{action}`, is not applicable in the state the plan reaches")]
    Inapplicable {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        action: String,
    },
}

fn op_name(task: &Task, op: &planner::task::Operator) -> String {
    let mut s = format!("({}", task.actions.get(op.action as usize).map_or("?", String::as_str));
    for &a in &op.args {
        s.push(' ');
        s.push_str(task.objects.get(a as usize).map_or("?", String::as_str));
    }
    s.push(')');
    s.to_ascii_lowercase()
}

fn holds(s: &[u64], f: u32) -> bool {
    s.get(f as usize / 64).is_some_and(|w| w >> (f % 64) & 1 == 1)
}

impl Symbolic {
    /// Runs `plan` on `task`.
    pub fn new(task: &Task, plan: &[String]) -> Result<Symbolic, SymbolicError> {
        let by_name: HashMap<String, usize> = task
            .ops
            .iter()
            .enumerate()
            .filter(|(_, op)| !op.artificial)
            .map(|(k, op)| (op_name(task, op), k))
            .collect();
        let mut states = vec![state::initial_state(task)];
        let mut steps = Vec::with_capacity(plan.len());
        for (k, text) in plan.iter().enumerate() {
            let key = text.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase();
            let err = || SymbolicError::UnknownStep { step: k + 1, action: text.clone() };
            let op = by_name.get(&key).and_then(|&i| task.ops.get(i)).ok_or_else(err)?;
            let before = states.last().cloned().unwrap_or_default();
            if !state::applicable(op, &before) {
                return Err(SymbolicError::Inapplicable { step: k + 1, action: text.clone() });
            }
            let name = |f: &u32| task.facts.get(*f as usize).cloned().unwrap_or_default();
            let not = |f: &u32| format!("(not {})", name(f));
            let mut preconditions: Vec<String> = op.pre_pos.iter().map(name).collect();
            preconditions.extend(op.pre_neg.iter().map(not));
            let mut effects: Vec<String> = op.add.iter().map(name).collect();
            effects.extend(op.del.iter().map(not));
            for c in &op.cond {
                let fires = c.cond_pos.iter().all(|f| holds(&before, *f))
                    && c.cond_neg.iter().all(|f| !holds(&before, *f));
                if fires {
                    effects.extend(c.add.iter().map(name));
                    effects.extend(c.del.iter().map(not));
                }
            }
            let mut after = Vec::new();
            state::apply(op, &before, &mut after);
            states.push(after);
            steps.push(SymbolicStep { step: key, preconditions, effects });
        }
        Ok(Symbolic { steps, facts: task.facts.clone(), states })
    }

    /// The truth of `atom` after `step` steps (0: initially), and the step that last set it
    /// (`None`: it has been so since the start). Atoms the task does not know (static or
    /// never reachable) are `None`.
    pub fn value_at(&self, atom: &str, step: usize) -> Option<(bool, Option<usize>)> {
        let key = atom.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase();
        let f = self.facts.iter().position(|x| x.to_ascii_lowercase() == key)? as u32;
        let last = step.min(self.states.len().saturating_sub(1));
        let value = holds(self.states.get(last)?, f);
        let set_by = (1..=last).rev().find(|&k| {
            let (a, b) = (self.states.get(k - 1), self.states.get(k));
            matches!((a, b), (Some(a), Some(b)) if holds(a, f) != holds(b, f))
        });
        Some((value, set_by))
    }
}
