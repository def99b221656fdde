//! Demonstrations for PDDL-ART: the expert plan recorded in the simulator with a seeded,
//! human-like style (so that Λ's own executions do not match it trivially), keyframes by
//! the paper's proximity heuristic, and the demo file format a user can also produce from
//! their own robot (a folder or `.zip`: `demo.json`, `trajectory.jsonl`, PNG frames).
//!
//! **API boundary.** Values in, values out: files are a map from relative path to bytes
//! ([`Files`]); the caller reads and writes them, and renders the frames.

pub mod align;
pub mod archive;
pub mod files;
pub mod format;
pub mod keyframes;
pub mod read;
pub mod record;
pub mod style;
pub mod write;

pub use align::{AlignError, Segment, align};
pub use files::Files;
pub use format::{Demo, Frame, Meta, PoseRecord, TrajectoryPoint};
pub use keyframes::{Keyframe, Reason, keyframes};
pub use read::{Defect, DemoError, read_demo};
pub use record::{Recording, record};
pub use style::Style;
