//! `pour`: the held container's spout above the open oil port, tilted while the oil flows,
//! and back upright.

use rapier3d::math::{Pose, Vector};
use scene::{ObjectKind, PlaceKind};

use super::ctx::Ctx;
use super::refusal::{PlaceRole, Refusal};
use crate::geometry::ToPose;
use crate::motion::Motion;

/// A container with no more oil than this is empty, litres.
const EMPTY_L: f32 = 1e-3;
/// How high above the port the spout is brought before tilting, metres.
const SPOUT_ABOVE_PORT_M: f32 = 0.12;
/// How far the container is tilted about the spout (about x) to pour, radians.
const POUR_TILT_RAD: f32 = 1.9;
/// How long the oil flows, seconds.
const POUR_S: f32 = 1.2;

/// `(pour object port)`.
pub(super) fn pour(cx: &Ctx<'_>, object: &str, port: &str) -> Result<Vec<Motion>, Refusal> {
    let w = cx.w;
    let i = cx.object(object)?;
    if w.kind(i) != ObjectKind::Container {
        return Err(Refusal::NothingToPour { object: cx.name(i) });
    }
    let p = cx.place(port, PlaceRole::Port)?;
    let PlaceKind::Thread { seated, oil_port: true, .. } = &w.scene.places[p].kind else {
        return Err(Refusal::NotAnOilPort { place: cx.place_name(p) });
    };
    cx.require_held(i)?;
    if let Some(o) = w.occupant(p) {
        return Err(Refusal::PortClosed { place: cx.place_name(p), cap: cx.name(o) });
    }
    if w.container_oil_l[i] <= EMPTY_L {
        return Err(Refusal::Empty { object: cx.name(i) });
    }
    let port = seated.to_pose().translation;
    let spout = w.scene.objects[i].spout.map_or(Pose::IDENTITY, |s| s.to_pose());
    let upright = w.scene.objects[i].pose.to_pose().rotation;
    // The spout above the port, then tilt about the spout.
    let spout_at = port + Vector::Z * SPOUT_ABOVE_PORT_M;
    let object_pose = Pose::from_parts(spout_at - upright * spout.translation, upright);
    let mut m = Vec::new();
    cx.transit(cx.tool_for(i, &object_pose), &mut m);
    m.extend([
        Motion::Arc { point: spout_at, axis: Vector::X, angle_rad: POUR_TILT_RAD },
        Motion::Pour(Some(i)),
        Motion::Wait(POUR_S),
        Motion::Pour(None),
        Motion::Arc { point: spout_at, axis: Vector::X, angle_rad: -POUR_TILT_RAD },
    ]);
    Ok(m)
}
