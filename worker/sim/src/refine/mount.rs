//! Mounts: a dipstick in and out of its tube (`insert`, `pull_out`), a cap or filter on
//! and off its thread (`screw`, `unscrew`).

use rapier3d::math::{Pose, Vector};
use scene::{ObjectKind, PlaceKind};

use super::ctx::{Ctx, MOUNT_CLEARANCE_M};
use super::refusal::{PlaceRole, Refusal};
use crate::geometry::{ToPose, angle_between};
use crate::motion::Motion;

/// The largest angle between a held object and a tube's seated orientation at which it
/// still goes in, radians.
const INSERT_MAX_MISALIGNMENT_RAD: f32 = 0.6;

/// `(pull_out object)`: free it from its tube and draw it out along the tube's axis.
pub(super) fn pull_out(cx: &Ctx<'_>, object: &str) -> Result<Vec<Motion>, Refusal> {
    let w = cx.w;
    let i = cx.object(object)?;
    if w.kind(i) != ObjectKind::Dipstick {
        return Err(Refusal::NotPulledOut { object: cx.name(i) });
    }
    cx.require_held(i)?;
    let Some((p, _)) = w.mounts[i] else {
        return Err(Refusal::NotInItsTube { object: cx.name(i) });
    };
    let PlaceKind::Tube { seated, depth_m, .. } = &w.scene.places[p].kind else {
        return Err(Refusal::NotInATube { object: cx.name(i) });
    };
    let axis = seated.to_pose().rotation * Vector::Z;
    Ok(vec![
        Motion::Unmount(i),
        Motion::To(Pose::from_parts(
            w.tcp.translation + axis * (depth_m + MOUNT_CLEARANCE_M),
            w.tcp.rotation,
        )),
    ])
}

/// `(insert object tube)`: above the tube, aligned with it, then down to the seat.
pub(super) fn insert(cx: &Ctx<'_>, object: &str, tube: &str) -> Result<Vec<Motion>, Refusal> {
    let w = cx.w;
    let i = cx.object(object)?;
    let p = cx.place(tube, PlaceRole::Tube)?;
    let PlaceKind::Tube { seated, depth_m, accepts, .. } = &w.scene.places[p].kind else {
        return Err(Refusal::NotATube { place: cx.place_name(p) });
    };
    if !accepts.contains(&w.scene.objects[i].name) {
        return Err(Refusal::DoesNotFitIn { object: cx.name(i), place: cx.place_name(p) });
    }
    cx.require_held(i)?;
    if w.mounts[i].is_some() {
        return Err(Refusal::AlreadyInTube { object: cx.name(i) });
    }
    if let Some(o) = w.occupant(p) {
        return Err(Refusal::TubeOccupied { place: cx.place_name(p), occupant: cx.name(o) });
    }
    let seated = seated.to_pose();
    let off = angle_between(w.object_pose(i).rotation, seated.rotation);
    if off > INSERT_MAX_MISALIGNMENT_RAD {
        return Err(Refusal::Misaligned {
            object: cx.name(i),
            place: cx.place_name(p),
            off_rad: off,
        });
    }
    let axis = seated.rotation * Vector::Z;
    let above = Pose::from_parts(
        seated.translation + axis * (depth_m + MOUNT_CLEARANCE_M),
        seated.rotation,
    );
    let mut m = Vec::new();
    cx.transit(cx.tool_for(i, &above), &mut m);
    m.push(Motion::To(cx.tool_for(i, &seated)));
    m.push(Motion::Mount(i, p));
    Ok(m)
}

/// `(unscrew object)`: free it from its thread, turn it off and lift it clear.
pub(super) fn unscrew(cx: &Ctx<'_>, object: &str) -> Result<Vec<Motion>, Refusal> {
    let w = cx.w;
    let i = cx.object(object)?;
    if w.kind(i) != ObjectKind::Threaded {
        return Err(Refusal::NotThreaded { object: cx.name(i) });
    }
    cx.require_held(i)?;
    let Some((p, _)) = w.mounts[i] else {
        return Err(Refusal::NotScrewedOn { object: cx.name(i) });
    };
    let PlaceKind::Thread { seated, pitch_m, turns, .. } = &w.scene.places[p].kind else {
        return Err(Refusal::NotOnAThread { object: cx.name(i) });
    };
    let s = seated.to_pose();
    let axis = s.rotation * Vector::Z;
    Ok(vec![
        Motion::Unmount(i),
        Motion::Screw {
            point: s.translation,
            axis,
            angle_rad: -std::f32::consts::TAU * turns,
            travel_m: pitch_m * turns,
        },
        Motion::To(Pose::from_parts(
            w.tcp.translation + axis * (pitch_m * turns + MOUNT_CLEARANCE_M),
            w.tcp.rotation,
        )),
    ])
}

/// `(screw object thread)`: just above where the thread starts, then turned down to the
/// seat.
pub(super) fn screw(cx: &Ctx<'_>, object: &str, thread: &str) -> Result<Vec<Motion>, Refusal> {
    let w = cx.w;
    let i = cx.object(object)?;
    let p = cx.place(thread, PlaceRole::Thread)?;
    let PlaceKind::Thread { seated, pitch_m, turns, accepts, .. } = &w.scene.places[p].kind else {
        return Err(Refusal::NoThread { place: cx.place_name(p) });
    };
    if !accepts.contains(&w.scene.objects[i].name) {
        return Err(Refusal::DoesNotFitOn { object: cx.name(i), place: cx.place_name(p) });
    }
    cx.require_held(i)?;
    if w.mounts[i].is_some() {
        return Err(Refusal::AlreadyScrewedOn { object: cx.name(i) });
    }
    if let Some(o) = w.occupant(p) {
        return Err(Refusal::ThreadOccupied { place: cx.place_name(p), occupant: cx.name(o) });
    }
    let s = seated.to_pose();
    let axis = s.rotation * Vector::Z;
    let travel = pitch_m * turns;
    let start = Pose::from_parts(s.translation + axis * travel, s.rotation);
    let mut m = Vec::new();
    cx.transit(
        cx.tool_for(
            i,
            &Pose::from_parts(start.translation + axis * MOUNT_CLEARANCE_M, start.rotation),
        ),
        &mut m,
    );
    m.push(Motion::To(cx.tool_for(i, &start)));
    m.push(Motion::Screw {
        point: s.translation,
        axis,
        angle_rad: std::f32::consts::TAU * turns,
        travel_m: -travel,
    });
    m.push(Motion::Mount(i, p));
    Ok(m)
}
