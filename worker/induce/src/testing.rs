//! Synthetic demonstrations for the unit tests: a gripper pointing down moves a cube onto a
//! plate, without a scene.

use std::collections::BTreeMap;

use demo::format::{
    CameraInfo, Demo, Description, FramesInfo, Intrinsics, Meta, PoseRecord, Source, StepSpan,
    TaskInfo, TrajectoryPoint, Units,
};
use demo::{Annotations, DemoFile};

/// A pose at `xyz_m` with the tool's z axis pointing down (half a turn about x).
pub(crate) fn down(xyz_m: [f64; 3]) -> PoseRecord {
    PoseRecord { xyz_m, xyzw: [1.0, 0.0, 0.0, 0.0] }
}

/// An upright pose at `xyz_m`.
pub(crate) fn upright(xyz_m: [f64; 3]) -> PoseRecord {
    PoseRecord { xyz_m, xyzw: [0.0, 0.0, 0.0, 1.0] }
}

/// A trajectory sample.
pub(crate) fn point(k: usize, ee: [f64; 3], gripper: f64, cube: [f64; 3]) -> TrajectoryPoint {
    TrajectoryPoint {
        t_s: k as f64 / 30.0,
        ee: down(ee),
        gripper,
        objects: BTreeMap::from([
            ("cube".to_string(), upright(cube)),
            ("plate".to_string(), upright([0.5, 0.0, 0.0])),
        ]),
        articulations: BTreeMap::new(),
        frame: None,
    }
}

/// A demo of `trajectory` annotated with `steps` (`(text, start, end)`).
pub(crate) fn demo(trajectory: Vec<TrajectoryPoint>, steps: &[(&str, usize, usize)]) -> DemoFile {
    let pose = upright([0.0; 3]);
    let demo = Demo {
        meta: Meta {
            format: demo::format::FORMAT.into(),
            version: demo::format::VERSION,
            task: TaskInfo {
                id: Some("stack".into()),
                scene: None,
                description: Description::Text("put the cube on the plate".into()),
                actions: vec!["move_to".into(), "grasp".into(), "place".into(), "release".into()],
                objects: vec!["gripper".into(), "cube".into(), "plate".into()],
            },
            tracked_objects: vec!["cube".into(), "plate".into()],
            articulations: vec![],
            units: Units::default(),
            rate_hz: 30.0,
            camera: CameraInfo {
                width_px: 64,
                height_px: 48,
                intrinsics: Intrinsics { fx: 50.0, fy: 50.0, cx: 32.0, cy: 24.0 },
                world_from_camera: pose,
            },
            trajectory: "trajectory.jsonl".into(),
            frames: FramesInfo { dir: "frames".into(), count: 0 },
            keyframes: vec![],
            source: Source { kind: "robot".into(), ..Source::default() },
        },
        trajectory,
        frames: vec![],
    };
    let steps = steps.iter().map(|(s, a, b)| StepSpan { step: s.to_string(), start: *a, end: *b });
    DemoFile { demo, annotations: Annotations { steps: steps.collect() } }
}

/// The gripper comes down above the cube (samples 0..=9), closes on it (10..=14), carries it
/// onto the plate (15..=29) and opens (30..=34).
pub(crate) fn stacking() -> DemoFile {
    let mut t = Vec::new();
    for k in 0..10 {
        let z = 0.6 - 0.06 * k as f64;
        t.push(point(k, [0.0, 0.0, z], 1.0, [0.0, 0.0, 0.0]));
    }
    for k in 10..15 {
        t.push(point(k, [0.0, 0.0, 0.0], 1.0 - 0.15 * (k - 9) as f64, [0.0, 0.0, 0.0]));
    }
    for k in 15..30 {
        let s = (k - 14) as f64 / 15.0;
        let p = [0.5 * s, 0.0, 0.1 * (1.0 - s) * s * 4.0 + 0.05 * s];
        t.push(point(k, p, 0.25, p));
    }
    for k in 30..35 {
        t.push(point(k, [0.5, 0.0, 0.05], 0.25 + 0.2 * (k - 29) as f64, [0.5, 0.0, 0.05]));
    }
    demo(t, &[("(move_to cube)", 0, 9), ("(grasp cube)", 9, 14), ("(place cube plate)", 14, 34)])
}

/// The atoms of a fact set, by name.
pub(crate) fn names_of(
    universe: &crate::entity::Universe,
    facts: &crate::fact::FactSet,
) -> Vec<String> {
    crate::state::atoms_of(universe, facts).iter().map(|a| a.to_string()).collect()
}
