//! Heuristics over the delete relaxation.
//!
//! Contract: `evaluate(state)` returns an estimate of the cost to reach the goal from
//! `state`, or `None` when the goal is unreachable even in the relaxation (the state is a
//! dead end). Evaluations are pure functions of the state (no history).

pub mod ff;
pub mod landmarks;
pub mod lm_cut;
pub mod queue;
pub mod relaxed;

use crate::task::OpId;

/// A state evaluator.
///
/// Contract: `evaluate(state)` returns an estimate of the cost to reach the goal from
/// `state`, or `None` when the goal is unreachable even in the relaxation (a dead end);
/// `preferred()` then lists operators applicable in `state` that the estimate suggests.
pub trait Heuristic {
    /// The estimate for `state`, `None` for a dead end.
    fn evaluate(&mut self, state: &[u64]) -> Option<u64>;

    /// Preferred operators of the last evaluation, ascending (none by default).
    fn preferred(&self) -> &[OpId] {
        &[]
    }
}

impl Heuristic for ff::FfHeuristic {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        ff::FfHeuristic::evaluate(self, state)
    }

    fn preferred(&self) -> &[OpId] {
        ff::FfHeuristic::preferred(self)
    }
}

impl Heuristic for lm_cut::LmCut {
    fn evaluate(&mut self, state: &[u64]) -> Option<u64> {
        lm_cut::LmCut::evaluate(self, state)
    }
}
