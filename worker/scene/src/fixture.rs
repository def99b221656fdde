//! A fixture of a scene file: a static body with its parts.

use serde::{Deserialize, Serialize};

use crate::{part::Part, pose_spec::PoseSpec};

/// A static body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FixtureSpec {
    /// Its name.
    pub name: String,
    /// Its pose in the world.
    pub pose: PoseSpec,
    /// Its shapes.
    pub parts: Vec<Part>,
    /// Whether mounted parts pass through it (the engine block: dipstick, cap and filters
    /// sit in it without colliding).
    #[serde(default)]
    pub engine: bool,
}
