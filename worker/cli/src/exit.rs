//! Exit codes, in blocks like Fast Downward's.

/// Success: no errors (check), a plan or the empty plan (plan), a valid plan (validate).
pub const OK: u8 = 0;
/// An internal error: a bug in pddl-art.
pub const INTERNAL: u8 = 1;
/// Unsolvable: the goal is unreachable even ignoring delete effects.
pub const UNSOLVABLE_RELAXED: u8 = 10;
/// Unsolvable: the search explored every reachable state.
pub const UNSOLVABLE_EXHAUSTED: u8 = 11;
/// The plan is not valid (a step is inapplicable or malformed, or the goal is unmet).
pub const PLAN_INVALID: u8 = 12;
/// The input has errors (diagnostics were printed).
pub const INPUT_ERRORS: u8 = 20;
/// A file could not be read or written.
pub const INPUT_IO: u8 = 21;
/// The input uses a feature the planner does not support.
pub const INPUT_UNSUPPORTED: u8 = 22;
/// The command line is wrong.
pub const USAGE: u8 = 23;
/// The time limit was reached.
pub const LIMIT_TIME: u8 = 30;
/// The memory limit was reached.
pub const LIMIT_MEMORY: u8 = 31;
/// The expansion limit was reached.
pub const LIMIT_NODES: u8 = 32;
/// The search was cancelled.
pub const LIMIT_CANCELLED: u8 = 33;

/// The vision-language model could not be reached or gave an error.
pub const VLM_ERROR: u8 = 40;

/// A plan step cannot be executed in the simulator (the physical reason is printed).
pub const STEP_FAILED: u8 = 50;
/// The plan ran to the end but the task's success criteria are not met.
pub const TASK_UNMET: u8 = 51;
/// A demo has defects (each is printed with its file and JSON path), or cannot be matched.
pub const DEMO_INVALID: u8 = 52;
/// Frames cannot be rendered (no graphics adapter, or a GPU error).
pub const RENDER_FAILED: u8 = 53;

/// The table shown by `--help`.
pub const TABLE: &str = "\
Exit codes:
   0  success: no errors (check), a plan or the empty plan (plan), a valid plan (validate)
   1  internal error (a bug in pddl-art: please report it)
  10  unsolvable: the goal is unreachable even ignoring delete effects
  11  unsolvable: the search explored every reachable state
  12  invalid plan: a step is inapplicable or malformed, or the goal is unmet
  20  the input has errors (diagnostics are printed)
  21  a file could not be read or written
  22  the input uses a feature the planner does not support
  23  bad command line
  30  time limit reached
  31  memory limit reached
  32  expansion limit reached
  33  cancelled
  40  the vision-language model failed (unreachable, an error reply, a timeout)
  50  a plan step cannot be executed in the simulator (exec, match)
  51  the plan ran but the task's success criteria are not met (exec)
  52  the demo has defects (each printed with its file and JSON path)
  53  frames cannot be rendered (no graphics adapter: install mesa-vulkan-drivers)";
