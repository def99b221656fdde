//! An object of a scene file: a movable body with its parts, grasp and mount, and its kind.

use serde::{Deserialize, Serialize};

use crate::{part::Part, pose_spec::PoseSpec};

/// What an object is, for the mechanisms that act on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectKind {
    /// Anything that is only moved around.
    Item,
    /// A dipstick: goes in and out of a tube.
    Dipstick,
    /// A part screwed on a threaded mount (cap, filter).
    Threaded,
    /// A container of oil that can be poured.
    Container,
}

/// A movable object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectSpec {
    /// Its name (what plans call it).
    pub name: String,
    /// What it is.
    pub kind: ObjectKind,
    /// Mass, kilograms.
    pub mass_kg: f32,
    /// Initial pose in the world.
    pub pose: PoseSpec,
    /// Its shapes.
    pub parts: Vec<Part>,
    /// The gripper's tool frame relative to the object when grasping it (the gripper's z
    /// axis is the approach direction).
    pub grasp: PoseSpec,
    /// The place (tube or thread) it is initially mounted on.
    #[serde(default)]
    pub mounted_on: Option<String>,
    /// Oil it holds initially, litres (containers).
    #[serde(default)]
    pub oil_l: f32,
    /// Where its spout is, in its frame (containers).
    #[serde(default)]
    pub spout: Option<PoseSpec>,
}
