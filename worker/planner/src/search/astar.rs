//! A* with LM-cut: eager evaluation, ties broken towards lower h then first in, and a
//! cheaper path to a known state reopens it (LM-cut is admissible but not consistent).
//! Optimal.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::state::{StateRegistry, initial_state, is_goal, successor};
use super::successors::SuccessorGenerator;
use super::{
    Budget, CHECK_EVERY, Control, LimitKind, Outcome, SearchResult, SearchStats, Unsolvable,
    extract_plan,
};
use crate::heuristics::Heuristic;
use crate::heuristics::lm_cut::LmCut;
use crate::task::{OpId, Task};

/// The estimate of a dead end.
const DEAD: u64 = u64::MAX;

/// Runs A* with LM-cut on `task`.
pub fn astar(task: &Task, budget: Budget, control: &mut dyn Control) -> SearchResult {
    let mut h = LmCut::new(task);
    astar_with(task, &mut h, budget, control)
}

/// A* with an admissible heuristic `h`.
pub fn astar_with(
    task: &Task,
    h: &mut dyn Heuristic,
    budget: Budget,
    control: &mut dyn Control,
) -> SearchResult {
    let mut stats = SearchStats::default();
    let mut succ_gen = SuccessorGenerator::new(task);
    let mut stubborn = super::stubborn::StubbornSets::new(task);
    let mut registry =
        StateRegistry::packed(task.n_facts(), &crate::mutex::MutexGroups::find(task).variables());
    let mut parents: Vec<(u32, OpId)> = Vec::new();
    let mut g: Vec<u64> = Vec::new();
    let mut hval: Vec<u64> = Vec::new();
    let mut closed: Vec<bool> = Vec::new();
    let init = initial_state(task);
    let (init_id, _) = registry.insert(&init);
    stats.evaluated += 1;
    let Some(h0) = h.evaluate(&init) else {
        return SearchResult {
            outcome: Outcome::Unsolvable(super::lazy::unreachable_goal(task)),
            stats,
        };
    };
    stats.initial_h = Some(h0);
    parents.push((u32::MAX, 0));
    g.push(0);
    hval.push(h0);
    closed.push(false);
    // Entries: (f, h, insertion number, state).
    let mut open: BinaryHeap<Reverse<(u64, u64, u64, u32)>> = BinaryHeap::new();
    let mut seq: u64 = 0;
    open.push(Reverse((h0, h0, seq, init_id)));
    let mut applicable = Vec::new();
    let mut next = Vec::new();
    let mut state = Vec::new();
    while let Some(Reverse((f, _, _, id))) = open.pop() {
        let idu = id as usize;
        // Stale: expanded already, or entered under a g that has since improved.
        if closed[idu] || f != g[idu] + hval[idu] {
            continue;
        }
        closed[idu] = true;
        registry.state(id, &mut state);
        if is_goal(task, &state) {
            stats.registered = registry.len() as u64;
            let ops = extract_plan(&parents, id);
            return SearchResult { outcome: Outcome::Plan { ops, cost: g[idu] }, stats };
        }
        if budget.max_expansions.is_some_and(|m| stats.expanded >= m) {
            stats.registered = registry.len() as u64;
            return SearchResult { outcome: Outcome::Limit(LimitKind::Nodes), stats };
        }
        if stats.expanded % CHECK_EVERY == 0 {
            let extra = (g.len() * 25 + open.len() * 32) as u64;
            if let Some(limit) = check(&budget, control, &stats, &registry, extra) {
                stats.registered = registry.len() as u64;
                return SearchResult { outcome: Outcome::Limit(limit), stats };
            }
        }
        stats.expanded += 1;
        succ_gen.applicable(task, &state, &mut applicable);
        if !task.has_axioms() {
            // (Derived facts couple operators the pruning does not see.)
            stubborn.prune(task, &state, &mut applicable);
        }
        let gu = g[idu];
        for &op in &applicable {
            stats.generated += 1;
            let o = &task.ops[op as usize];
            let new_g = gu + u64::from(o.cost);
            successor(task, o, &state, &mut next);
            let (sid, new) = registry.insert(&next);
            let s = sid as usize;
            if new {
                stats.evaluated += 1;
                let hv = match h.evaluate(&next) {
                    Some(v) => v,
                    None => {
                        stats.dead_ends += 1;
                        DEAD
                    }
                };
                parents.push((id, op));
                g.push(new_g);
                hval.push(hv);
                closed.push(false);
                if hv != DEAD {
                    seq += 1;
                    open.push(Reverse((new_g + hv, hv, seq, sid)));
                }
            } else if new_g < g[s] && hval[s] != DEAD {
                if closed[s] {
                    closed[s] = false;
                    stats.reopened += 1;
                }
                g[s] = new_g;
                parents[s] = (id, op);
                seq += 1;
                open.push(Reverse((new_g + hval[s], hval[s], seq, sid)));
            }
        }
    }
    stats.registered = registry.len() as u64;
    SearchResult { outcome: Outcome::Unsolvable(Unsolvable::Exhausted), stats }
}

fn check(
    budget: &Budget,
    control: &mut dyn Control,
    stats: &SearchStats,
    registry: &StateRegistry,
    extra: u64,
) -> Option<LimitKind> {
    if let Some(limit) = control.check() {
        return Some(limit);
    }
    if budget.max_expansions.is_some_and(|m| stats.expanded >= m) {
        return Some(LimitKind::Nodes);
    }
    let bytes = registry.bytes() as u64 + extra;
    if budget.max_memory_bytes.is_some_and(|m| bytes >= m) {
        return Some(LimitKind::Memory);
    }
    None
}
