//! Recording demonstrations: a task's expert plan executed in the simulator with a seeded,
//! human-like style (so that Λ's own executions do not match it trivially), then turned into
//! the demo format (trajectory with sensor noise, keyframes, the camera) with, apart, its
//! annotations (the ground-truth step ranges); the caller renders the frames at the samples [`Draft::frame_samples`] lists
//! and hands the PNGs back to [`Draft::finish`].
//!
//! Recording needs the expert plan and checks the recording against the success criteria:
//! it is on the grading side of the pipeline's boundary (the pipeline does not depend on this
//! crate), and hands the pipeline a demo; its annotations are grading data, which only the
//! built-in provider receives, explicitly.
//!
//! **API boundary.** Values in, values out: no I/O, clock or threads.

pub mod style;

use demo::format::{
    CameraInfo, Demo, Description, FORMAT, FRAMES_DIR, Frame, FramesInfo, Intrinsics, Meta,
    PoseRecord, Source, StepSpan, TRAJECTORY_FILE, TaskInfo, TrajectoryPoint, Units, VERSION,
};
use demo::keyframes::keyframes;
use demo::{Annotations, DemoFile};
use grading::{SuccessReport, Task};
use scene::{CameraSpec, SceneSpec, SplitMix64};
use sim::sample::Pose7;
use sim::{Execution, Executor, Failure, Sample, StepRecord, World};

pub use style::Style;
use style::Styled;

/// The trajectory's sampling rate, hertz (the simulator records at 30 Hz).
pub const RATE_HZ: f64 = 30.0;

/// A recorded run of the expert plan.
#[derive(Clone, Debug)]
pub struct Recording {
    /// The task's id.
    pub task_id: String,
    /// The style's seed.
    pub seed: u64,
    /// The style.
    pub style: Style,
    /// The simulator's states.
    pub samples: Vec<Sample>,
    /// The expert plan's steps and their sample ranges.
    pub steps: Vec<StepRecord>,
    /// The success criteria's verdict.
    pub success: SuccessReport,
}

/// Why a demonstration could not be recorded.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RecordError {
    /// The task's data is unusable.
    #[error(transparent)]
    Task(#[from] grading::GradingError),
    /// The world could not be built.
    #[error(transparent)]
    World(#[from] sim::world::WorldError),
    /// The styled expert plan failed (the style pushed it beyond what the world allows).
    #[error("the styled expert plan of `{task}` (seed {seed}) failed: {failure}")]
    Failed {
        /// The task.
        task: String,
        /// The seed.
        seed: u64,
        /// The failure.
        failure: Failure,
    },
    /// The styled expert plan ran but did not achieve the task.
    #[error("the styled expert plan of `{task}` (seed {seed}) did not achieve the task: {unmet}")]
    Unsuccessful {
        /// The task.
        task: String,
        /// The seed.
        seed: u64,
        /// The unmet criteria.
        unmet: String,
    },
    /// The frames handed back do not fit the draft.
    #[error("frames: {0}")]
    Frames(String),
}

/// Records the expert plan of `task` in `style` with `seed`.
pub fn record(task: &Task, seed: u64, style: &Style) -> Result<Recording, RecordError> {
    let mut expert = Expert::new(task, seed, style)?;
    let mut executor = expert.executor();
    while executor.step()? {}
    let execution = executor.finish();
    expert.recording(execution)
}

/// A recording one step of the expert plan at a time, so that the caller may do other work
/// between steps (a browser's worker reads its messages): [`Expert::executor`] runs the
/// styled plan, [`Expert::recording`] checks what it did. [`record`] drives it to the end.
pub struct Expert<'t> {
    task: &'t Task,
    seed: u64,
    style: &'t Style,
    world: World,
    steps: Vec<sim::Step>,
    filter: Styled<'t>,
}

impl<'t> Expert<'t> {
    /// The expert of `task` in `style` with `seed`, in the scene's initial state.
    pub fn new(task: &'t Task, seed: u64, style: &'t Style) -> Result<Expert<'t>, RecordError> {
        let scene = &task.scenario.scene;
        let world = World::new(scene)?;
        let steps = task.expert_steps()?;
        let filter = Styled::new(style, scene, seed);
        Ok(Expert { task, seed, style, world, steps, filter })
    }

    /// The styled expert plan's execution, to step through.
    pub fn executor(&mut self) -> Executor<'_> {
        Executor::new(&mut self.world, &self.steps, &mut self.filter)
    }

    /// The recording of `execution` (the executor's, run to its end), checked: every step
    /// ran and the task's criteria hold.
    pub fn recording(&self, execution: Execution) -> Result<Recording, RecordError> {
        let (task, seed, scene) = (self.task, self.seed, &self.task.scenario.scene);
        let id = task.id().to_string();
        if let Some(failure) = execution.failure {
            return Err(RecordError::Failed { task: id, seed, failure });
        }
        let success = task.judge(&execution).map_err(|message| {
            RecordError::World(sim::world::WorldError::Scene { scene: scene.name.clone(), message })
        })?;
        if !success.success {
            let unmet: Vec<&str> =
                success.checks.iter().filter(|c| !c.met).map(|c| c.criterion.as_str()).collect();
            return Err(RecordError::Unsuccessful { task: id, seed, unmet: unmet.join("; ") });
        }
        Ok(Recording {
            task_id: id,
            seed,
            style: self.style.clone(),
            samples: execution.samples,
            steps: execution.steps,
            success,
        })
    }
}

fn pose_record(p: &Pose7, noise: [f32; 3]) -> PoseRecord {
    PoseRecord {
        xyz_m: [f64::from(p[0] + noise[0]), f64::from(p[1] + noise[1]), f64::from(p[2] + noise[2])],
        xyzw: unit([f64::from(p[3]), f64::from(p[4]), f64::from(p[5]), f64::from(p[6])]),
    }
}

fn unit(q: [f64; 4]) -> [f64; 4] {
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n > 0.0 { q.map(|x| x / n) } else { [0.0, 0.0, 0.0, 1.0] }
}

/// The demo-format trajectory of a recording, with the style's sensor noise.
pub fn trajectory(scene: &SceneSpec, rec: &Recording) -> Vec<TrajectoryPoint> {
    let mut rng = SplitMix64::new(rec.seed ^ 0x0005_e450_0000_0002);
    let a = rec.style.sensor_noise_m;
    let mut noise = move || {
        if a > 0.0 {
            [rng.range_f32(-a, a), rng.range_f32(-a, a), rng.range_f32(-a, a)]
        } else {
            [0.0; 3]
        }
    };
    let doors = demo::door_names(scene);
    let mut pose = |p: &Pose7| pose_record(p, noise());
    rec.samples
        .iter()
        .enumerate()
        .map(|(k, s)| demo::trajectory_point(scene, &doors, k as f64 / RATE_HZ, s, &mut pose))
        .collect()
}

/// The camera as a demo file states it: pinhole intrinsics from the field of view, and the
/// OpenCV camera frame (x right, y down, z forward) in the world.
pub fn camera_info(c: &CameraSpec) -> CameraInfo {
    let (w, h) = (f64::from(c.width_px), f64::from(c.height_px));
    let fy = h / 2.0 / libm::tan(f64::from(c.fov_y_rad) / 2.0);
    let sub = |a: [f32; 3], b: [f32; 3]| {
        [f64::from(a[0] - b[0]), f64::from(a[1] - b[1]), f64::from(a[2] - b[2])]
    };
    let norm = |v: [f64; 3]| {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.0 { v.map(|x| x / n) } else { v }
    };
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    };
    let z = norm(sub(c.target_m, c.eye_m));
    let x = norm(cross(z, [0.0, 0.0, 1.0]));
    let y = cross(z, x);
    CameraInfo {
        width_px: c.width_px,
        height_px: c.height_px,
        intrinsics: Intrinsics { fx: fy, fy, cx: w / 2.0, cy: h / 2.0 },
        world_from_camera: PoseRecord {
            xyz_m: c.eye_m.map(f64::from),
            xyzw: quaternion_from_columns(x, y, z),
        },
    }
}

/// The unit quaternion `x y z w` of the rotation whose matrix has columns `x`, `y`, `z`.
pub fn quaternion_from_columns(x: [f64; 3], y: [f64; 3], z: [f64; 3]) -> [f64; 4] {
    let (m00, m11, m22) = (x[0], y[1], z[2]);
    let trace = m00 + m11 + m22;
    let q = if trace > 0.0 {
        let s = 2.0 * (trace + 1.0).sqrt();
        [(y[2] - z[1]) / s, (z[0] - x[2]) / s, (x[1] - y[0]) / s, 0.25 * s]
    } else if m00 > m11 && m00 > m22 {
        let s = 2.0 * (1.0 + m00 - m11 - m22).sqrt();
        [0.25 * s, (y[0] + x[1]) / s, (z[0] + x[2]) / s, (y[2] - z[1]) / s]
    } else if m11 > m22 {
        let s = 2.0 * (1.0 + m11 - m00 - m22).sqrt();
        [(y[0] + x[1]) / s, 0.25 * s, (z[1] + y[2]) / s, (z[0] - x[2]) / s]
    } else {
        let s = 2.0 * (1.0 + m22 - m00 - m11).sqrt();
        [(z[0] + x[2]) / s, (z[1] + y[2]) / s, 0.25 * s, (x[1] - y[0]) / s]
    };
    unit(q)
}

/// A demo waiting for its frames.
#[derive(Clone, Debug)]
pub struct Draft {
    /// The metadata (frame count still 0).
    pub meta: Meta,
    /// The trajectory (frame indices not yet set).
    pub trajectory: Vec<TrajectoryPoint>,
    /// The expert plan's steps and their sample ranges (grading data, kept apart).
    pub annotations: Annotations,
    /// The samples to render a frame at, increasing: every `1 / fps` seconds and at every
    /// keyframe.
    pub frame_samples: Vec<usize>,
}

/// Prepares the demo of `rec` with frames at `fps` (and at keyframes).
pub fn draft(task: &Task, rec: &Recording, fps: f64) -> Draft {
    let scene = &task.scenario.scene;
    let spec = &task.scenario.spec;
    let trajectory = trajectory(scene, rec);
    let objects: Vec<String> =
        spec.objects.iter().filter(|o| o.as_str() != "gripper").cloned().collect();
    let keyframes = keyframes(&trajectory, &objects);
    let every = if fps > 0.0 { (RATE_HZ / fps).round().max(1.0) as usize } else { usize::MAX };
    let mut frame_samples: Vec<usize> = (0..trajectory.len()).filter(|k| k % every == 0).collect();
    frame_samples.extend(keyframes.iter().map(|k| k.sample));
    if let Some(last) = trajectory.len().checked_sub(1) {
        frame_samples.push(last);
    }
    frame_samples.sort_unstable();
    frame_samples.dedup();
    let d = &spec.description;
    let meta = Meta {
        format: FORMAT.to_string(),
        version: VERSION,
        task: TaskInfo {
            id: Some(spec.id.clone()),
            scene: Some(scene.name.clone()),
            description: Description::Parts {
                summary: d.summary.clone(),
                initial_state: d.initial_state.clone(),
                objects: d.objects.clone(),
                success: d.success.clone(),
            },
            actions: spec.actions.clone(),
            objects: spec.objects.clone(),
        },
        tracked_objects: scene.objects.iter().map(|o| o.name.clone()).collect(),
        articulations: demo::door_names(scene),
        units: Units::default(),
        rate_hz: RATE_HZ,
        camera: camera_info(&scene.camera),
        trajectory: TRAJECTORY_FILE.to_string(),
        frames: FramesInfo { dir: FRAMES_DIR.to_string(), count: 0 },
        keyframes,
        source: Source {
            kind: "simulated".to_string(),
            generator: Some(format!("pddl-art {}", env!("CARGO_PKG_VERSION"))),
            seed: Some(rec.seed),
            style: Some(rec.style.name.clone()),
        },
    };
    let annotations = Annotations {
        steps: rec
            .steps
            .iter()
            .map(|s| StepSpan { step: s.step.clone(), start: s.start, end: s.end })
            .collect(),
    };
    Draft { meta, trajectory, annotations, frame_samples }
}

impl Draft {
    /// The demo and its annotations, with one PNG per entry of `frame_samples`, in order.
    pub fn finish(self, pngs: Vec<Vec<u8>>) -> Result<DemoFile, RecordError> {
        if pngs.len() != self.frame_samples.len() {
            return Err(RecordError::Frames(format!(
                "{} frames were rendered for {} frame samples",
                pngs.len(),
                self.frame_samples.len()
            )));
        }
        let Draft { mut meta, mut trajectory, annotations, frame_samples } = self;
        let mut frames = Vec::with_capacity(pngs.len());
        for (index, (sample, png)) in frame_samples.into_iter().zip(pngs).enumerate() {
            let Some(point) = trajectory.get_mut(sample) else {
                return Err(RecordError::Frames(format!(
                    "frame sample {sample} is past the trajectory"
                )));
            };
            point.frame = Some(index);
            frames.push(Frame { index, sample, png });
        }
        meta.frames.count = frames.len();
        Ok(DemoFile { demo: Demo { meta, trajectory, frames }, annotations })
    }
}

/// A valid 1x1 transparent PNG, the frame of demos recorded without images.
pub const PLACEHOLDER_PNG: [u8; 70] = [
    137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 1, 0, 0, 0, 1, 8, 6, 0,
    0, 0, 31, 21, 196, 137, 0, 0, 0, 13, 73, 68, 65, 84, 120, 156, 99, 96, 96, 96, 248, 15, 0, 1,
    4, 1, 0, 95, 229, 195, 75, 0, 0, 0, 0, 73, 69, 78, 68, 174, 66, 96, 130,
];

/// Records `task`'s expert in `style` as a demo (with its annotations) whose frames are 1x1 placeholders
/// ([`PLACEHOLDER_PNG`]): for consumers of the data rather than the images (the built-in
/// provider, benchmarks, tests). Its frames do not match the camera, so written out it is
/// not a valid demo file; render real frames for that (the CLI does).
pub fn record_without_images(
    task: &Task,
    seed: u64,
    style: &Style,
    fps: f64,
) -> Result<DemoFile, RecordError> {
    without_images(task, &record(task, seed, style)?, fps)
}

/// The demo of `rec` (a recording of `task`) with placeholder frames, as
/// [`record_without_images`] makes it.
pub fn without_images(task: &Task, rec: &Recording, fps: f64) -> Result<DemoFile, RecordError> {
    let d = draft(task, rec, fps);
    let n = d.frame_samples.len();
    d.finish(vec![PLACEHOLDER_PNG.to_vec(); n])
}
