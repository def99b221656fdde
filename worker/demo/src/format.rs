//! The demo file format, version 1 (documented in `assets/demos/FORMAT.md`).
//!
//! A demo is a folder or a `.zip` holding:
//! - `demo.json`: [`Meta`]: the task (description, action names, objects), units, the
//!   sampling rate, the camera (intrinsics and pose), the frames' folder and count, and
//!   optionally keyframes and where the demo came from;
//! - `trajectory.jsonl`: one [`TrajectoryPoint`] per line: time, end-effector pose,
//!   gripper opening, every tracked object's pose, articulation angles, and the index of
//!   the frame taken at that instant, if any;
//! - `frames/000000.png`, `frames/000001.png`, ...: the RGB frames, in order.
//!
//! Units are fixed: metres, radians, quaternions `x y z w` (unit), seconds.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::keyframes::Keyframe;

/// The `format` value every demo carries.
pub const FORMAT: &str = "pddl-art-demo";
/// The format version this crate reads and writes.
pub const VERSION: u32 = 1;
/// The metadata file.
pub const META_FILE: &str = "demo.json";
/// The default trajectory file.
pub const TRAJECTORY_FILE: &str = "trajectory.jsonl";
/// The default frames folder.
pub const FRAMES_DIR: &str = "frames";

/// A measured pose as the demo file records it: position in metres and a unit quaternion
/// `x y z w`.
///
/// It is f64, unlike the engine's f32 [`scene::Pose`]: a demo file is an interchange
/// format (recorders other than ours write JSON numbers with more digits than f32 keeps),
/// our recorder computes the noisy measurement and the camera's pose in f64 (quaternions
/// renormalised there), and a demo read back must equal the demo written, number for number
/// (serde_json's exact f64 round trips). So a record keeps the file's numbers as they are;
/// they are narrowed to f32 only where the engine uses them ([`PoseRecord::to_pose`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    /// Position, metres.
    pub xyz_m: [f64; 3],
    /// Orientation, unit quaternion `x y z w`.
    pub xyzw: [f64; 4],
}

impl PoseRecord {
    /// A simulator pose (`x y z qx qy qz qw`) as a record: each component widened exactly to
    /// f64, the quaternion not renormalised.
    #[must_use]
    pub fn from_pose7(p: &sim::sample::Pose7) -> PoseRecord {
        PoseRecord {
            xyz_m: [p[0], p[1], p[2]].map(f64::from),
            xyzw: [p[3], p[4], p[5], p[6]].map(f64::from),
        }
    }

    /// The pose in the engine's f32 (each component rounded to the nearest f32; the
    /// quaternion is not renormalised).
    #[must_use]
    pub fn to_pose(&self) -> scene::Pose {
        scene::Pose {
            translation_m: self.xyz_m.map(|x| x as f32),
            rotation_xyzw: self.xyzw.map(|x| x as f32),
        }
    }
}

/// The task, as a user states it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskInfo {
    /// A built-in task this demo is of, if any (`check-oil`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// A built-in scene it was recorded in, if any (`engine`): lets pddl-art re-render and
    /// re-execute it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
    /// The task description.
    pub description: Description,
    /// The names of the robot's actions (names only).
    pub actions: Vec<String>,
    /// The task-relevant objects (the gripper included, as the paper lists them).
    pub objects: Vec<String>,
}

/// A task description: free text, or the paper's four parts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Description {
    /// The four parts of the paper's problem setting.
    Parts {
        /// The task and how it is done.
        summary: String,
        /// The robot's initial state.
        initial_state: String,
        /// The task-relevant objects, in words.
        objects: String,
        /// When the task counts as done.
        success: String,
    },
    /// One free text.
    Text(String),
}

impl Description {
    /// The description as one text.
    pub fn text(&self) -> String {
        match self {
            Description::Text(t) => t.clone(),
            Description::Parts { summary, initial_state, objects, success } => format!(
                "{summary}\nInitial state: {initial_state}\nObjects: {objects}\nSuccess: {success}"
            ),
        }
    }
}

/// The fixed units (written out so that a reader sees them).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Units {
    /// `m`.
    pub length: String,
    /// `rad`.
    pub angle: String,
    /// `xyzw`.
    pub quaternion: String,
    /// `s`.
    pub time: String,
}

impl Default for Units {
    fn default() -> Units {
        Units {
            length: "m".into(),
            angle: "rad".into(),
            quaternion: "xyzw".into(),
            time: "s".into(),
        }
    }
}

/// Pinhole intrinsics, pixels (OpenCV convention).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Focal length along x.
    pub fx: f64,
    /// Focal length along y.
    pub fy: f64,
    /// Principal point x.
    pub cx: f64,
    /// Principal point y.
    pub cy: f64,
}

/// The camera the frames were taken with.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Intrinsics.
    pub intrinsics: Intrinsics,
    /// The camera's pose in the world, OpenCV frame (x right, y down, z forward).
    pub world_from_camera: PoseRecord,
}

/// Where the frames are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FramesInfo {
    /// The folder, relative to `demo.json`.
    pub dir: String,
    /// How many PNG files it holds (`000000.png` ...).
    pub count: usize,
}

/// An annotated step: a step of the plan that produced a simulated demo, with its sample
/// range (ground truth for matching and the built-in provider's learning data).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepSpan {
    /// The step, `(action arg ...)`.
    pub step: String,
    /// Its first sample.
    pub start: usize,
    /// Its last sample.
    pub end: usize,
}

/// Where a demo came from.
///
/// In the file, `source` also holds the annotated steps (`source.steps`); in memory they are
/// apart from the demo, in [`crate::Annotations`] (grading data), and [`SourceRecord`] is the
/// file's form of both.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Source {
    /// `simulated` (recorded by pddl-art) or anything else (`robot`, `teleoperation`).
    pub kind: String,
    /// The program that wrote it.
    pub generator: Option<String>,
    /// The style's seed (simulated demos).
    pub seed: Option<u64>,
    /// The style's name (simulated demos).
    pub style: Option<String>,
}

pub use self::file::Source as SourceRecord;

/// The file's form of `source`, apart because serde's messages (which a defect quotes) name the
/// type: `expected struct Source`.
mod file {
    use serde::{Deserialize, Serialize};

    use super::StepSpan;
    use crate::annotations::Annotations;

    /// `source` as `demo.json` holds it: where the demo came from ([`super::Source`]) and,
    /// last, the annotated steps ([`Annotations`]).
    #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct Source {
        /// [`super::Source::kind`].
        pub kind: String,
        /// [`super::Source::generator`].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub generator: Option<String>,
        /// [`super::Source::seed`].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub seed: Option<u64>,
        /// [`super::Source::style`].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub style: Option<String>,
        /// The annotated steps and their sample ranges ([`Annotations::steps`]).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        pub steps: Vec<StepSpan>,
    }

    impl Source {
        /// The file form of `source` with the steps of `annotations`.
        pub fn new(source: &super::Source, annotations: &Annotations) -> Source {
            Source {
                kind: source.kind.clone(),
                generator: source.generator.clone(),
                seed: source.seed,
                style: source.style.clone(),
                steps: annotations.steps.clone(),
            }
        }

        /// The source and the annotations it holds.
        pub fn split(self) -> (super::Source, Annotations) {
            let Source { kind, generator, seed, style, steps } = self;
            (super::Source { kind, generator, seed, style }, Annotations { steps })
        }
    }
}

/// `demo.json`, in memory (the file's form is written by [`crate::write`] and read by
/// [`crate::read`]; its `source.steps` are the [`crate::Annotations`], kept apart).
#[derive(Clone, Debug, PartialEq)]
pub struct Meta {
    /// Always [`FORMAT`].
    pub format: String,
    /// The format version ([`VERSION`]).
    pub version: u32,
    /// The task.
    pub task: TaskInfo,
    /// Every object whose pose the trajectory carries (a superset of the task objects,
    /// without the gripper).
    pub tracked_objects: Vec<String>,
    /// Every articulation (door) whose angle the trajectory carries.
    pub articulations: Vec<String>,
    /// The units.
    pub units: Units,
    /// The nominal sampling rate of the trajectory, hertz.
    pub rate_hz: f64,
    /// The camera.
    pub camera: CameraInfo,
    /// The trajectory file, relative to `demo.json`.
    pub trajectory: String,
    /// The frames.
    pub frames: FramesInfo,
    /// Keyframes (computed when the demo is read if absent).
    pub keyframes: Vec<Keyframe>,
    /// Where it came from.
    pub source: Source,
}

/// One line of `trajectory.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryPoint {
    /// Time since the start, seconds (strictly increasing).
    pub t_s: f64,
    /// The end-effector (tool centre point) pose, e_t.
    pub ee: PoseRecord,
    /// Gripper opening, 0 closed .. 1 open, g_t.
    pub gripper: f64,
    /// Every tracked object's pose.
    pub objects: BTreeMap<String, PoseRecord>,
    /// Every articulation's angle, radians.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub articulations: BTreeMap<String, f64>,
    /// The frame taken at this instant, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<usize>,
}

/// A frame: its index, the trajectory sample it was taken at, and the PNG bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Its index (its file is `{index:06}.png`).
    pub index: usize,
    /// The trajectory sample it was taken at.
    pub sample: usize,
    /// The PNG file.
    pub png: Vec<u8>,
}

/// A whole demonstration, validated: what the pipeline's checks and providers see (without
/// its annotations, [`crate::Annotations`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Demo {
    /// `demo.json`.
    pub meta: Meta,
    /// The trajectory.
    pub trajectory: Vec<TrajectoryPoint>,
    /// The frames, in order.
    pub frames: Vec<Frame>,
}

/// The file name of frame `index`.
pub fn frame_file(index: usize) -> String {
    format!("{index:06}.png")
}
