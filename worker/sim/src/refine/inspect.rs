//! `inspect`: the held object to the scene's inspection zone, turned to look at it, and
//! back.

use rapier3d::math::{Pose, Vector};

use super::ctx::Ctx;
use super::refusal::Refusal;
use crate::geometry::vec3;
use crate::motion::Motion;

/// How far the object is turned (about x) to be looked at, radians.
const INSPECT_TILT_RAD: f32 = 1.1;
/// How long it is held turned, seconds.
const INSPECT_LOOK_S: f32 = 0.8;

/// `(inspect object)`.
pub(super) fn inspect(cx: &Ctx<'_>, object: &str) -> Result<Vec<Motion>, Refusal> {
    let w = cx.w;
    let i = cx.object(object)?;
    cx.require_held(i)?;
    if let Some((p, _)) = w.mounts[i] {
        return Err(Refusal::StillIn { object: cx.name(i), place: cx.place_name(p) });
    }
    let Some(zone) = w.scene.inspect_zone else {
        return Err(Refusal::NoInspectZone);
    };
    let look = Pose::from_parts(vec3(zone.center_m), w.tcp.rotation);
    Ok(vec![
        Motion::To(look),
        Motion::Arc { point: look.translation, axis: Vector::X, angle_rad: INSPECT_TILT_RAD },
        Motion::Wait(INSPECT_LOOK_S),
        Motion::Arc { point: look.translation, axis: Vector::X, angle_rad: -INSPECT_TILT_RAD },
    ])
}
