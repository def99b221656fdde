//! What each stage of Algorithm 1 checks, and the typed feedback a failed check gives
//! PDDLGen: syntax (our parser and checker), planning feasibility (our planner), execution
//! through Λ, the plan's symbolic trajectory, per-action cross-validation against the demo,
//! and the tools predicate evaluation may call.

pub mod cross_validation;
pub mod execution;
pub mod feasibility;
pub mod feedback;
pub mod predicate_table;
pub mod symbolic;
pub mod syntax;
pub mod tools;
