//! Relevance analysis: keeps only facts that can matter for the goal (goal facts, and the
//! conditions of operators that change a relevant fact, to a fixpoint) and only operators
//! that change a relevant fact, as Fast Downward's translator drops unimportant variables.
//! What is removed cannot influence whether or how the goal is reached.

use crate::task::{FactId, Operator, Task};

/// Removes irrelevant facts and operators from `task`, renumbering facts.
pub(crate) fn prune_irrelevant(task: &mut Task) {
    let n = task.n_facts();
    let mut relevant = vec![false; n];
    for &f in task.goal_pos.iter().chain(&task.goal_neg) {
        relevant[f as usize] = true;
    }
    let mut op_relevant = vec![false; task.ops.len()];
    let mut changed = true;
    while changed {
        changed = false;
        for (i, op) in task.ops.iter().enumerate() {
            let touches = |fs: &[FactId]| fs.iter().any(|&f| relevant[f as usize]);
            let main = touches(&op.add) || touches(&op.del);
            let conds: Vec<bool> =
                op.cond.iter().map(|c| touches(&c.add) || touches(&c.del)).collect();
            if !main && !conds.iter().any(|&c| c) {
                continue;
            }
            if !op_relevant[i] {
                op_relevant[i] = true;
                changed = true;
            }
            for &f in op.pre_pos.iter().chain(&op.pre_neg) {
                if !relevant[f as usize] {
                    relevant[f as usize] = true;
                    changed = true;
                }
            }
            for (c, &on) in op.cond.iter().zip(&conds) {
                if on {
                    for &f in c.cond_pos.iter().chain(&c.cond_neg) {
                        if !relevant[f as usize] {
                            relevant[f as usize] = true;
                            changed = true;
                        }
                    }
                }
            }
        }
    }
    let mut new_id = vec![u32::MAX; n];
    let mut facts = Vec::new();
    for (f, name) in task.facts.iter().enumerate() {
        if relevant[f] {
            new_id[f] = facts.len() as u32;
            facts.push(name.clone());
        }
    }
    let map = |fs: &[FactId]| -> Vec<FactId> {
        fs.iter().filter(|&&f| relevant[f as usize]).map(|&f| new_id[f as usize]).collect()
    };
    let ops: Vec<Operator> = task
        .ops
        .iter()
        .zip(&op_relevant)
        .filter(|(_, r)| **r)
        .map(|(op, _)| {
            let mut o = op.clone();
            o.pre_pos = map(&op.pre_pos);
            o.pre_neg = map(&op.pre_neg);
            o.add = map(&op.add);
            o.del = map(&op.del);
            o.cond = op
                .cond
                .iter()
                .map(|c| crate::task::CondEffect {
                    cond_pos: map(&c.cond_pos),
                    cond_neg: map(&c.cond_neg),
                    add: map(&c.add),
                    del: map(&c.del),
                })
                .filter(|c| !c.add.is_empty() || !c.del.is_empty())
                .collect();
            o
        })
        .collect();
    task.init = map(&task.init);
    task.goal_pos = map(&task.goal_pos);
    task.goal_neg = map(&task.goal_neg);
    task.facts = facts;
    task.ops = ops;
    task.stats.facts = task.facts.len();
    task.stats.operators = task.ops.len();
}
