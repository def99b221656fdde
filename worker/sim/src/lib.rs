//! The six manipulation tasks of PDDL-ART in a rapier3d simulation: the scene files (the
//! `scene` crate's data) as bodies, a floating parallel-jaw gripper that holds what it closes on through a joint, mechanisms
//! (dipstick tube, threaded cap and filter mounts, hinged doors, oil), the refinement
//! function Λ from grounded actions to motions, and plan execution with physical failures.
//! What a task is for the robot (a [`Scenario`]) is here; how it is graded is not (the
//! `grading` crate judges executions against success criteria).
//!
//! **API boundary.** No I/O, clock or threads: scenarios are compiled in, everything else is
//! values. **Invariant:** deterministic; the same task, seed and plan give bit-identical
//! trajectories natively and in wasm (libm and scalar math throughout).

pub mod execute;
pub mod frame;
pub mod geometry;
pub mod motion;
pub mod refine;
pub mod sample;
pub mod scenario;
pub mod world;

pub use execute::{
    Execution, Executor, Failure, MotionFilter, StepRecord, Stepper, execute, execute_with,
};
/// The rigid-motion types (rapier's glam math) the simulator's API uses.
pub use rapier3d::math;
pub use refine::{Refusal, Step};
pub use sample::{Sample, digest, each_number_bits};
pub use scenario::{Scenario, builtin_scenario, builtin_scenarios, extra_scenarios};
pub use world::World;
