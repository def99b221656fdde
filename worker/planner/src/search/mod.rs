//! Search: lazy greedy best-first search with FF and preferred operators (satisficing, as
//! Fast Downward's lama-first) and A* with LM-cut (optimal). Results are values.

pub mod astar;
pub mod improve;
pub mod lazy;
pub mod neighbourhood;
pub mod open_list;
pub mod packing;
pub mod state;
pub mod stubborn;
pub mod successors;

use serde::Serialize;

use crate::task::{OpId, Task};

/// Why a search stopped before an answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// The caller's time limit.
    Time,
    /// The memory budget.
    Memory,
    /// The expansion budget.
    Nodes,
    /// The caller cancelled.
    Cancelled,
}

/// Lets the caller stop a search: asked every few hundred expansions.
pub trait Control {
    /// `Some(kind)` to stop now.
    fn check(&mut self) -> Option<LimitKind>;
}

impl<F: FnMut() -> Option<LimitKind>> Control for F {
    fn check(&mut self) -> Option<LimitKind> {
        self()
    }
}

/// A control that never stops the search.
pub struct Unlimited;

impl Control for Unlimited {
    fn check(&mut self) -> Option<LimitKind> {
        None
    }
}

/// Budgets that the engine enforces itself (deterministically).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// The most states expanded.
    pub max_expansions: Option<u64>,
    /// The most bytes of search memory (states, nodes and open lists, estimated).
    pub max_memory_bytes: Option<u64>,
}

impl Default for Budget {
    fn default() -> Budget {
        Budget { max_expansions: None, max_memory_bytes: Some(4 << 30) }
    }
}

/// Why there is no plan.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Unsolvable {
    /// The goal cannot be reached even ignoring delete effects.
    RelaxedUnreachable {
        /// Goal facts that no operator sequence can make true, as `(p a b)`.
        facts: Vec<String>,
    },
    /// Every reachable state was explored.
    Exhausted,
}

/// Search counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct SearchStats {
    /// States expanded.
    pub expanded: u64,
    /// States generated (successors, including duplicates).
    pub generated: u64,
    /// Heuristic evaluations.
    pub evaluated: u64,
    /// States recognised as dead ends.
    pub dead_ends: u64,
    /// States reopened with a cheaper path (A*).
    pub reopened: u64,
    /// Distinct states registered.
    pub registered: u64,
    /// The heuristic value of the initial state.
    pub initial_h: Option<u64>,
    /// Landmarks found (satisficing search; 0 without the landmark count).
    pub landmarks: u64,
    /// Orderings between them.
    pub landmark_orderings: u64,
}

/// What a search found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// A plan: operator indices and its cost.
    Plan {
        /// The operators, in order (artificial goal operators removed).
        ops: Vec<OpId>,
        /// The plan's cost.
        cost: u64,
    },
    /// The goal holds initially: the empty plan.
    Trivial,
    /// There is no plan.
    Unsolvable(Unsolvable),
    /// The search stopped before an answer.
    Limit(LimitKind),
}

/// A search's outcome and counters.
#[derive(Clone, Debug)]
pub struct SearchResult {
    /// What was found.
    pub outcome: Outcome,
    /// Counters.
    pub stats: SearchStats,
}

/// Which search to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Find a plan fast (lazy greedy best-first search, FF, preferred operators), then
    /// spend a bounded effort making it shorter (see [`improve`]).
    Satisficing,
    /// Return the first plan the greedy search finds (as lama-first), less its loops, its
    /// detours through states next to it ([`neighbourhood`], a bounded breadth-first look
    /// around the plan) and the steps the goal does not need (greedy action elimination);
    /// no further heuristic search.
    SatisficingFirst,
    /// Find a cheapest plan (A* with LM-cut).
    Optimal,
}

/// Runs a search on a ground task.
pub fn search(task: &Task, mode: Mode, budget: Budget, control: &mut dyn Control) -> SearchResult {
    if task.goal_false {
        return SearchResult {
            outcome: Outcome::Unsolvable(Unsolvable::RelaxedUnreachable {
                facts: task.unreachable_goal.clone(),
            }),
            stats: SearchStats::default(),
        };
    }
    let init = state::initial_state(task);
    if state::is_goal(task, &init) {
        return SearchResult { outcome: Outcome::Trivial, stats: SearchStats::default() };
    }
    let mut result = match mode {
        Mode::Satisficing | Mode::SatisficingFirst => lazy::lazy_greedy(task, budget, control),
        Mode::Optimal => astar::astar(task, budget, control),
    };
    if let Outcome::Plan { ops, .. } = &mut result.outcome {
        let first = std::mem::take(ops);
        *ops = match mode {
            Mode::Satisficing => {
                // Effort in proportion to what the first plan took, within fixed bounds.
                let per_phase = (result.stats.evaluated * IMPROVE_EVALUATIONS_PER_FIRST)
                    .clamp(IMPROVE_MIN_EVALUATIONS, IMPROVE_MAX_EVALUATIONS);
                improve::improve(task, first, per_phase, budget, control)
            }
            // Loops, detours and the steps the goal does not need dropped: no heuristic search.
            Mode::SatisficingFirst => improve::polish(task, &first, budget, control),
            Mode::Optimal => first,
        };
    }
    if let Outcome::Plan { ops, cost } = &mut result.outcome {
        ops.retain(|&o| !task.ops[o as usize].artificial);
        *cost = ops.iter().map(|&o| u64::from(task.ops[o as usize].cost)).sum::<u64>();
        if ops.is_empty() {
            // Only artificial steps: a disjunct of the goal held initially.
            result.outcome = Outcome::Trivial;
        }
    }
    result
}

/// Heuristic evaluations per plan-improvement phase: this many per evaluation the first
/// plan took, at least, at most. Measured on `instances.tsv` (default mode): 20 and 8,000
/// find driverlog p09's optimal 22 steps where 8 and 2,000 stopped at 34 (its weight-2
/// phase needs 5,771), and blocks 10-0's 34 where they gave 36, all others equal, for a
/// median search time of 0.022 s instead of 0.013 s (depot p03, the slowest, 0.46 s).
const IMPROVE_EVALUATIONS_PER_FIRST: u64 = 20;
const IMPROVE_MIN_EVALUATIONS: u64 = 500;
const IMPROVE_MAX_EVALUATIONS: u64 = 8_000;

/// How often (in expansions) the control and the memory budget are consulted.
pub(crate) const CHECK_EVERY: u64 = 256;

/// Follows parent pointers from `goal` back to the initial state.
pub(crate) fn extract_plan(parents: &[(u32, OpId)], goal: state::StateId) -> Vec<OpId> {
    let mut ops = Vec::new();
    let mut s = goal;
    while parents[s as usize].0 != u32::MAX {
        let (p, op) = parents[s as usize];
        ops.push(op);
        s = p;
    }
    ops.reverse();
    ops
}
