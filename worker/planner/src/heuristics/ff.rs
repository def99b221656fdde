//! The FF heuristic: additive costs of the relaxed task (h_add), a relaxed plan extracted
//! from the best supporters, its cost as the estimate, and its operators applicable in the
//! state as preferred operators (Hoffmann and Nebel 2001; Fast Downward's `ff`).
//!
//! The exploration stops once every goal proposition has its final cost (what the relaxed
//! plan needs is settled by then), and works on flat arrays: the relaxed operators'
//! preconditions, effects and the operators each proposition enables, each in one vector.

use super::queue::Queue;
use super::relaxed::{CostModel, RelaxedTask};
use crate::task::{OpId, Task};

const INF: u32 = u32::MAX;

/// Rows of `u32`s in one vector: row `i` is `data[start[i]..start[i + 1]]`.
struct Rows {
    start: Vec<u32>,
    data: Vec<u32>,
}

impl Rows {
    fn new<'a>(rows: impl Iterator<Item = &'a [u32]>) -> Rows {
        let mut start = vec![0u32];
        let mut data = Vec::new();
        for r in rows {
            data.extend_from_slice(r);
            start.push(data.len() as u32);
        }
        Rows { start, data }
    }

    #[inline]
    fn row(&self, i: usize) -> &[u32] {
        &self.data[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// The FF heuristic's state between evaluations.
pub struct FfHeuristic {
    relaxed: RelaxedTask,
    pre: Rows,
    eff: Rows,
    needed_by: Rows,
    op_cost: Vec<u32>,
    /// Distinct goal propositions.
    goal: Vec<u32>,
    is_goal: Vec<bool>,
    cost: Vec<u32>,
    supporter: Vec<u32>,
    unsat: Vec<u32>,
    op_sum: Vec<u32>,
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
        let pre = Rows::new(relaxed.ops.iter().map(|o| o.pre.as_slice()));
        let eff = Rows::new(relaxed.ops.iter().map(|o| o.eff.as_slice()));
        let needed_by = Rows::new(relaxed.needed_by.iter().map(Vec::as_slice));
        // Costs stay far below `u32::MAX` so sums saturate without wrapping into order.
        let op_cost = relaxed.ops.iter().map(|o| o.cost.min(1 << 24)).collect();
        let mut goal = relaxed.goal.clone();
        goal.sort_unstable();
        goal.dedup();
        let mut is_goal = vec![false; n_props];
        for &g in &goal {
            is_goal[g as usize] = true;
        }
        FfHeuristic {
            pre,
            eff,
            needed_by,
            op_cost,
            goal,
            is_goal,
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
        if self.goal.iter().any(|&g| self.cost[g as usize] == INF) {
            return None;
        }
        // Relaxed plan extraction.
        self.marked_op.iter_mut().for_each(|m| *m = false);
        self.marked_prop.iter_mut().for_each(|m| *m = false);
        self.stack.clear();
        self.stack.extend(self.goal.iter().copied());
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
                let op = &self.relaxed.ops[sup as usize];
                h += u64::from(op.cost);
                let pre = self.pre.row(sup as usize);
                if !op.axiom && pre.iter().all(|&q| self.cost[q as usize] == 0) {
                    self.preferred.push(op.op);
                }
                self.stack.extend_from_slice(pre);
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
        // Locals, so the inner loop keeps its slices in registers.
        let FfHeuristic {
            relaxed,
            pre,
            eff,
            needed_by,
            op_cost,
            goal,
            is_goal,
            cost,
            supporter,
            unsat,
            op_sum,
            queue,
            ..
        } = self;
        let (cost, supporter, unsat, op_sum) =
            (&mut cost[..], &mut supporter[..], &mut unsat[..], &mut op_sum[..]);
        let (op_cost, is_goal) = (&op_cost[..], &is_goal[..]);
        cost.fill(INF);
        supporter.fill(u32::MAX);
        for (u, w) in unsat.iter_mut().zip(pre.start.windows(2)) {
            *u = w[1] - w[0];
        }
        op_sum.fill(0);
        queue.clear();
        relaxed.for_each_true(state, |p| {
            cost[p as usize] = 0;
            queue.push(0, p);
        });
        for &o in &relaxed.no_pre {
            let c = op_cost[o as usize];
            for &e in eff.row(o as usize) {
                if c < cost[e as usize] {
                    cost[e as usize] = c;
                    supporter[e as usize] = o;
                    queue.push(c, e);
                }
            }
        }
        let mut goals_left = goal.len();
        while let Some((c, p)) = queue.pop() {
            if c > cost[p as usize] {
                continue;
            }
            if is_goal[p as usize] {
                goals_left -= 1;
                if goals_left == 0 {
                    // Every goal's cost is final, and so is all the relaxed plan needs.
                    break;
                }
            }
            for &o in needed_by.row(p as usize) {
                let oi = o as usize;
                let left = unsat[oi] - 1;
                unsat[oi] = left;
                let sum = op_sum[oi].saturating_add(c);
                op_sum[oi] = sum;
                if left == 0 {
                    let total = sum.saturating_add(op_cost[oi]).min(INF - 1);
                    for &e in eff.row(oi) {
                        let ce = &mut cost[e as usize];
                        if total < *ce {
                            *ce = total;
                            supporter[e as usize] = o;
                            queue.push(total, e);
                        }
                    }
                }
            }
        }
    }
}
