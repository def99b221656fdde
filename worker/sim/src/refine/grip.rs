//! Holding and letting go: `grasp` from the pre-grasp pose, `release` where the gripper
//! is, `place` on a free spot of a surface or in a container.

use rapier3d::math::{Pose, Rotation, Vector};
use scene::PlaceKind;

use super::ctx::{CLEARANCE_M, CLOSED_ON_OBJECT, Ctx, GRIPPER_OPEN};
use super::refusal::{PlaceRole, Refusal};
use crate::geometry::{ToPose, backed_off};
use crate::motion::Motion;
use crate::world::Grip;

/// How long the gripper stays still after releasing, for the object to settle, seconds.
const RELEASE_SETTLE_S: f32 = 0.3;
/// How long the gripper stays still after placing, for the object to settle, seconds.
const PLACE_SETTLE_S: f32 = 0.4;
/// How high above the floor an object is let go when placed, metres.
const PLACE_DROP_M: f32 = 0.004;
/// The grid on which free spots are searched, metres.
const SPOT_STEP_M: f32 = 0.02;
/// The gap a placed object keeps from every other object's footprint, metres.
const SPOT_GAP_M: f32 = 0.015;
/// Objects whose bottom is lower than this above the floor are in the way, metres.
const SPOT_LAYER_ABOVE_M: f32 = 0.3;
/// Objects whose top is higher than this below the floor are in the way, metres.
const SPOT_LAYER_BELOW_M: f32 = 0.02;

/// `(grasp object)`.
pub(super) fn grasp(cx: &Ctx<'_>, object: &str) -> Result<Vec<Motion>, Refusal> {
    let i = cx.object(object)?;
    cx.require_empty()?;
    if let Some(why) = cx.blocked(i) {
        return Err(why);
    }
    let g = cx.grasp_pose(i);
    if !cx.at(&backed_off(&g, cx.clearance_for(i))) && !cx.at(&g) {
        return Err(Refusal::NotAtObject { object: cx.name(i) });
    }
    Ok(vec![
        Motion::Gripper(GRIPPER_OPEN),
        Motion::To(g),
        Motion::Gripper(CLOSED_ON_OBJECT),
        Motion::Attach(Grip::Object(i)),
    ])
}

/// `(release object)`.
pub(super) fn release(cx: &Ctx<'_>, object: &str) -> Result<Vec<Motion>, Refusal> {
    let i = cx.object(object)?;
    cx.require_held(i)?;
    Ok(vec![
        Motion::Gripper(GRIPPER_OPEN),
        Motion::Detach,
        Motion::Wait(RELEASE_SETTLE_S),
        Motion::To(backed_off(&cx.w.tcp, cx.clearance_for(i))),
    ])
}

/// `(place object place)`: on a surface the object comes down from above; into a
/// container it goes in along the tool axis, past the door.
pub(super) fn place(cx: &Ctx<'_>, object: &str, place: &str) -> Result<Vec<Motion>, Refusal> {
    let w = cx.w;
    let i = cx.object(object)?;
    cx.require_held(i)?;
    cx.require_free_to_move()?;
    let p = cx.place(place, PlaceRole::Support)?;
    let upright = w.scene.objects[i].pose.to_pose().rotation;
    let (spot_center, half, floor_z, into_container) = match &w.scene.places[p].kind {
        PlaceKind::Surface { center_m, half_extents_m, top_z_m, .. } => {
            (*center_m, *half_extents_m, *top_z_m, None)
        }
        PlaceKind::Container {
            interior_center_m: c,
            interior_half_extents_m: h,
            clearance_m,
            ..
        } => {
            if let Some(d) = w.door_of(p)
                && !cx.door_open_enough(d)
            {
                return Err(Refusal::DoorClosed { container: cx.place_name(p) });
            }
            ([c[0], c[1]], [h[0], h[1]], c[2] - h[2], Some(*clearance_m))
        }
        _ => return Err(Refusal::NotASupport { place: cx.place_name(p) }),
    };
    let Some((x, y)) = cx.free_spot(i, upright, spot_center, half, floor_z) else {
        return Err(Refusal::NoRoom { place: cx.place_name(p), object: cx.name(i) });
    };
    let z = floor_z - cx.bounds(i, upright).0.z + PLACE_DROP_M;
    let target = cx.tool_for(i, &Pose::from_parts(Vector::new(x, y, z), upright));
    let before = match into_container {
        Some(clearance) => backed_off(&target, clearance),
        None => Pose::from_parts(target.translation + Vector::Z * CLEARANCE_M, target.rotation),
    };
    let mut m = Vec::new();
    cx.transit(before, &mut m);
    m.extend([
        Motion::To(target),
        Motion::Gripper(GRIPPER_OPEN),
        Motion::Detach,
        Motion::Wait(PLACE_SETTLE_S),
        Motion::To(before),
    ]);
    Ok(m)
}

impl Ctx<'_> {
    /// A free spot (x, y) for object `i`, turned by `rotation`, inside the rectangle
    /// `center ± half` at floor height `floor_z`: the first, scanning from the rectangle's
    /// corner, whose footprint keeps [`SPOT_GAP_M`] from every other object there.
    fn free_spot(
        &self,
        i: usize,
        rotation: Rotation,
        center: [f32; 2],
        half: [f32; 2],
        floor_z: f32,
    ) -> Option<(f32, f32)> {
        let (lo, hi) = self.bounds(i, rotation);
        let others: Vec<(Vector, Vector)> = (0..self.w.scene.objects.len())
            .filter(|&j| j != i && self.held() != Some(j))
            .map(|j| {
                let pose = self.w.object_pose(j);
                let (a, b) = self.bounds(j, pose.rotation);
                (pose.translation + a, pose.translation + b)
            })
            .filter(|(a, b)| {
                a.z < floor_z + SPOT_LAYER_ABOVE_M && b.z > floor_z - SPOT_LAYER_BELOW_M
            })
            .collect();
        let (x0, x1) = (center[0] - half[0] - lo.x, center[0] + half[0] - hi.x);
        let (y0, y1) = (center[1] - half[1] - lo.y, center[1] + half[1] - hi.y);
        if x0 > x1 || y0 > y1 {
            return None;
        }
        let nx = ((x1 - x0) / SPOT_STEP_M) as usize;
        let ny = ((y1 - y0) / SPOT_STEP_M) as usize;
        // From the back (+x) forwards, so that later objects do not pass earlier ones.
        for iy in 0..=ny {
            for ix in 0..=nx {
                let x = x1 - SPOT_STEP_M * ix as f32;
                let y = y0 + SPOT_STEP_M * iy as f32;
                let clear = others.iter().all(|(a, b)| {
                    x + hi.x + SPOT_GAP_M <= a.x
                        || x + lo.x - SPOT_GAP_M >= b.x
                        || y + hi.y + SPOT_GAP_M <= a.y
                        || y + lo.y - SPOT_GAP_M >= b.y
                });
                if clear {
                    return Some((x, y));
                }
            }
        }
        None
    }
}
