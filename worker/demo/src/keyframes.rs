//! Keyframes by the paper's proximity heuristic: the gripper closing or opening, the end
//! effector coming near a task object, and objects starting or stopping to move. Computed
//! from the trajectory alone, so they work on any robot's demo.

use serde::{Deserialize, Serialize};

use crate::format::TrajectoryPoint;

/// Below this opening the gripper counts as closed.
const CLOSED_BELOW: f64 = 0.45;
/// Above this opening it counts as open again.
const OPEN_ABOVE: f64 = 0.65;
/// The end effector is near an object within this distance, metres...
const NEAR_M: f64 = 0.06;
/// ...and has left it beyond this one.
const LEFT_M: f64 = 0.09;
/// Speeds are measured over this window, seconds (robust to sensor jitter).
const WINDOW_S: f64 = 0.2;
/// An object starts moving above this speed, m/s...
const MOVING_ABOVE: f64 = 0.03;
/// ...and has stopped below this one.
const STOPPED_BELOW: f64 = 0.012;
/// Positions closer than this count as the same (above sensor noise), metres.
const SETTLED_M: f64 = 0.003;

/// Why a sample is a keyframe.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Reason {
    /// The gripper closed.
    GripperCloses,
    /// The gripper opened.
    GripperOpens,
    /// The end effector came near an object.
    Near {
        /// The object.
        object: String,
    },
    /// An object started to move.
    StartsMoving {
        /// The object.
        object: String,
    },
    /// An object came to rest.
    StopsMoving {
        /// The object.
        object: String,
    },
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Reason::GripperCloses => f.write_str("the gripper closes"),
            Reason::GripperOpens => f.write_str("the gripper opens"),
            Reason::Near { object } => write!(f, "the gripper comes near `{object}`"),
            Reason::StartsMoving { object } => write!(f, "`{object}` starts to move"),
            Reason::StopsMoving { object } => write!(f, "`{object}` stops moving"),
        }
    }
}

/// A keyframe: a trajectory sample and why it matters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Keyframe {
    /// The trajectory sample.
    pub sample: usize,
    /// Its time, seconds.
    pub t_s: f64,
    /// Why.
    #[serde(flatten)]
    pub reason: Reason,
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The keyframes of a trajectory, in sample order, for the objects `objects`.
pub fn keyframes(trajectory: &[TrajectoryPoint], objects: &[String]) -> Vec<Keyframe> {
    let mut out = Vec::new();
    let Some(first) = trajectory.first() else { return out };
    let at = |k: usize, reason: Reason| Keyframe { sample: k, t_s: trajectory[k].t_s, reason };
    let mut closed = first.gripper < CLOSED_BELOW;
    let mut near: Vec<bool> = objects
        .iter()
        .map(|o| first.objects.get(o).is_some_and(|p| dist(first.ee.xyz_m, p.xyz_m) <= NEAR_M))
        .collect();
    let mut moving = vec![false; objects.len()];
    let mut back = 0;
    for (k, p) in trajectory.iter().enumerate() {
        if !closed && p.gripper < CLOSED_BELOW {
            closed = true;
            out.push(at(k, Reason::GripperCloses));
        } else if closed && p.gripper > OPEN_ABOVE {
            closed = false;
            out.push(at(k, Reason::GripperOpens));
        }
        while trajectory[back].t_s < p.t_s - WINDOW_S {
            back += 1;
        }
        for (j, name) in objects.iter().enumerate() {
            let Some(pose) = p.objects.get(name) else { continue };
            let d = dist(p.ee.xyz_m, pose.xyz_m);
            if !near[j] && d <= NEAR_M {
                near[j] = true;
                out.push(at(k, Reason::Near { object: name.clone() }));
            } else if near[j] && d > LEFT_M {
                near[j] = false;
            }
            let span = p.t_s - trajectory[back].t_s;
            if span < 0.5 * WINDOW_S {
                continue;
            }
            let Some(before) = trajectory[back].objects.get(name) else { continue };
            let speed = dist(pose.xyz_m, before.xyz_m) / span;
            let pos = |i: usize| trajectory[i].objects.get(name).map_or(pose.xyz_m, |p| p.xyz_m);
            if !moving[j] && speed > MOVING_ABOVE {
                moving[j] = true;
                // The first sample in the window that has left the window's first position.
                let start =
                    (back..=k).find(|&i| dist(pos(i), before.xyz_m) > SETTLED_M).unwrap_or(back);
                out.push(at(start, Reason::StartsMoving { object: name.clone() }));
            } else if moving[j] && speed < STOPPED_BELOW {
                moving[j] = false;
                // The first sample from which it stays where it is now.
                let mut stop = k;
                while stop > 0 && dist(pos(stop - 1), pose.xyz_m) <= SETTLED_M {
                    stop -= 1;
                }
                out.push(at(stop, Reason::StopsMoving { object: name.clone() }));
            }
        }
    }
    out.sort_by_key(|kf| kf.sample);
    out
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::format::PoseRecord;

    fn point(t: f64, ee: [f64; 3], gripper: f64, obj: [f64; 3]) -> TrajectoryPoint {
        let pose = |xyz_m| PoseRecord { xyz_m, xyzw: [0.0, 0.0, 0.0, 1.0] };
        TrajectoryPoint {
            t_s: t,
            ee: pose(ee),
            gripper,
            objects: BTreeMap::from([("box".to_string(), pose(obj))]),
            articulations: BTreeMap::new(),
            frame: None,
        }
    }

    #[test]
    fn approach_grasp_carry_and_release_are_found() {
        let mut t = Vec::new();
        // Approach from 0.5 m (samples 0..10), close (10..15), carry (15..30), open (30..).
        for k in 0..10 {
            t.push(point(k as f64 / 30.0, [0.5 - 0.05 * k as f64, 0.0, 0.0], 1.0, [0.0; 3]));
        }
        for k in 10..15 {
            t.push(point(k as f64 / 30.0, [0.0; 3], 1.0 - 0.15 * (k - 9) as f64, [0.0; 3]));
        }
        for k in 15..30 {
            let x = 0.02 * (k - 14) as f64;
            t.push(point(k as f64 / 30.0, [x, 0.0, 0.0], 0.25, [x, 0.0, 0.0]));
        }
        for k in 30..45 {
            t.push(point(k as f64 / 30.0, [0.3, 0.0, 0.1], 1.0, [0.3, 0.0, 0.0]));
        }
        let kf = keyframes(&t, &["box".to_string()]);
        let reasons: Vec<String> =
            kf.iter().map(|k| format!("{}@{}", k.reason, k.sample)).collect();
        assert_eq!(
            reasons,
            [
                "the gripper comes near `box`@9",
                "the gripper closes@13",
                "`box` starts to move@15",
                "`box` stops moving@29",
                "the gripper opens@30"
            ],
            "{reasons:?}"
        );
    }

    #[test]
    fn an_empty_trajectory_has_no_keyframes() {
        assert!(keyframes(&[], &["x".to_string()]).is_empty());
    }
}
