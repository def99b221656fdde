//! Demonstrations for PDDL-ART: the demo file format a user produces from their own robot
//! (a folder or `.zip`: `demo.json`, `trajectory.jsonl`, PNG frames) or the `record` crate
//! produces from a simulated expert, keyframes by the paper's proximity heuristic, and the
//! per-action alignment of an execution with a demonstration (equation 1).
//!
//! A demo file holds a [`Demo`] and, apart, its [`Annotations`] (the expert's annotated
//! steps, grading data): [`read_demo`] returns both as a [`DemoFile`], and the pipeline's
//! checks and providers see the [`Demo`] alone.
//!
//! **API boundary.** Values in, values out: files are a map from relative path to bytes
//! ([`Files`]); the caller reads and writes them, and renders the frames.

pub mod align;
pub mod annotations;
pub mod archive;
pub mod files;
pub mod format;
pub mod keyframes;
pub mod read;
pub mod sample;
pub mod scene_info;
pub mod write;

pub use align::{AlignError, Aligner, Segment, align};
pub use annotations::{Annotations, DemoFile};
pub use files::Files;
pub use format::{Demo, Frame, Meta, PoseRecord, TrajectoryPoint};
pub use keyframes::{Keyframe, Reason, keyframes};
pub use read::{Defect, DemoError, read_demo};
pub use sample::trajectory_point;
pub use scene_info::{door_names, scene_as_demonstrated};
