//! Making a found plan shorter or cheaper: its loops cut, detours through neighbouring
//! states shortcut ([`super::neighbourhood`]), greedy action elimination (drop a step and the
//! later steps it enabled, keep the result if it still reaches the goal), then weighted A*
//! with FF under the best cost so far for w = 5, 3, 2, 1 (as LAMA iterates), each with a
//! fixed expansion budget so the result stays deterministic, and the best plan of those
//! shortcut and eliminated again.

use super::lazy::{LazyConfig, lazy_search};
use super::neighbourhood::{Effort, neighbourhood_search};
use super::state::{applicable, initial_state, is_goal, successor};
use super::{Budget, Control, Outcome};
use crate::heuristics::ff::FfHeuristic;
use crate::heuristics::relaxed::CostModel;
use crate::task::{OpId, Task};

/// The weights of the improvement phases.
const WEIGHTS: [u64; 4] = [5, 3, 2, 1];

/// Cost of a plan.
pub fn plan_cost(task: &Task, plan: &[OpId]) -> u64 {
    plan.iter().map(|&o| u64::from(task.ops[o as usize].cost)).sum()
}

/// Cuts the loops out of a plan: wherever the plan returns to a state it was in, the
/// steps in between are dropped (the longest loop from each state first).
pub fn remove_loops(task: &Task, plan: &[OpId]) -> Vec<OpId> {
    let mut states: Vec<Vec<u64>> = vec![initial_state(task)];
    let mut next = Vec::new();
    for &op in plan {
        let Some(last) = states.last() else { break };
        successor(task, &task.ops[op as usize], last, &mut next);
        states.push(next.clone());
    }
    // For each state, the last step after which the plan is in it.
    let mut last_at: rustc_hash::FxHashMap<&[u64], usize> = rustc_hash::FxHashMap::default();
    for (i, s) in states.iter().enumerate() {
        last_at.insert(s.as_slice(), i);
    }
    let mut out = Vec::with_capacity(plan.len());
    let mut i = 0;
    while i < plan.len() {
        let j = last_at.get(states[i].as_slice()).copied().unwrap_or(i);
        if j > i {
            i = j; // Skip the loop: the plan is in state i again after step j.
            continue;
        }
        out.push(plan[i]);
        i += 1;
    }
    out
}

/// Removes redundant steps: for each step in turn, tries the plan without it and without the
/// later steps that become inapplicable; keeps the shortening if the goal is still reached.
pub fn eliminate_redundant(task: &Task, plan: &[OpId]) -> Vec<OpId> {
    let mut plan = plan.to_vec();
    let init = initial_state(task);
    let mut i = 0;
    let mut state = Vec::new();
    let mut next = Vec::new();
    while i < plan.len() {
        state.clear();
        state.extend_from_slice(&init);
        let mut kept = Vec::with_capacity(plan.len());
        for (j, &op) in plan.iter().enumerate() {
            if j == i {
                continue;
            }
            let o = &task.ops[op as usize];
            if j > i && !applicable(o, &state) {
                continue;
            }
            successor(task, o, &state, &mut next);
            std::mem::swap(&mut state, &mut next);
            kept.push(op);
        }
        if is_goal(task, &state) && plan_cost(task, &kept) <= plan_cost(task, &plan) {
            plan = kept;
        } else {
            i += 1;
        }
    }
    plan
}

/// What every satisficing plan gets without further heuristic search: its loops cut, then
/// [`shortcut`].
pub fn polish(task: &Task, plan: &[OpId], budget: Budget, control: &mut dyn Control) -> Vec<OpId> {
    shortcut(task, &remove_loops(task, plan), budget, control)
}

/// The plan's detours through neighbouring states shortcut, then its redundant steps dropped.
fn shortcut(task: &Task, plan: &[OpId], budget: Budget, control: &mut dyn Control) -> Vec<OpId> {
    let effort = Effort::for_plan(plan.len(), &budget);
    eliminate_redundant(task, &neighbourhood_search(task, plan, effort, control))
}

/// Improves `plan` with at most `evaluations_per_phase` evaluations per weighted-A* phase.
pub fn improve(
    task: &Task,
    plan: Vec<OpId>,
    evaluations_per_phase: u64,
    budget: Budget,
    control: &mut dyn Control,
) -> Vec<OpId> {
    let mut best = polish(task, &plan, budget, control);
    let first_improved = best.clone();
    let mut best_cost = plan_cost(task, &best);
    // A plan as cheap as an admissible estimate of the initial state is optimal already.
    let lower_bound =
        crate::heuristics::lm_cut::LmCut::new(task).evaluate(&initial_state(task)).unwrap_or(0);
    let costs = if task.uses_costs { CostModel::Real } else { CostModel::Unit };
    let mut h = FfHeuristic::new(task, costs);
    for w in WEIGHTS {
        if best_cost <= lower_bound {
            break;
        }
        let config = LazyConfig {
            weight: Some(w),
            bound: Some(best_cost),
            max_evaluations: Some(evaluations_per_phase),
        };
        let result = lazy_search(task, &mut h, None, config, budget, control);
        match result.outcome {
            Outcome::Plan { ops, .. } => {
                let ops = eliminate_redundant(task, &ops);
                let cost = plan_cost(task, &ops);
                if cost < best_cost || (cost == best_cost && ops.len() < best.len()) {
                    best = ops;
                    best_cost = cost;
                }
            }
            // No cheaper plan exists (the space under the bound is exhausted): done.
            Outcome::Unsolvable(_) => break,
            Outcome::Limit(super::LimitKind::Nodes) => {}
            Outcome::Limit(_) | Outcome::Trivial => break,
        }
    }
    if best != first_improved {
        best = shortcut(task, &best, budget, control);
    }
    best
}
