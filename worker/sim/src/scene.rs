//! Scene files: fixtures (static bodies), objects (movable rigid bodies), and places (tubes,
//! threaded mounts, surfaces, containers with hinged doors, work areas), as data.

use serde::{Deserialize, Serialize};

use crate::geometry::PoseSpec;

/// A primitive shape, in its part's frame (cylinders and capsules along local z).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeSpec {
    /// A box.
    Box {
        /// Half extents, metres.
        half_extents_m: [f32; 3],
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius, metres.
        radius_m: f32,
        /// Half the height, metres.
        half_height_m: f32,
    },
    /// A sphere.
    Sphere {
        /// Radius, metres.
        radius_m: f32,
    },
    /// A capsule along local z.
    Capsule {
        /// Radius, metres.
        radius_m: f32,
        /// Half the height of the cylindrical part, metres.
        half_height_m: f32,
    },
}

/// A shape placed in a body's frame, with its colour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartSpec {
    /// The shape.
    pub shape: ShapeSpec,
    /// Where it is in the body's frame.
    #[serde(default)]
    pub pose: PoseSpec,
    /// RGBA in `[0, 1]`.
    pub color: [f32; 4],
}

/// A static body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FixtureSpec {
    /// Its name.
    pub name: String,
    /// Its pose in the world.
    pub pose: PoseSpec,
    /// Its shapes.
    pub parts: Vec<PartSpec>,
    /// Whether mounted parts pass through it (the engine block: dipstick, cap and filters
    /// sit in it without colliding).
    #[serde(default)]
    pub engine: bool,
}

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
    pub parts: Vec<PartSpec>,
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
    pub parts: Vec<PartSpec>,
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

/// Where held objects are inspected (in front of the camera).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InspectZone {
    /// Centre, metres.
    pub center_m: [f32; 3],
    /// Radius, metres.
    pub radius_m: f32,
}

/// Oil in the engine.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OilSpec {
    /// Oil in the engine initially, litres.
    pub engine_l: f32,
    /// The level that counts as full, litres.
    pub full_l: f32,
    /// Flow while pouring, litres per second.
    pub flow_l_per_s: f32,
    /// Where the oil level gauge is drawn, if anywhere.
    #[serde(default)]
    pub gauge: Option<GaugeSpec>,
}

/// An oil level gauge on a fixture's face: a vertical scale 16 cm high.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaugeSpec {
    /// The scale's centre, metres.
    pub center_m: [f32; 3],
    /// The outward normal of the face it is on.
    pub facing: [f32; 3],
}

/// A camera looking at the scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraSpec {
    /// Eye position, metres.
    pub eye_m: [f32; 3],
    /// Point looked at, metres.
    pub target_m: [f32; 3],
    /// Vertical field of view, radians.
    pub fov_y_rad: f32,
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
}

/// A whole scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneSpec {
    /// Its name.
    pub name: String,
    /// What it shows, in words.
    pub description: String,
    /// Static bodies.
    pub fixtures: Vec<FixtureSpec>,
    /// Movable objects.
    pub objects: Vec<ObjectSpec>,
    /// Named places.
    pub places: Vec<PlaceSpec>,
    /// Where held objects are inspected.
    #[serde(default)]
    pub inspect_zone: Option<InspectZone>,
    /// The gripper's initial tool pose.
    pub home: PoseSpec,
    /// Oil in the engine, if the scene has one.
    #[serde(default)]
    pub oil: Option<OilSpec>,
    /// The camera demonstrations are recorded with.
    pub camera: CameraSpec,
    /// The height the gripper travels at between places (above everything a held object
    /// could hit), metres; none means straight lines.
    #[serde(default)]
    pub travel_z_m: Option<f32>,
}

/// Why a scene file is unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The text is not a scene file.
    #[error("scene `{name}` is not valid JSON for a scene: {message}")]
    Json {
        /// The scene's file or name.
        name: String,
        /// serde's message (with line and column).
        message: String,
    },
    /// A reference to something the scene does not have, or a bad value.
    #[error("scene `{scene}`: {message}")]
    Invalid {
        /// The scene's name.
        scene: String,
        /// What is wrong, naming the entry.
        message: String,
    },
}

impl SceneSpec {
    /// Reads and validates a scene file's text.
    pub fn from_json(name: &str, text: &str) -> Result<SceneSpec, SceneError> {
        let scene: SceneSpec = serde_json::from_str(text)
            .map_err(|e| SceneError::Json { name: name.to_string(), message: e.to_string() })?;
        scene.validate()?;
        Ok(scene)
    }

    fn invalid(&self, message: String) -> SceneError {
        SceneError::Invalid { scene: self.name.clone(), message }
    }

    /// Checks names and references.
    pub fn validate(&self) -> Result<(), SceneError> {
        let mut names: Vec<&str> = Vec::new();
        for n in self
            .fixtures
            .iter()
            .map(|f| f.name.as_str())
            .chain(self.objects.iter().map(|o| o.name.as_str()))
        {
            if names.contains(&n) {
                return Err(self.invalid(format!("`{n}` is declared twice")));
            }
            names.push(n);
        }
        for p in &self.places {
            if self.places.iter().filter(|q| q.name == p.name).count() > 1 {
                return Err(self.invalid(format!("place `{}` is declared twice", p.name)));
            }
            let fixture = match &p.kind {
                PlaceKind::Tube { fixture, .. }
                | PlaceKind::Thread { fixture, .. }
                | PlaceKind::Surface { fixture, .. }
                | PlaceKind::Container { fixture, .. } => Some(fixture),
                PlaceKind::Area { .. } => None,
            };
            if let Some(f) = fixture
                && !self.fixtures.iter().any(|x| &x.name == f)
            {
                return Err(self.invalid(format!("place `{}` names unknown fixture `{f}`", p.name)));
            }
            if let PlaceKind::Tube { accepts, .. } | PlaceKind::Thread { accepts, .. } = &p.kind {
                for a in accepts {
                    if !self.objects.iter().any(|o| &o.name == a) {
                        return Err(self
                            .invalid(format!("place `{}` accepts unknown object `{a}`", p.name)));
                    }
                }
            }
        }
        for o in &self.objects {
            if !(o.mass_kg.is_finite() && o.mass_kg > 0.0) {
                return Err(self.invalid(format!("object `{}` needs a positive mass", o.name)));
            }
            if o.parts.is_empty() {
                return Err(self.invalid(format!("object `{}` has no parts", o.name)));
            }
            if let Some(m) = &o.mounted_on {
                let ok = self.places.iter().any(|p| {
                    &p.name == m
                        && matches!(&p.kind, PlaceKind::Tube { accepts, .. } | PlaceKind::Thread { accepts, .. } if accepts.contains(&o.name))
                });
                if !ok {
                    return Err(self.invalid(format!(
                        "object `{}` is mounted on `{m}`, which is not a tube or thread that accepts it",
                        o.name
                    )));
                }
            }
        }
        Ok(())
    }

    /// The place called `name`.
    pub fn place(&self, name: &str) -> Option<&PlaceSpec> {
        self.places.iter().find(|p| p.name == name)
    }

    /// The index of the object called `name`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }
}
