//! `move_to`: where each kind of thing is reached from (an object's pre-grasp pose, a
//! door's handle, above a surface, a tube, a thread or an area, in front of an open
//! container), and the transit there.

use rapier3d::math::{Pose, Vector};
use scene::PlaceKind;

use super::ctx::{CLEARANCE_M, Ctx, Thing};
use super::refusal::Refusal;
use crate::geometry::{ToPose, backed_off, vec3};
use crate::motion::Motion;

/// How far in front of (−x from) a doorless container's interior centre the tool stops,
/// metres.
const CONTAINER_STANDOFF_M: f32 = 0.35;
/// How high above a surface's centre, on its top, the tool stops, metres.
const SURFACE_APPROACH_HEIGHT_M: f32 = 0.3;
/// How far beyond a tube's depth, along its axis from the seat, the tool stops, metres.
const TUBE_APPROACH_M: f32 = 0.15;
/// How far along a thread's axis from the seat the tool stops, metres.
const THREAD_APPROACH_M: f32 = 0.2;
/// How high above an area's centre the tool stops, metres.
const AREA_APPROACH_HEIGHT_M: f32 = 0.3;

/// `(move_to target)`.
pub(super) fn move_to(cx: &Ctx<'_>, target: &str) -> Result<Vec<Motion>, Refusal> {
    cx.require_free_to_move()?;
    let to = match cx.thing(target)? {
        Thing::Object(i) => {
            if cx.held() == Some(i) {
                return Err(Refusal::AlreadyHeld { object: cx.name(i) });
            }
            if let Some(why) = cx.blocked(i) {
                return Err(why);
            }
            backed_off(&cx.grasp_pose(i), cx.clearance_for(i))
        }
        Thing::Place(p) => place_approach(cx, p)?,
    };
    let mut m = Vec::new();
    cx.transit(to, &mut m);
    Ok(m)
}

/// Where the tool stops to be at place `p`.
fn place_approach(cx: &Ctx<'_>, p: usize) -> Result<Pose, Refusal> {
    let w = cx.w;
    Ok(match &w.scene.places[p].kind {
        PlaceKind::Container { door: Some(_), .. } => {
            let d =
                w.door_of(p).ok_or_else(|| Refusal::DoorMissing { container: cx.place_name(p) })?;
            backed_off(&cx.handle_pose(d), CLEARANCE_M)
        }
        PlaceKind::Container { interior_center_m, .. } => Pose::from_parts(
            vec3(*interior_center_m) - Vector::X * CONTAINER_STANDOFF_M,
            w.tcp.rotation,
        ),
        PlaceKind::Surface { center_m, top_z_m, .. } => Pose::from_parts(
            Vector::new(center_m[0], center_m[1], top_z_m + SURFACE_APPROACH_HEIGHT_M),
            w.tcp.rotation,
        ),
        PlaceKind::Tube { seated, depth_m, .. } => {
            let s = seated.to_pose();
            Pose::from_parts(
                s.translation + s.rotation * Vector::Z * (depth_m + TUBE_APPROACH_M),
                w.tcp.rotation,
            )
        }
        PlaceKind::Thread { seated, .. } => {
            let s = seated.to_pose();
            Pose::from_parts(
                s.translation + s.rotation * Vector::Z * THREAD_APPROACH_M,
                w.tcp.rotation,
            )
        }
        PlaceKind::Area { center_m, .. } => {
            Pose::from_parts(vec3(*center_m) + Vector::Z * AREA_APPROACH_HEIGHT_M, w.tcp.rotation)
        }
    })
}
