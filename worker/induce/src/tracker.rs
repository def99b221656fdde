//! The predicates that need the trajectory's history: the tool's approach axis (calibrated
//! from the motions into grasps), which object the gripper holds (a grasp is an event: the
//! gripper closing next to an object), whether each door is open (with hysteresis), and the
//! direction each object was approached from when it was grasped (for `blocks`).

use std::collections::BTreeMap;

use demo::format::{PoseRecord, TrajectoryPoint};

use crate::entity::{Shape, Universe};
use crate::geometry::{V3, add, conjugate, dist, rotate, sub, unit};
use crate::vocabulary::{GRASP_REACH_M, GRIPPER_CLOSED_BELOW, GRIPPER_OPEN_ABOVE, HOLD_SLIP_M};

/// Per-sample history of the hand and the doors.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tracks {
    /// Per sample, the held object (an index into [`Universe::tracks`]).
    pub held: Vec<Option<usize>>,
    /// Per door articulation, per sample, whether it is open.
    pub open: BTreeMap<String, Vec<bool>>,
    /// Per tracked object, the gripper's approach direction in the object's frame when it
    /// was first grasped.
    pub approach: BTreeMap<String, V3>,
    /// The tool's approach axis in its own frame (a unit principal axis; `+z` unless the
    /// demonstration shows otherwise).
    pub tool_axis: V3,
}

/// How far back from a grasp the approach motion is measured, metres.
const APPROACH_BASE_M: f64 = 0.03;
/// How many samples back from a grasp the approach motion is looked for.
const APPROACH_WINDOW: usize = 300;

/// The tool-frame principal axis (`±x`, `±y`, `±z`) that best matches the end effector's
/// motion just before the gripper closes, over every closing in the trajectory.
fn calibrate_tool_axis(trajectory: &[TrajectoryPoint]) -> V3 {
    let mut sum = [0.0; 3];
    let mut closed = false;
    for (k, p) in trajectory.iter().enumerate() {
        if !closed && p.gripper < GRIPPER_CLOSED_BELOW {
            closed = true;
            let here = pos(&p.ee);
            let from = trajectory[k.saturating_sub(APPROACH_WINDOW)..k]
                .iter()
                .rev()
                .map(|q| pos(&q.ee))
                .find(|q| dist(*q, here) >= APPROACH_BASE_M);
            if let Some(from) = from {
                let in_tool = rotate(conjugate(p.ee.xyzw), unit(sub(here, from)));
                if in_tool.iter().all(|x| x.is_finite()) {
                    sum = add(sum, in_tool);
                }
            }
        } else if closed && p.gripper > GRIPPER_OPEN_ABOVE {
            closed = false;
        }
    }
    let (axis, _) =
        (0..3).fold(
            (2, 0.0),
            |(best, m), a| if sum[a].abs() > m { (a, sum[a].abs()) } else { (best, m) },
        );
    let mut out = [0.0; 3];
    out[axis] = if sum[axis] < 0.0 { -1.0 } else { 1.0 };
    out
}

fn pos(p: &PoseRecord) -> V3 {
    p.xyz_m
}

/// The held object at every sample, by the gripper's opening and the objects' motion.
fn track_hand(trajectory: &[TrajectoryPoint], tracks: &[String], out: &mut Tracks) {
    let mut closed = false;
    let mut held: Option<(usize, V3)> = None;
    for p in trajectory {
        let ee = pos(&p.ee);
        if !closed && p.gripper < GRIPPER_CLOSED_BELOW {
            closed = true;
            // The gripper closes on the nearest object within reach, if any.
            let mut best: Option<(usize, f64)> = None;
            for (i, t) in tracks.iter().enumerate() {
                let Some(o) = p.objects.get(t) else { continue };
                let d = dist(ee, pos(o));
                if d <= GRASP_REACH_M && best.is_none_or(|(_, b)| d < b) {
                    best = Some((i, d));
                }
            }
            held = best.and_then(|(i, _)| {
                let o = p.objects.get(&tracks[i])?;
                let in_gripper = rotate(conjugate(p.ee.xyzw), sub(pos(o), ee));
                let approach = rotate(p.ee.xyzw, out.tool_axis);
                out.approach
                    .entry(tracks[i].clone())
                    .or_insert_with(|| rotate(conjugate(o.xyzw), approach));
                Some((i, in_gripper))
            });
        } else if closed && p.gripper > GRIPPER_OPEN_ABOVE {
            closed = false;
            held = None;
        }
        // A held object moves with the end effector; one that stays behind has slipped.
        if let Some((i, in_gripper)) = held {
            let expected = add(ee, rotate(p.ee.xyzw, in_gripper));
            let still =
                p.objects.get(&tracks[i]).is_some_and(|o| dist(expected, pos(o)) <= HOLD_SLIP_M);
            if !still {
                held = None;
            }
        }
        out.held.push(held.map(|(i, _)| i));
    }
}

/// Whether each door is open at every sample, with hysteresis.
fn track_doors(trajectory: &[TrajectoryPoint], universe: &Universe, out: &mut Tracks) {
    for e in &universe.entities {
        let Shape::Container { door: Some(door), .. } = &e.shape else { continue };
        let mut open = false;
        let mut states = Vec::with_capacity(trajectory.len());
        for p in trajectory {
            if let Some(a) =
                p.articulations.get(&door.articulation).map(|a| (a - door.closed_rad).abs())
            {
                if !open && a >= door.open_above_rad {
                    open = true;
                } else if open && a <= door.closed_below_rad {
                    open = false;
                }
            }
            states.push(open);
        }
        out.open.insert(door.articulation.clone(), states);
    }
}

/// The history of `trajectory` for the objects of `universe`.
pub(crate) fn track(trajectory: &[TrajectoryPoint], universe: &Universe) -> Tracks {
    let mut out = Tracks { tool_axis: calibrate_tool_axis(trajectory), ..Tracks::default() };
    track_hand(trajectory, &universe.tracks, &mut out);
    track_doors(trajectory, universe, &mut out);
    out
}
