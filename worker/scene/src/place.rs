//! A named place of a scene file and the mechanism it stands for: tubes, threaded mounts,
//! surfaces, containers with hinged doors, work areas.

use serde::{Deserialize, Serialize};

use crate::{part::Part, pose_spec::PoseSpec};

/// A hinged door of a container.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DoorSpec {
    /// The hinge point in the world (the door body's origin).
    pub hinge_m: [f32; 3],
    /// The hinge axis (unit) in the world.
    pub axis: [f32; 3],
    /// The hinge angle when fully open, radians (signed about `axis`).
    pub open_angle_rad: f32,
    /// The door's shapes, in the door's frame (origin at the hinge).
    pub parts: Vec<Part>,
    /// The handle's position in the door's frame.
    pub handle_m: [f32; 3],
}

/// A place and the mechanism it stands for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlaceKind {
    /// A tube an object is inserted into along the seated pose's z axis.
    Tube {
        /// The fixture it belongs to.
        fixture: String,
        /// The object's pose when fully inserted.
        seated: PoseSpec,
        /// How far the object travels in the tube, metres.
        depth_m: f32,
        /// The objects it takes.
        accepts: Vec<String>,
    },
    /// A threaded mount: a part is screwed on by turning about the seated pose's z axis
    /// while moving against it.
    Thread {
        /// The fixture it belongs to.
        fixture: String,
        /// The part's pose when fastened.
        seated: PoseSpec,
        /// Travel per turn, metres.
        pitch_m: f32,
        /// Turns from loose to fastened.
        turns: f32,
        /// The parts it takes.
        accepts: Vec<String>,
        /// Whether it is an oil fill port (pour into it when nothing is fastened on it).
        #[serde(default)]
        oil_port: bool,
    },
    /// A horizontal surface objects are placed on.
    Surface {
        /// The fixture it belongs to.
        fixture: String,
        /// Centre of the usable area (x, y), metres.
        center_m: [f32; 2],
        /// Half extents of the usable area (x, y), metres.
        half_extents_m: [f32; 2],
        /// Height of the top, metres.
        top_z_m: f32,
    },
    /// A container with an interior box and possibly a hinged door.
    Container {
        /// The fixture it belongs to.
        fixture: String,
        /// Centre of the interior, metres.
        interior_center_m: [f32; 3],
        /// Half extents of the interior, metres.
        interior_half_extents_m: [f32; 3],
        /// Its door, if it has one.
        #[serde(default)]
        door: Option<DoorSpec>,
        /// How far the gripper backs off when leaving the interior, metres.
        clearance_m: f32,
    },
    /// A work area (what "away from the engine" is measured against).
    Area {
        /// Centre, metres.
        center_m: [f32; 3],
        /// Radius, metres.
        radius_m: f32,
    },
}

/// A named place.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlaceSpec {
    /// Its name (what plans call it).
    pub name: String,
    /// What it is.
    #[serde(flatten)]
    pub kind: PlaceKind,
}
