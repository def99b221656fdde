//! Finding the operators applicable in a state without testing every operator: each
//! operator is filed under one of its positive preconditions (the one fewest operators
//! share), and only the files of true facts are tested.

use super::state::{applicable, holds};
use crate::task::{OpId, Task};

/// An index from facts to the operators that need them.
pub struct SuccessorGenerator {
    by_fact: Vec<Vec<OpId>>,
    unconditional: Vec<OpId>,
}

impl SuccessorGenerator {
    /// Builds the index for `task`.
    pub fn new(task: &Task) -> SuccessorGenerator {
        let n = task.n_facts();
        let mut uses = vec![0u32; n];
        for op in &task.ops {
            for &f in &op.pre_pos {
                uses[f as usize] += 1;
            }
        }
        let mut by_fact = vec![Vec::new(); n];
        let mut unconditional = Vec::new();
        for (i, op) in task.ops.iter().enumerate() {
            match op.pre_pos.iter().min_by_key(|&&f| (uses[f as usize], f)) {
                Some(&f) => by_fact[f as usize].push(i as OpId),
                None => unconditional.push(i as OpId),
            }
        }
        SuccessorGenerator { by_fact, unconditional }
    }

    /// Appends the operators applicable in `state` to `out`, in ascending order.
    pub fn applicable(&self, task: &Task, state: &[u64], out: &mut Vec<OpId>) {
        out.clear();
        for &op in &self.unconditional {
            if applicable(&task.ops[op as usize], state) {
                out.push(op);
            }
        }
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let b = bits.trailing_zeros();
                bits &= bits - 1;
                let f = (w as u32) * 64 + b;
                let Some(ops) = self.by_fact.get(f as usize) else { continue };
                for &op in ops {
                    if applicable(&task.ops[op as usize], state) {
                        out.push(op);
                    }
                }
            }
        }
        debug_assert!(out.iter().all(|&o| holds_all(task, o, state)));
        out.sort_unstable();
    }
}

fn holds_all(task: &Task, op: OpId, state: &[u64]) -> bool {
    task.ops[op as usize].pre_pos.iter().all(|&f| holds(state, f))
}
