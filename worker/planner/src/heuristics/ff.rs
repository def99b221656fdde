//! The FF heuristic: additive costs of the relaxed task (h_add), a relaxed plan extracted
//! from the best supporters, its cost as the estimate, and its operators applicable in the
//! state as preferred operators (Hoffmann and Nebel 2001; Fast Downward's `ff`).

use super::queue::Queue;
use super::relaxed::{CostModel, RelaxedTask};
use crate::task::{OpId, Task};

const INF: u64 = u64::MAX;

// Costs are kept below `u32::MAX` so the queue's keys fit; saturating sums stay ordered.

/// The FF heuristic's state between evaluations.
pub struct FfHeuristic {
    relaxed: RelaxedTask,
    cost: Vec<u64>,
    supporter: Vec<u32>,
    unsat: Vec<u32>,
    op_sum: Vec<u64>,
    queue: Queue,
    marked_op: Vec<bool>,
    marked_prop: Vec<bool>,
    stack: Vec<u32>,
    preferred: Vec<OpId>,
}

impl FfHeuristic {
    /// The heuristic for `task` with the given cost model.
    pub fn new(task: &Task, costs: CostModel) -> FfHeuristic {
        let relaxed = RelaxedTask::new(task, costs);
        let n_props = relaxed.n_props;
        let n_ops = relaxed.ops.len();
        FfHeuristic {
            cost: vec![INF; n_props],
            supporter: vec![u32::MAX; n_props],
            unsat: vec![0; n_ops],
            op_sum: vec![0; n_ops],
            queue: Queue::default(),
            marked_op: vec![false; n_ops],
            marked_prop: vec![false; n_props],
            stack: Vec::new(),
            preferred: Vec::new(),
            relaxed,
        }
    }

    /// The estimate for `state`, or `None` if the goal is relaxed-unreachable (a dead end).
    /// Afterwards [`FfHeuristic::preferred`] holds the preferred operators.
    pub fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        self.preferred.clear();
        self.h_add(state);
        let r = &self.relaxed;
        if r.goal.iter().any(|&g| self.cost[g as usize] == INF) {
            return None;
        }
        // Relaxed plan extraction.
        self.marked_op.iter_mut().for_each(|m| *m = false);
        self.marked_prop.iter_mut().for_each(|m| *m = false);
        self.stack.clear();
        self.stack.extend(r.goal.iter().copied());
        let mut h: u64 = 0;
        while let Some(p) = self.stack.pop() {
            if self.marked_prop[p as usize] {
                continue;
            }
            self.marked_prop[p as usize] = true;
            let sup = self.supporter[p as usize];
            if sup == u32::MAX {
                continue; // true in the state
            }
            if !self.marked_op[sup as usize] {
                self.marked_op[sup as usize] = true;
                let op = &r.ops[sup as usize];
                h += u64::from(op.cost);
                if op.pre.iter().all(|&q| self.cost[q as usize] == 0) {
                    self.preferred.push(op.op);
                }
                self.stack.extend(op.pre.iter().copied());
            }
        }
        self.preferred.sort_unstable();
        self.preferred.dedup();
        Some(h)
    }

    /// The preferred operators of the last evaluation, ascending.
    pub fn preferred(&self) -> &[OpId] {
        &self.preferred
    }

    fn h_add(&mut self, state: &[u64]) {
        let r = &self.relaxed;
        self.cost.iter_mut().for_each(|c| *c = INF);
        self.supporter.iter_mut().for_each(|s| *s = u32::MAX);
        for (i, op) in r.ops.iter().enumerate() {
            self.unsat[i] = op.pre.len() as u32;
            self.op_sum[i] = 0;
        }
        self.queue.clear();
        let cost = &mut self.cost;
        let queue = &mut self.queue;
        r.for_each_true(state, |p| {
            cost[p as usize] = 0;
            queue.push(0, p);
        });
        for &o in &r.no_pre {
            let op = &r.ops[o as usize];
            let c = u64::from(op.cost);
            for &e in &op.eff {
                if c < self.cost[e as usize] {
                    self.cost[e as usize] = c;
                    self.supporter[e as usize] = o;
                    self.queue.push(c as u32, e);
                }
            }
        }
        while let Some((c, p)) = self.queue.pop() {
            let c = u64::from(c);
            if c > self.cost[p as usize] {
                continue;
            }
            for &o in &r.needed_by[p as usize] {
                let oi = o as usize;
                self.unsat[oi] -= 1;
                self.op_sum[oi] = self.op_sum[oi].saturating_add(c);
                if self.unsat[oi] == 0 {
                    let op = &r.ops[oi];
                    let total = self.op_sum[oi].saturating_add(u64::from(op.cost));
                    for &e in &op.eff {
                        if total < self.cost[e as usize] {
                            self.cost[e as usize] = total;
                            self.supporter[e as usize] = o;
                            self.queue.push(total.min(u64::from(u32::MAX - 1)) as u32, e);
                        }
                    }
                }
            }
        }
    }
}
