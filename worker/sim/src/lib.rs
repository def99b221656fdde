//! The six manipulation tasks of PDDL-ART in a rapier3d simulation: the scene files (the
//! `scene` crate's data) as bodies, a floating parallel-jaw gripper that holds what it closes on through a joint, mechanisms
//! (dipstick tube, threaded cap and filter mounts, hinged doors, oil), the refinement
//! function Λ from grounded actions to motions, plan execution with physical failures,
//! facts and success criteria over state histories.
//!
//! **API boundary.** No I/O, clock or threads: tasks are compiled in, everything else is
//! values. **Invariant:** deterministic; the same task, seed and plan give bit-identical
//! trajectories natively and in wasm (libm and scalar math throughout).

pub mod execute;
pub mod facts;
pub mod frame;
pub mod geometry;
pub mod motion;
pub mod refine;
pub mod sample;
pub mod success;
pub mod task;
pub mod world;

pub use execute::{Execution, Failure, MotionFilter, StepRecord, execute, execute_with};
/// The rigid-motion types (rapier's glam math) the simulator's API uses.
pub use rapier3d::math;
pub use refine::Step;
pub use sample::{Sample, digest};
pub use task::{Task, builtin_task, builtin_tasks};
pub use world::World;
