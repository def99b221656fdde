//! A part of a scene file's body: a shape placed in the body's frame, with its colour.

use serde::{Deserialize, Serialize};

use crate::{pose_spec::PoseSpec, shape::Shape};

/// A shape placed in a body's frame (a fixture, object or door), with its colour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// The shape.
    pub shape: Shape,
    /// Where it is in the body's frame.
    #[serde(default)]
    pub pose: PoseSpec,
    /// RGBA in `[0, 1]`.
    pub color: [f32; 4],
}
