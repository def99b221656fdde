//! Strong stubborn sets (Wehrle and Helmert 2014; Fast Downward's `stubborn_sets_simple`):
//! a pruning of the successors of a state that keeps at least one optimal plan, so A* stays
//! optimal. A stubborn set starts with the achievers of one unsatisfied goal; an applicable
//! operator in it brings in every operator it interferes with, an inapplicable one the
//! achievers of one of its unsatisfied preconditions. Only applicable operators in the set
//! are expanded. Tasks with conditional effects are not pruned. When pruning removes little
//! after a while, it switches itself off (as Fast Downward does), saving its cost.

use super::state::holds;
use crate::task::{FactId, OpId, Task};

/// Expansions after which the pruning ratio is judged.
const TRIAL_EXPANSIONS: u64 = 1000;
/// The least fraction of successors pruning must remove to stay on.
const MIN_PRUNED_RATIO: f64 = 0.2;

/// Per-fact operator lists and per-operator interference, computed on demand.
pub struct StubbornSets {
    adders: Vec<Vec<OpId>>,
    deleters: Vec<Vec<OpId>>,
    needers: Vec<Vec<OpId>>,
    neg_needers: Vec<Vec<OpId>>,
    interference: Vec<Option<Vec<OpId>>>,
    in_set: Vec<bool>,
    queue: Vec<OpId>,
    enabled: bool,
    expansions: u64,
    generated: u64,
    kept: u64,
}

impl StubbornSets {
    /// Prepares pruning for `task` (disabled if it has conditional effects).
    pub fn new(task: &Task) -> StubbornSets {
        let n = task.n_facts();
        let mut adders = vec![Vec::new(); n];
        let mut deleters = vec![Vec::new(); n];
        let mut needers = vec![Vec::new(); n];
        let mut neg_needers = vec![Vec::new(); n];
        for (i, op) in task.ops.iter().enumerate() {
            let i = i as OpId;
            op.add.iter().for_each(|&f| adders[f as usize].push(i));
            op.del.iter().for_each(|&f| deleters[f as usize].push(i));
            op.pre_pos.iter().for_each(|&f| needers[f as usize].push(i));
            op.pre_neg.iter().for_each(|&f| neg_needers[f as usize].push(i));
        }
        StubbornSets {
            adders,
            deleters,
            needers,
            neg_needers,
            interference: vec![None; task.ops.len()],
            in_set: vec![false; task.ops.len()],
            queue: Vec::new(),
            enabled: !task.has_conditional_effects(),
            expansions: 0,
            generated: 0,
            kept: 0,
        }
    }

    /// Whether pruning is (still) on.
    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// The operators `op` interferes with: those it disables or conflicts with, and those
    /// that disable it.
    fn interfering(&mut self, task: &Task, op: OpId) -> &[OpId] {
        if self.interference[op as usize].is_none() {
            let o = &task.ops[op as usize];
            let mut out: Vec<OpId> = Vec::new();
            for &f in &o.del {
                out.extend(&self.needers[f as usize]); // `op` disables them
                out.extend(&self.adders[f as usize]); // conflict
            }
            for &f in &o.add {
                out.extend(&self.neg_needers[f as usize]); // `op` disables them
                out.extend(&self.deleters[f as usize]); // conflict
            }
            for &f in &o.pre_pos {
                out.extend(&self.deleters[f as usize]); // they disable `op`
            }
            for &f in &o.pre_neg {
                out.extend(&self.adders[f as usize]); // they disable `op`
            }
            out.sort_unstable();
            out.dedup();
            out.retain(|&x| x != op);
            self.interference[op as usize] = Some(out);
        }
        self.interference[op as usize].as_deref().unwrap_or(&[])
    }

    fn add(&mut self, op: OpId) {
        if !self.in_set[op as usize] {
            self.in_set[op as usize] = true;
            self.queue.push(op);
        }
    }

    /// The achievers of an unsatisfied literal: adders of a false fact, deleters of a true
    /// fact that must be false.
    fn add_achievers(&mut self, fact: FactId, positive: bool) {
        let list =
            if positive { &self.adders[fact as usize] } else { &self.deleters[fact as usize] };
        for i in 0..list.len() {
            let op = if positive {
                self.adders[fact as usize][i]
            } else {
                self.deleters[fact as usize][i]
            };
            self.add(op);
        }
    }

    /// Keeps in `applicable` only the operators of a strong stubborn set of `state`.
    pub fn prune(&mut self, task: &Task, state: &[u64], applicable: &mut Vec<OpId>) {
        if !self.enabled {
            return;
        }
        let before = applicable.len();
        // An unsatisfied goal literal to start from.
        let start = task
            .goal_pos
            .iter()
            .find(|&&f| !holds(state, f))
            .map(|&f| (f, true))
            .or_else(|| task.goal_neg.iter().find(|&&f| holds(state, f)).map(|&f| (f, false)));
        let Some((fact, positive)) = start else { return };
        self.queue.clear();
        self.add_achievers(fact, positive);
        let mut next = 0;
        while next < self.queue.len() {
            let op = self.queue[next];
            next += 1;
            let o = &task.ops[op as usize];
            let unsatisfied = o
                .pre_pos
                .iter()
                .find(|&&f| !holds(state, f))
                .map(|&f| (f, true))
                .or_else(|| o.pre_neg.iter().find(|&&f| holds(state, f)).map(|&f| (f, false)));
            match unsatisfied {
                Some((f, pos)) => self.add_achievers(f, pos),
                None => {
                    let n = self.interfering(task, op).len();
                    for i in 0..n {
                        let other = self.interference[op as usize].as_ref().map_or(0, |v| v[i]);
                        self.add(other);
                    }
                }
            }
        }
        applicable.retain(|&op| self.in_set[op as usize]);
        for &op in &self.queue {
            self.in_set[op as usize] = false;
        }
        self.expansions += 1;
        self.generated += before as u64;
        self.kept += applicable.len() as u64;
        if self.expansions == TRIAL_EXPANSIONS {
            let pruned = 1.0 - self.kept as f64 / self.generated.max(1) as f64;
            if pruned < MIN_PRUNED_RATIO {
                self.enabled = false;
            }
        }
    }
}
