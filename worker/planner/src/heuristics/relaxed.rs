//! The delete relaxation of a task, shared by the heuristics: propositions are the facts
//! plus a "false" proposition for each fact some condition needs false (achieved by the
//! operators that delete it); each operator becomes one relaxed operator for its
//! unconditional effects and one per conditional effect.

use crate::search::state::holds;
use crate::task::{FactId, OpId, Task};

/// A relaxed operator.
#[derive(Clone, Debug)]
pub struct RelaxedOp {
    /// Propositions needed.
    pub pre: Vec<u32>,
    /// Propositions achieved.
    pub eff: Vec<u32>,
    /// Its cost.
    pub cost: u32,
    /// The operator it comes from.
    pub op: OpId,
    /// Whether it is a conditional effect (not the operator's unconditional part).
    pub conditional: bool,
    /// Whether it is a derived predicate's rule (cost 0, not an operator: `op` is
    /// meaningless).
    pub axiom: bool,
}

/// The relaxed task.
#[derive(Clone, Debug)]
pub struct RelaxedTask {
    /// Number of propositions.
    pub n_props: usize,
    /// Number of facts (propositions `0..n_facts` are the facts).
    pub n_facts: usize,
    /// For each fact, its "false" proposition if one exists.
    pub neg_prop: Vec<Option<u32>>,
    /// The facts with a "false" proposition.
    pub negated_facts: Vec<(FactId, u32)>,
    /// Relaxed operators.
    pub ops: Vec<RelaxedOp>,
    /// Goal propositions.
    pub goal: Vec<u32>,
    /// For each proposition, the relaxed operators that need it.
    pub needed_by: Vec<Vec<u32>>,
    /// Relaxed operators with no precondition.
    pub no_pre: Vec<u32>,
}

/// How operator costs enter the relaxation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CostModel {
    /// The task's costs.
    Real,
    /// Every operator costs 1 (artificial goal operators 0), as lama-first does.
    Unit,
    /// Conditional effects cost 0 and unconditional parts the real cost: admissible.
    RealAdmissible,
}

impl RelaxedTask {
    /// Builds the relaxation of `task`.
    pub fn new(task: &Task, costs: CostModel) -> RelaxedTask {
        let n_facts = task.n_facts();
        let mut neg_prop = vec![None; n_facts];
        let mut n_props = n_facts as u32;
        let mut negated_facts = Vec::new();
        // A derived fact's "false" is not achieved by any operator; conditions that need
        // it false are taken as met (the relaxation over-approximates).
        let mut need_neg = |f: FactId, neg_prop: &mut Vec<Option<u32>>| {
            if neg_prop[f as usize].is_none()
                && !task.derived.get(f as usize).copied().unwrap_or(false)
            {
                neg_prop[f as usize] = Some(n_props);
                negated_facts.push((f, n_props));
                n_props += 1;
            }
        };
        for op in &task.ops {
            for &f in &op.pre_neg {
                need_neg(f, &mut neg_prop);
            }
            for c in &op.cond {
                for &f in &c.cond_neg {
                    need_neg(f, &mut neg_prop);
                }
            }
        }
        for &f in &task.goal_neg {
            need_neg(f, &mut neg_prop);
        }
        for ax in &task.axioms {
            for &f in &ax.neg {
                need_neg(f, &mut neg_prop);
            }
        }
        let mut ops = Vec::new();
        for (i, op) in task.ops.iter().enumerate() {
            let base_cost = match costs {
                CostModel::Unit => u32::from(!op.artificial),
                _ => op.cost,
            };
            let mut pre: Vec<u32> = op.pre_pos.clone();
            pre.extend(op.pre_neg.iter().filter_map(|&f| neg_prop[f as usize]));
            let mut eff: Vec<u32> = op.add.clone();
            eff.extend(op.del.iter().filter_map(|&f| neg_prop[f as usize]));
            ops.push(RelaxedOp {
                pre: pre.clone(),
                eff,
                cost: base_cost,
                op: i as OpId,
                conditional: false,
                axiom: false,
            });
            for c in &op.cond {
                let mut cpre = pre.clone();
                cpre.extend(&c.cond_pos);
                cpre.extend(c.cond_neg.iter().filter_map(|&f| neg_prop[f as usize]));
                cpre.sort_unstable();
                cpre.dedup();
                let mut ceff: Vec<u32> = c.add.clone();
                ceff.extend(c.del.iter().filter_map(|&f| neg_prop[f as usize]));
                if ceff.is_empty() {
                    continue;
                }
                let cost = if costs == CostModel::RealAdmissible { 0 } else { base_cost };
                ops.push(RelaxedOp {
                    pre: cpre,
                    eff: ceff,
                    cost,
                    op: i as OpId,
                    conditional: true,
                    axiom: false,
                });
            }
        }
        for ax in &task.axioms {
            let mut pre: Vec<u32> = ax.pos.clone();
            pre.extend(ax.neg.iter().filter_map(|&f| neg_prop[f as usize]));
            ops.push(RelaxedOp {
                pre,
                eff: vec![ax.head],
                cost: 0,
                op: OpId::MAX,
                conditional: false,
                axiom: true,
            });
        }
        let mut goal: Vec<u32> = task.goal_pos.clone();
        goal.extend(task.goal_neg.iter().filter_map(|&f| neg_prop[f as usize]));
        let mut needed_by = vec![Vec::new(); n_props as usize];
        let mut no_pre = Vec::new();
        for (i, op) in ops.iter().enumerate() {
            if op.pre.is_empty() {
                no_pre.push(i as u32);
            }
            for &p in &op.pre {
                needed_by[p as usize].push(i as u32);
            }
        }
        RelaxedTask {
            n_props: n_props as usize,
            n_facts,
            neg_prop,
            negated_facts,
            ops,
            goal,
            needed_by,
            no_pre,
        }
    }

    /// Calls `f` for every proposition true in `state`.
    #[inline]
    pub fn for_each_true(&self, state: &[u64], mut f: impl FnMut(u32)) {
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let b = bits.trailing_zeros();
                bits &= bits - 1;
                let fact = (w as u32) * 64 + b;
                if (fact as usize) < self.n_facts {
                    f(fact);
                }
            }
        }
        for &(fact, prop) in &self.negated_facts {
            if !holds(state, fact) {
                f(prop);
            }
        }
    }
}

/// The goal facts (as `(p a)` or `(not (p a))`) that the relaxation cannot reach from the
/// initial state.
pub fn unreachable_goal_facts(task: &Task) -> Vec<String> {
    let r = RelaxedTask::new(task, CostModel::Unit);
    let init = crate::search::state::initial_state(task);
    let mut reached = vec![false; r.n_props];
    r.for_each_true(&init, |p| reached[p as usize] = true);
    let mut changed = true;
    while changed {
        changed = false;
        for op in &r.ops {
            if op.pre.iter().all(|&p| reached[p as usize]) {
                for &e in &op.eff {
                    if !reached[e as usize] {
                        reached[e as usize] = true;
                        changed = true;
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    for &f in &task.goal_pos {
        if !reached[f as usize] {
            out.push(task.facts[f as usize].clone());
        }
    }
    for &f in &task.goal_neg {
        if let Some(p) = r.neg_prop[f as usize]
            && !reached[p as usize]
        {
            out.push(format!("(not {})", task.facts[f as usize]));
        }
    }
    out
}
