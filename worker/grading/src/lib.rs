//! How a task is graded: the expert plan a demonstration is recorded from, the reference
//! PDDL, the paper's plan lengths, and the success criteria that judge an execution (the
//! paper's metric C).
//!
//! **Architecture invariant.** This is the answer key. The pipeline does not depend on this
//! crate (CI checks the crate graph), so no check, correction or provider can read it;
//! evaluation and recording, which may, depend on it.
//!
//! **API boundary.** Values in, values out: no I/O, clock or threads.

pub mod facts;
pub mod grading;
pub mod success;
pub mod task;

pub use facts::FactError;
pub use grading::{Grading, GradingError, GradingSpec, Reference};
pub use success::{Check, Criteria, SuccessReport};
pub use task::{Graded, Task, builtin_task, builtin_tasks, extra_tasks};
