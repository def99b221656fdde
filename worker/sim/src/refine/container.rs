//! Containers' doors: `open` and `close` grasp the handle and swing the door about its
//! hinge.

use super::ctx::{CLEARANCE_M, Ctx, GRIPPER_OPEN, Thing};
use super::refusal::Refusal;
use crate::geometry::{backed_off, rotated_about};
use crate::motion::Motion;
use crate::world::Grip;

/// Gripper opening when closed on a door's handle (a fraction of the full stroke).
const CLOSED_ON_HANDLE: f32 = 0.2;

/// `(open container)` when `opening`, else `(close container)`.
pub(super) fn open_or_close(
    cx: &Ctx<'_>,
    container: &str,
    opening: bool,
) -> Result<Vec<Motion>, Refusal> {
    let w = cx.w;
    let p = match cx.thing(container)? {
        Thing::Place(p) => p,
        Thing::Object(_) => return Err(Refusal::NoDoor { name: container.to_string() }),
    };
    let Some(d) = w.door_of(p) else {
        return Err(Refusal::NoDoor { name: cx.place_name(p) });
    };
    cx.require_empty()?;
    if opening && !cx.door_closed(d) {
        return Err(Refusal::AlreadyOpen { container: cx.place_name(p) });
    }
    if !opening && cx.door_closed(d) {
        return Err(Refusal::AlreadyClosed { container: cx.place_name(p) });
    }
    let handle = cx.handle_pose(d);
    if !cx.at(&backed_off(&handle, CLEARANCE_M)) && !cx.at(&handle) {
        return Err(Refusal::NotAtDoor { container: cx.place_name(p) });
    }
    let door = &w.doors[d];
    let angle = if opening { door.open_angle_rad } else { -w.door_angle(d) };
    let end = rotated_about(&handle, door.hinge_point, door.axis, angle);
    Ok(vec![
        Motion::Gripper(GRIPPER_OPEN),
        Motion::To(handle),
        Motion::Gripper(CLOSED_ON_HANDLE),
        Motion::Attach(Grip::Door(d)),
        Motion::Arc { point: door.hinge_point, axis: door.axis, angle_rad: angle },
        Motion::Gripper(GRIPPER_OPEN),
        Motion::Detach,
        Motion::To(backed_off(&end, CLEARANCE_M)),
    ])
}
