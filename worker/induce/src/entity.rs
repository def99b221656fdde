//! The things the predicates talk about (the PDDL objects): the demonstration's task objects
//! and the places its steps name, each with its geometry (from the trajectory or the
//! scene's static places) and its type (from its kind).

use std::collections::BTreeMap;

use demo::Demo;
use scene::{ObjectKind, PlaceKind, SceneSpec};
use sim::geometry::ToPose;

use crate::error::InduceError;
use crate::geometry::{V3, from_f32, rotate};
use crate::learned::{Box3, LearnedPlaces};
use crate::types::{MOVABLE, PLACE, TypeId, Types};

/// The most objects and places a demonstration may name.
pub const MAX_OBJECTS: usize = 1024;

/// A door's hinge, for finding its handle at any angle.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DoorGeometry {
    /// The hinge point (the door's origin), metres.
    pub hinge_m: V3,
    /// The hinge axis (unit).
    pub axis: V3,
    /// The handle in the door's frame, metres.
    pub handle_in_door_m: V3,
}

/// A container's door, as the trajectory records it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Door {
    /// The articulation's name in the trajectory.
    pub articulation: String,
    /// Where its handle is, when the scene says.
    pub geometry: Option<DoorGeometry>,
    /// The angle it is closed at, radians (0 in a scene; the first sample's when learned).
    pub closed_rad: f64,
    /// How far from closed it counts as open, radians...
    pub open_above_rad: f64,
    /// ...and how near it counts as closed again, radians.
    pub closed_below_rad: f64,
}

/// What an entity is, geometrically.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Shape {
    /// A tracked object: its pose is in every trajectory sample under `track`.
    Object {
        /// Its name in the trajectory.
        track: String,
    },
    /// A tube: things are inserted along `axis` down to `seat_m`.
    Tube {
        /// The seated position, metres.
        seat_m: V3,
        /// The tube's axis (unit, pointing out of the tube).
        axis: V3,
        /// How far an object travels in it, metres.
        depth_m: f64,
        /// The objects it takes (lower case).
        accepts: Vec<String>,
    },
    /// A threaded mount: parts are screwed down along `axis` to `seat_m`.
    Thread {
        /// The fastened position, metres.
        seat_m: V3,
        /// The thread's axis (unit, pointing away from the mount).
        axis: V3,
        /// The travel from loose to fastened, metres.
        travel_m: f64,
        /// The parts it takes (lower case).
        accepts: Vec<String>,
    },
    /// A horizontal surface.
    Surface {
        /// Centre of the usable area (x, y), metres.
        center_m: [f64; 2],
        /// Half extents of the usable area (x, y), metres.
        half_m: [f64; 2],
        /// Height of the top, metres.
        top_z_m: f64,
    },
    /// A container, with its interior box if the scene gives it and its door if it has one.
    Container {
        /// Its interior.
        interior_m: Option<Box3>,
        /// The door.
        door: Option<Door>,
    },
    /// Something with no geometry here (a work area, or a name nothing else describes).
    Opaque,
}

/// One PDDL object.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Entity {
    /// Its PDDL name (lower case).
    pub name: String,
    /// Its geometry.
    pub shape: Shape,
    /// Its type.
    pub ty: TypeId,
}

/// All the PDDL objects of a demonstration, and their types.
#[derive(Clone, Debug)]
pub(crate) struct Universe {
    /// The objects, task objects first, then places in the order the steps name them.
    pub entities: Vec<Entity>,
    /// Their types.
    pub types: Types,
    /// Every tracked object's trajectory name, in a fixed order (occluders included).
    pub tracks: Vec<String>,
    /// Whether the scene's static places are known.
    pub has_scene: bool,
    index: BTreeMap<String, usize>,
}

/// Whether `name` can be written as a PDDL name.
pub(crate) fn is_pddl_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn door_thresholds(open_angle_rad: Option<f64>) -> (f64, f64) {
    match open_angle_rad.map(f64::abs).filter(|a| *a > 1e-3 && a.is_finite()) {
        Some(a) => (0.6 * a, 0.4 * a),
        None => (0.5, 0.3),
    }
}

fn place_shape(kind: &PlaceKind, name: &str, articulations: &[String]) -> Shape {
    match kind {
        PlaceKind::Tube { seated, depth_m, accepts, .. } => {
            let p = seated.to_pose();
            let q = p.rotation;
            let axis = rotate([q.x, q.y, q.z, q.w].map(f64::from), [0.0, 0.0, 1.0]);
            Shape::Tube {
                seat_m: from_f32(p.translation.to_array()),
                axis,
                depth_m: f64::from(*depth_m),
                accepts: accepts.iter().map(|a| a.to_ascii_lowercase()).collect(),
            }
        }
        PlaceKind::Thread { seated, pitch_m, turns, accepts, .. } => {
            let p = seated.to_pose();
            let q = p.rotation;
            let axis = rotate([q.x, q.y, q.z, q.w].map(f64::from), [0.0, 0.0, 1.0]);
            Shape::Thread {
                seat_m: from_f32(p.translation.to_array()),
                axis,
                travel_m: (f64::from(*pitch_m) * f64::from(*turns)).abs().max(0.002),
                accepts: accepts.iter().map(|a| a.to_ascii_lowercase()).collect(),
            }
        }
        PlaceKind::Surface { center_m, half_extents_m, top_z_m, .. } => Shape::Surface {
            center_m: center_m.map(f64::from),
            half_m: half_extents_m.map(f64::from),
            top_z_m: f64::from(*top_z_m),
        },
        PlaceKind::Container { interior_center_m, interior_half_extents_m, door, .. } => {
            let door = door.as_ref().and_then(|d| {
                let articulation = articulations.iter().find(|a| a.eq_ignore_ascii_case(name))?;
                let (open_above_rad, closed_below_rad) =
                    door_thresholds(Some(f64::from(d.open_angle_rad)));
                Some(Door {
                    articulation: articulation.clone(),
                    closed_rad: 0.0,
                    geometry: Some(DoorGeometry {
                        hinge_m: from_f32(d.hinge_m),
                        axis: crate::geometry::unit(from_f32(d.axis)),
                        handle_in_door_m: from_f32(d.handle_m),
                    }),
                    open_above_rad,
                    closed_below_rad,
                })
            });
            Shape::Container {
                interior_m: Some(Box3::aligned(
                    from_f32(*interior_center_m),
                    from_f32(*interior_half_extents_m),
                )),
                door,
            }
        }
        PlaceKind::Area { .. } => Shape::Opaque,
    }
}

fn object_type_name(kind: ObjectKind) -> &'static str {
    match kind {
        ObjectKind::Item => "item",
        ObjectKind::Dipstick => "rod",
        ObjectKind::Threaded => "threaded",
        ObjectKind::Container => "vessel",
    }
}

fn place_type_name(kind: &PlaceKind) -> &'static str {
    match kind {
        PlaceKind::Tube { .. } => "tube",
        PlaceKind::Thread { .. } => "mount",
        PlaceKind::Surface { .. } => "surface",
        PlaceKind::Container { .. } => "container",
        PlaceKind::Area { .. } => "area",
    }
}

impl Universe {
    /// The objects of `demo`: its task objects (the gripper excluded: it is implicit) and
    /// every name its annotated steps use (`step_names`, in order), with the scene's places
    /// when `scene` is given.
    pub(crate) fn new(
        demo: &Demo,
        scene: Option<&SceneSpec>,
        step_names: &[String],
    ) -> Result<Universe, InduceError> {
        let mut tracks: Vec<String> = demo.meta.tracked_objects.clone();
        if let Some(first) = demo.trajectory.first() {
            for k in first.objects.keys() {
                if !tracks.contains(k) {
                    tracks.push(k.clone());
                }
            }
        }
        let mut names: Vec<String> = Vec::new();
        let mut push = |n: &str, task_object: bool| {
            let n = n.to_ascii_lowercase();
            // The gripper is implicit (`holding`, `at`, `hand_empty` are about it).
            if (!task_object || n != "gripper") && is_pddl_name(&n) && !names.contains(&n) {
                names.push(n);
            }
        };
        for o in &demo.meta.task.objects {
            push(o, true);
        }
        for n in step_names {
            push(n, false);
        }
        if demo.meta.task.objects.is_empty() && step_names.is_empty() {
            for t in &tracks {
                push(t, true);
            }
            for a in &demo.meta.articulations {
                push(a, true);
            }
        }
        if names.len() > MAX_OBJECTS {
            return Err(InduceError::TooManyObjects { limit: MAX_OBJECTS });
        }
        let reserved: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut types = Types::new();
        let mut entities = Vec::with_capacity(names.len());
        for name in &names {
            let track = tracks.iter().find(|t| t.eq_ignore_ascii_case(name));
            let place =
                scene.and_then(|s| s.places.iter().find(|p| p.name.eq_ignore_ascii_case(name)));
            let (shape, ty) = if let Some(track) = track {
                let kind = scene
                    .and_then(|s| s.objects.iter().find(|o| o.name.eq_ignore_ascii_case(name)))
                    .map_or("item", |o| object_type_name(o.kind));
                (Shape::Object { track: track.clone() }, types.intern(kind, MOVABLE, &reserved))
            } else if let Some(place) = place {
                let shape = place_shape(&place.kind, &place.name, &demo.meta.articulations);
                (shape, types.intern(place_type_name(&place.kind), PLACE, &reserved))
            } else if let Some(a) =
                demo.meta.articulations.iter().find(|a| a.eq_ignore_ascii_case(name))
            {
                let (open_above_rad, closed_below_rad) = door_thresholds(None);
                let door = Door {
                    articulation: a.clone(),
                    closed_rad: 0.0,
                    geometry: None,
                    open_above_rad,
                    closed_below_rad,
                };
                let shape = Shape::Container { interior_m: None, door: Some(door) };
                (shape, types.intern("container", PLACE, &reserved))
            } else {
                (Shape::Opaque, PLACE)
            };
            entities.push(Entity { name: name.clone(), shape, ty });
        }
        let index = entities.iter().enumerate().map(|(i, e)| (e.name.clone(), i)).collect();
        Ok(Universe { entities, types, tracks, has_scene: scene.is_some(), index })
    }

    /// Without a scene, objects of one kind are told apart by the roles they play: the
    /// (action, argument position) pairs the annotated steps use them in. A base type whose
    /// objects play different roles is split into numbered subtypes (`item1`, `item2`), in
    /// order of first use.
    pub(crate) fn split_by_roles(&mut self, steps: &[(String, Vec<String>)]) {
        let mut roles: Vec<Vec<(String, usize)>> = vec![Vec::new(); self.entities.len()];
        for (action, args) in steps {
            for (slot, a) in args.iter().enumerate() {
                if let Some(i) = self.find(a) {
                    let role = (action.clone(), slot);
                    if !roles[i].contains(&role) {
                        roles[i].push(role);
                    }
                }
            }
        }
        for r in &mut roles {
            r.sort();
        }
        let bases: Vec<TypeId> = {
            let mut b: Vec<TypeId> = self.entities.iter().map(|e| e.ty).collect();
            b.sort_unstable();
            b.dedup();
            b
        };
        let reserved: Vec<String> = self.entities.iter().map(|e| e.name.clone()).collect();
        let reserved: Vec<&str> = reserved.iter().map(String::as_str).collect();
        for base in bases {
            let mut signatures: Vec<&Vec<(String, usize)>> = Vec::new();
            for (i, e) in self.entities.iter().enumerate() {
                if e.ty == base && !roles[i].is_empty() && !signatures.contains(&&roles[i]) {
                    signatures.push(&roles[i]);
                }
            }
            if signatures.len() < 2 {
                continue;
            }
            let base_name = self.types.name(base).to_string();
            let subtypes: Vec<TypeId> = (1..=signatures.len())
                .map(|n| self.types.intern(&format!("{base_name}{n}"), base, &reserved))
                .collect();
            for (i, e) in self.entities.iter_mut().enumerate() {
                if e.ty != base {
                    continue;
                }
                if let Some(n) = signatures.iter().position(|s| **s == roles[i]) {
                    e.ty = subtypes[n];
                }
            }
        }
    }

    /// Gives the doors what `learned` found out about them: their closed angle, how far from
    /// it they count as open (60 % of the farthest they turned, closed again below 40 %),
    /// their hinge and handle, and the space they shut.
    pub(crate) fn learn_doors(&mut self, learned: &LearnedPlaces) {
        for e in &mut self.entities {
            let Shape::Container { interior_m, door: Some(door) } = &mut e.shape else {
                continue;
            };
            let Some(l) = learned.doors.get(&door.articulation) else { continue };
            door.closed_rad = l.closed_rad;
            if l.excursion_rad >= crate::learned::DOOR_TURN_RAD {
                door.open_above_rad = 0.6 * l.excursion_rad;
                door.closed_below_rad = 0.4 * l.excursion_rad;
            }
            door.geometry = l.geometry.clone();
            *interior_m = l.interior.clone();
        }
    }

    /// The entity called `name` (any case).
    pub(crate) fn find(&self, name: &str) -> Option<usize> {
        self.index.get(&name.to_ascii_lowercase()).copied()
    }

    /// How many entities there are.
    pub(crate) fn len(&self) -> usize {
        self.entities.len()
    }

    /// The entity's name.
    pub(crate) fn name(&self, i: usize) -> &str {
        self.entities.get(i).map_or("?", |e| e.name.as_str())
    }

    /// The universe index of the tracked object `track`, if it is a PDDL object.
    pub(crate) fn of_track(&self, track: &str) -> Option<usize> {
        self.entities
            .iter()
            .position(|e| matches!(&e.shape, Shape::Object { track: t } if t == track))
    }
}

/// The world position of a door's handle at hinge angle `angle_rad`.
pub(crate) fn handle_position(g: &DoorGeometry, angle_rad: f64) -> V3 {
    let q = crate::geometry::axis_angle(g.axis, angle_rad);
    crate::geometry::add(g.hinge_m, rotate(q, g.handle_in_door_m))
}
