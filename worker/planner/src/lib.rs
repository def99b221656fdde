//! The pddl-art planner: grounding, search, heuristics and plan validation.
//!
//! **API boundary.** Values in, values out: no I/O, clock or threads. Time limits and
//! cancellation come from the caller through [`search::Control`].

pub mod ground;
pub mod report;
pub mod resolve;
pub mod task;

pub use ground::{GroundError, ground, ground_with};
pub use resolve::{ResolveError, resolve_plan};
pub use task::Task;
pub mod heuristics;
pub mod mutex;
pub mod search;
pub mod validate;
