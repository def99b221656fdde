//! The plan's symbolic trajectory on the ground task: per step the operator's grounded
//! preconditions and effects (conditional effects that fire included), and the state after
//! each step. It answers the temporal tool (the most recent truth value of an atom up to a
//! step) and gives cross-validation its predicates.

use planner::Task;
use planner::search::state;
use planner::task::OpId;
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

/// Why a plan's operators do not run symbolically (the planner produced them, so this is a
/// bug).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SymbolicError {
    /// A step's operator is not one of the task's.
    #[error("step {step}: operator {op} is not one of the grounded task's")]
    UnknownOperator {
        /// The step, from 1.
        step: usize,
        /// The operator's index.
        op: OpId,
    },
    /// A step's operator is not applicable.
    #[error("step {step}, `{action}`, is not applicable in the state the plan reaches")]
    Inapplicable {
        /// The step, from 1.
        step: usize,
        /// The step's operator, `(action arg ...)`.
        action: String,
    },
}

fn holds(s: &[u64], f: u32) -> bool {
    s.get(f as usize / 64).is_some_and(|w| w >> (f % 64) & 1 == 1)
}

impl Symbolic {
    /// Runs the plan given as the ground operators that the planner applied (operators
    /// split from one action share its name, so the name alone does not say which ran; a
    /// plan written as text resolves through [`planner::resolve_plan`]).
    pub fn new(task: &Task, ops: &[OpId]) -> Result<Symbolic, SymbolicError> {
        let mut states = vec![state::initial_state(task)];
        let mut steps = Vec::with_capacity(ops.len());
        for (k, &id) in ops.iter().enumerate() {
            let op = task
                .ops
                .get(id as usize)
                .filter(|op| !op.artificial)
                .ok_or(SymbolicError::UnknownOperator { step: k + 1, op: id })?;
            let key = planner::resolve::step_key(&task.op_name(id));
            let before = states.last().cloned().unwrap_or_default();
            if !state::applicable(op, &before) {
                return Err(SymbolicError::Inapplicable { step: k + 1, action: key });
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
            state::successor(task, op, &before, &mut after);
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
