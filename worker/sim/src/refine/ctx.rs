//! What every action checks and looks up in the world: names to objects and places, what
//! the gripper holds, where things can be grasped and whether the gripper is there, and
//! doors.

use rapier3d::math::{Pose, Rotation, Vector};
use scene::PlaceKind;

use super::refusal::{PlaceRole, Refusal, Unfix};
use crate::geometry::{ToPose, parts_bounds, vec3};
use crate::world::World;

/// The default distance the gripper keeps before approaching or after leaving, metres.
pub(super) const CLEARANCE_M: f32 = 0.10;
/// How close the tool must be to a pre-grasp pose to count as "at" the thing, metres.
pub(super) const AT_TOLERANCE_M: f32 = 0.06;
/// Gripper opening when fully open (a fraction of the full stroke).
pub(super) const GRIPPER_OPEN: f32 = 1.0;
/// Gripper opening when closed on an object (a fraction of the full stroke).
pub(super) const CLOSED_ON_OBJECT: f32 = 0.3;
/// How far a held object travels beyond its mount's seat (a tube's depth, a thread's
/// travel) to come clear of it, going in or coming out, metres.
pub(super) const MOUNT_CLEARANCE_M: f32 = 0.06;
/// A door is open enough to reach through when it is open at least this fraction of its
/// opening angle.
const DOOR_OPEN_ENOUGH_FRACTION: f32 = 0.8;
/// A door counts as closed within this angle of its closed position, radians.
const DOOR_CLOSED_RAD: f32 = 0.1;
/// The tool grasps a door's handle turned by this angle about y from the door's frame, so
/// that it approaches against the door's outside, radians.
const HANDLE_GRASP_YAW_RAD: f32 = std::f32::consts::FRAC_PI_2;

/// What an argument names.
pub(super) enum Thing {
    /// An object (index into the scene's objects).
    Object(usize),
    /// A place (index into the scene's places).
    Place(usize),
}

/// The world Λ refines a step in.
pub(super) struct Ctx<'a> {
    /// The world, in its current state.
    pub(super) w: &'a World,
}

impl Ctx<'_> {
    /// The object or place called `name`.
    pub(super) fn thing(&self, name: &str) -> Result<Thing, Refusal> {
        if let Some(i) = self.w.scene.object_index(name) {
            return Ok(Thing::Object(i));
        }
        if let Some(p) = self.w.scene.places.iter().position(|p| p.name == name) {
            return Ok(Thing::Place(p));
        }
        let mut known: Vec<String> = self.w.scene.objects.iter().map(|o| o.name.clone()).collect();
        known.extend(self.w.scene.places.iter().map(|p| p.name.clone()));
        Err(Refusal::NoSuchThing { name: name.to_string(), known })
    }

    /// The object called `name` (a place is refused).
    pub(super) fn object(&self, name: &str) -> Result<usize, Refusal> {
        match self.thing(name)? {
            Thing::Object(i) => Ok(i),
            Thing::Place(_) => Err(Refusal::PlaceNotObject { place: name.to_string() }),
        }
    }

    /// The place called `name` (an object is refused as not being `role`).
    pub(super) fn place(&self, name: &str, role: PlaceRole) -> Result<usize, Refusal> {
        match self.thing(name)? {
            Thing::Place(p) => Ok(p),
            Thing::Object(_) => Err(Refusal::ObjectNotPlace { object: name.to_string(), role }),
        }
    }

    /// Object `i`'s name.
    pub(super) fn name(&self, i: usize) -> String {
        self.w.scene.objects[i].name.clone()
    }

    /// Place `p`'s name.
    pub(super) fn place_name(&self, p: usize) -> String {
        self.w.scene.places[p].name.clone()
    }

    /// Where the tool grasps object `i` now.
    pub(super) fn grasp_pose(&self, i: usize) -> Pose {
        self.w.object_pose(i) * self.w.scene.objects[i].grasp.to_pose()
    }

    /// The container place whose interior holds object `i`'s origin.
    pub(super) fn container_of(&self, i: usize) -> Option<usize> {
        let p = self.w.object_pose(i).translation;
        self.w.scene.places.iter().position(|pl| match &pl.kind {
            PlaceKind::Container { interior_center_m, interior_half_extents_m, .. } => {
                let c = vec3(*interior_center_m);
                let h = vec3(*interior_half_extents_m);
                let d = (p - c).abs();
                d.x <= h.x && d.y <= h.y && d.z <= h.z
            }
            _ => false,
        })
    }

    /// The distance the gripper keeps from object `i` (its container's, if it is in one).
    pub(super) fn clearance_for(&self, i: usize) -> f32 {
        match self.container_of(i).map(|c| &self.w.scene.places[c].kind) {
            Some(PlaceKind::Container { clearance_m, .. }) => *clearance_m,
            _ => CLEARANCE_M,
        }
    }

    /// Why the inside of object `i`'s container cannot be reached, if it cannot.
    pub(super) fn blocked(&self, i: usize) -> Option<Refusal> {
        let c = self.container_of(i)?;
        let d = self.w.door_of(c)?;
        if self.door_open_enough(d) {
            return None;
        }
        Some(Refusal::InsideClosedContainer { object: self.name(i), container: self.place_name(c) })
    }

    /// Whether door `d` is open far enough to reach through.
    pub(super) fn door_open_enough(&self, d: usize) -> bool {
        let door = &self.w.doors[d];
        self.w.door_angle(d).abs() >= DOOR_OPEN_ENOUGH_FRACTION * door.open_angle_rad.abs()
    }

    /// Whether door `d` is closed.
    pub(super) fn door_closed(&self, d: usize) -> bool {
        self.w.door_angle(d).abs() <= DOOR_CLOSED_RAD
    }

    /// Where the tool grasps door `d`'s handle (approaching against the door's outside).
    pub(super) fn handle_pose(&self, d: usize) -> Pose {
        let door = &self.w.doors[d];
        let door_pose = self.w.phys.bodies.get(door.body).map_or(Pose::IDENTITY, |b| *b.position());
        door_pose
            * Pose::from_parts(
                door.handle_in_door,
                Rotation::from_axis_angle(Vector::Y, HANDLE_GRASP_YAW_RAD),
            )
    }

    /// Whether the tool is at `pose`.
    pub(super) fn at(&self, pose: &Pose) -> bool {
        let (d, _) = self.w.tcp_error(pose);
        d <= AT_TOLERANCE_M
    }

    /// The object the gripper holds.
    pub(super) fn held(&self) -> Option<usize> {
        self.w.held_object()
    }

    /// The gripper must hold object `i`.
    pub(super) fn require_held(&self, i: usize) -> Result<(), Refusal> {
        match (self.held(), self.w.held_door()) {
            (Some(h), _) if h == i => Ok(()),
            (Some(h), _) => Err(Refusal::HoldsOther { held: self.name(h), object: self.name(i) }),
            (None, Some(_)) => Err(Refusal::HoldsHandleNot { object: self.name(i) }),
            (None, None) => Err(Refusal::NotHeld { object: self.name(i) }),
        }
    }

    /// The gripper must hold nothing.
    pub(super) fn require_empty(&self) -> Result<(), Refusal> {
        if let Some(h) = self.held() {
            return Err(Refusal::GripperFull { held: self.name(h) });
        }
        if self.w.held_door().is_some() {
            return Err(Refusal::HoldsHandle);
        }
        Ok(())
    }

    /// A held object must be free to travel: not still fixed in a mount.
    pub(super) fn require_free_to_move(&self) -> Result<(), Refusal> {
        if let Some(h) = self.held()
            && let Some((p, _)) = self.w.mounts[h]
        {
            let unfix = match self.w.scene.places[p].kind {
                PlaceKind::Tube { .. } => Unfix::PullOut,
                _ => Unfix::Unscrew,
            };
            return Err(Refusal::StillFixed {
                object: self.name(h),
                mount: self.place_name(p),
                unfix,
            });
        }
        Ok(())
    }

    /// Object `i`'s bounding box relative to its origin when turned by `rotation`.
    pub(super) fn bounds(&self, i: usize, rotation: Rotation) -> (Vector, Vector) {
        parts_bounds(&self.w.scene.objects[i].parts, rotation)
    }

    /// The tool pose that puts object `i` at `object_pose`.
    pub(super) fn tool_for(&self, i: usize, object_pose: &Pose) -> Pose {
        *object_pose * self.w.scene.objects[i].grasp.to_pose()
    }
}
