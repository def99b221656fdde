//! Per-action alignment of an execution with a demonstration (the paper's equation (1)):
//! for each executed step, the end-effector trajectory (pose and gripper) of the step,
//! expressed in the frame of the step's object at its initial pose, is searched for in the
//! demonstration, expressed the same way, by subsequence DTW. Steps are matched in plan
//! order and each search starts where the previous match ended, so the segments are
//! monotone (the demonstration does the actions in the plan's order). A match must end with
//! the tool where the step leaves it relative to its object: relative to where each
//! started, placing one item looks much like placing the next, and reaching for one jar
//! like reaching for its neighbour.

use serde::{Deserialize, Serialize};

use dtw::{DtwError, Sample, Weights, relative_to, subsequence_dtw};
use scene::{Pose, SceneSpec};
use sim::{Execution, Step, StepRecord};

use crate::format::{Demo, PoseRecord, TrajectoryPoint};

/// How much cheaper a match before the previous step's match must be to be taken instead of
/// the best one after it.
pub const OUT_OF_ORDER_GAIN: f32 = 0.5;

/// The largest DTW cost per sample (metres-equivalent) of a match that counts: above it no
/// demonstrated motion resembles the executed step. Matches of the same action in styled
/// demos cost 0.002 to 0.04.
pub const MAX_MATCH_COST: f64 = 0.1;

/// The shortest step (in samples) whose second half alone is searched for when the whole
/// step matches nothing.
const MIN_TAIL_QUERY: usize = 8;

/// Where one executed step matched in the demonstration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// The step, `(action arg ...)`.
    pub step: String,
    /// The object whose initial pose is the frame of the match (`None`: the world frame,
    /// for steps on nothing the demo tracks, such as a door).
    pub frame: Option<String>,
    /// The step's samples in the execution (inclusive).
    pub execution: [usize; 2],
    /// The matched demonstration samples `[a, b]` (inclusive).
    pub demo: [usize; 2],
    /// The matched demonstration times, seconds.
    pub demo_t_s: [f64; 2],
    /// The DTW cost per query sample (metres-equivalent; lower is closer).
    pub cost_per_sample: f64,
    /// Set when only the step's motion from this execution sample on was matched: the
    /// whole step resembled nothing (its approach starts elsewhere than in the
    /// demonstration, as when a plan does things in another order), its second half did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tail_from: Option<usize>,
}

/// Why an alignment could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AlignError {
    /// The execution has no steps to align.
    #[error("the execution has no executed steps to match")]
    NoSteps,
    /// The demonstration ran out before every step was matched.
    #[error(
        "step {step}, `{action}`: the demonstration ends before it (every earlier step used it up)"
    )]
    DemoExhausted {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        action: String,
    },
    /// A step's sample range does not fit the execution.
    #[error("step {step}, `{action}`: samples {start}..={end} are outside the execution")]
    BadRange {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        action: String,
        /// Its first sample.
        start: usize,
        /// Its last sample.
        end: usize,
    },
    /// The matcher rejected the input.
    #[error("step {step}, `{action}`: {source}")]
    Dtw {
        /// The step, from 1.
        step: usize,
        /// The step as written.
        action: String,
        /// The matcher's reason.
        source: DtwError,
    },
}

/// Aligns every executed step of `execution` (run in `scene`) with `demo`.
pub fn align(
    demo: &Demo,
    scene: &SceneSpec,
    execution: &Execution,
    weights: &Weights,
) -> Result<Vec<Segment>, AlignError> {
    Aligner::new(demo, scene, execution, weights)?.collect()
}

/// [`align`] one step at a time (each step is a few DTW searches), so that the caller may
/// do other work between steps: an iterator over the steps' segments, in step order; after
/// an error it ends.
pub struct Aligner<'a> {
    demo: &'a Demo,
    scene: &'a SceneSpec,
    execution: &'a Execution,
    weights: &'a Weights,
    demo_world: Vec<Sample>,
    exec_world: Vec<Sample>,
    /// Where the next in-order search starts in the demo.
    from: usize,
    /// The next step, from 0.
    next: usize,
}

impl<'a> Aligner<'a> {
    /// Starts aligning `execution`'s steps with `demo`.
    pub fn new(
        demo: &'a Demo,
        scene: &'a SceneSpec,
        execution: &'a Execution,
        weights: &'a Weights,
    ) -> Result<Aligner<'a>, AlignError> {
        if execution.steps.is_empty() {
            return Err(AlignError::NoSteps);
        }
        let demo_world: Vec<Sample> = demo.trajectory.iter().map(demo_sample).collect();
        let exec_world: Vec<Sample> = execution
            .samples
            .iter()
            .map(|s| Sample {
                position_m: [s.tcp[0], s.tcp[1], s.tcp[2]],
                rotation_xyzw: [s.tcp[3], s.tcp[4], s.tcp[5], s.tcp[6]],
                gripper: s.gripper,
            })
            .collect();
        Ok(Aligner { demo, scene, execution, weights, demo_world, exec_world, from: 0, next: 0 })
    }

    /// Where the tool centre point is at execution sample `k`, in the frame of the scene's
    /// object `index` there.
    fn exec_tool_offset(&self, index: usize, k: usize) -> Option<[f32; 3]> {
        let object = exec_pose(self.execution, index, k)?.to_pose();
        Some(object.inverse().transform_point(self.exec_world.get(k)?.position_m))
    }

    /// Where the tool centre point is at demo sample `k`, in the frame of the tracked object
    /// `name` there.
    fn demo_tool_offset(&self, name: &str, k: usize) -> Option<[f32; 3]> {
        let object = demo_pose(self.demo, name, k)?.to_pose();
        Some(object.inverse().transform_point(self.demo_world.get(k)?.position_m))
    }

    /// Whether the tool is at `want` relative to `name` within [`END_SLACK_SAMPLES`] of demo
    /// sample `k` (a match's end may land on the release before a short retreat, or after).
    fn ends_near(&self, name: &str, want: [f32; 3], k: usize) -> bool {
        (k.saturating_sub(END_SLACK_SAMPLES)..=k + END_SLACK_SAMPLES)
            .any(|i| self.demo_tool_offset(name, i).is_some_and(|o| near(o, want)))
    }

    /// The demo sample ranges `[lo, hi]` (inclusive) that end where the tool is at `want`
    /// relative to `name` (within [`END_OFFSET_M`]), reaching back `2 * len` samples before
    /// each such stretch (a demonstrated step may be slower than the executed one).
    fn ending_windows(&self, name: &str, want: [f32; 3], len: usize) -> Vec<(usize, usize)> {
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for k in 0..self.demo_world.len() {
            if !self.demo_tool_offset(name, k).is_some_and(|o| near(o, want)) {
                continue;
            }
            match runs.last_mut() {
                Some((_, end)) if k <= *end + 1 => *end = k,
                _ => runs.push((k, k)),
            }
        }
        let last = self.demo_world.len().saturating_sub(1);
        runs.into_iter()
            .map(|(a, b)| (a.saturating_sub(2 * len), (b + END_SLACK_SAMPLES).min(last)))
            .collect()
    }

    /// The segment of step `k` (from 0), `record`.
    fn segment(&mut self, k: usize, record: &StepRecord) -> Result<Segment, AlignError> {
        let (demo, scene, execution, weights) =
            (self.demo, self.scene, self.execution, self.weights);
        let (step, action) = (k + 1, record.step.clone());
        let frame = step_object(&record.step, demo, scene);
        let (start, end) = (record.start, record.end);
        if start > end || end >= self.exec_world.len() {
            return Err(AlignError::BadRange { step, action, start, end });
        }
        if self.from >= self.demo_world.len() {
            return Err(AlignError::DemoExhausted { step, action });
        }
        let (demo_frame, exec_frame) = match &frame {
            Some((name, index)) => (
                demo.trajectory
                    .first()
                    .and_then(|p| p.objects.get(name))
                    .map_or(Pose::IDENTITY, PoseRecord::to_pose),
                execution
                    .samples
                    .first()
                    .and_then(|s| s.objects.get(*index))
                    .map_or(Pose::IDENTITY, |p| PoseRecord::from_pose7(p).to_pose()),
            ),
            None => (Pose::IDENTITY, Pose::IDENTITY),
        };
        let query = relative_to(&exec_frame, &self.exec_world[start..=end]);
        let whole = relative_to(&demo_frame, &self.demo_world);
        let dtw_err = |source| AlignError::Dtw { step, action: action.clone(), source };
        let after = subsequence_dtw(&whole[self.from..], &query, weights).map_err(dtw_err)?;
        // A plan may do things in another order than the demonstration: when the best
        // match anywhere is far better than the best one after the previous match, the
        // step is matched there (and the next search still starts after the previous one).
        let anywhere = match self.from {
            0 => None,
            _ => Some(subsequence_dtw(&whole, &query, weights).map_err(dtw_err)?),
        };
        let (mut a, mut b, m, mut in_order) = match anywhere {
            Some(m) if m.cost < OUT_OF_ORDER_GAIN * after.cost => (m.start, m.end, m, false),
            _ => (self.from + after.start, self.from + after.end, after, true),
        };
        let mut cost = f64::from(m.cost) / query.len() as f64;
        // Relative to where each started, another object's motion can look alike: placing
        // one item on the counter like placing the next, reaching for one jar like reaching
        // for its neighbour. A step that carries its object is therefore searched for only
        // where the demonstration moves that object; any other step only where the tool
        // ends where the step leaves it relative to its object (at the pre-grasp pose).
        let carried = frame.as_ref().is_some_and(|(_, index)| {
            let exec = |i: usize| exec_pose(execution, *index, i);
            displacement(exec(start).as_ref(), exec(end).as_ref()).is_some_and(|d| d > CARRIED_M)
        });
        let want = frame.as_ref().and_then(|(_, index)| self.exec_tool_offset(*index, end));
        // Whether a match ending at demo sample `k` ends the step as it is executed.
        let ends_right = |k: usize| {
            carried
                || frame.as_ref().zip(want).is_none_or(|((name, _), o)| self.ends_near(name, o, k))
        };
        if let Some((name, _)) = &frame {
            let windows = if carried {
                (!moved(demo_pose(demo, name, a), demo_pose(demo, name, b)))
                    .then(|| carrying_windows(demo, name, query.len()))
            } else {
                want.filter(|&o| !self.ends_near(name, o, b))
                    .map(|o| self.ending_windows(name, o, query.len()))
            };
            let mut best: Option<(usize, usize, f64)> = None;
            for (lo, hi) in windows.unwrap_or_default() {
                let w = subsequence_dtw(&whole[lo..=hi], &query, weights).map_err(dtw_err)?;
                let c = f64::from(w.cost) / query.len() as f64;
                if ends_right(lo + w.end) && best.is_none_or(|(_, _, b)| c < b) {
                    best = Some((lo + w.start, lo + w.end, c));
                }
            }
            if let Some((wa, wb, c)) = best {
                (a, b, cost) = (wa, wb, c);
                in_order = wa >= self.from;
            }
        }
        let mut tail_from = None;
        // Where a step starts depends on where the previous one ended: done in another order
        // than demonstrated, a motion's approach differs while its end (reaching the same
        // object the same way) does not. The second half alone is then searched for.
        if cost > MAX_MATCH_COST && query.len() >= MIN_TAIL_QUERY {
            let half = query.len() / 2;
            let tail = subsequence_dtw(&whole, &query[half..], weights).map_err(dtw_err)?;
            let tail_cost = f64::from(tail.cost) / (query.len() - half) as f64;
            // A similar end is not enough: the step's object must move in the matched demo
            // segment exactly when it moves in the step (placing one item where another was
            // placed looks the same relative to where the first one started).
            let same_handling = frame.as_ref().is_none_or(|(name, index)| {
                let demo_moved =
                    moved(demo_pose(demo, name, tail.start), demo_pose(demo, name, tail.end));
                let exec = |i: usize| exec_pose(execution, *index, i);
                demo_moved == moved(exec(start).as_ref(), exec(end).as_ref())
            });
            if tail_cost < cost
                && tail.end > tail.start + 1
                && same_handling
                && ends_right(tail.end)
            {
                (a, b, cost, tail_from) = (tail.start, tail.end, tail_cost, Some(start + half));
                // A partial match is weaker evidence: the next search does not start there.
                in_order = false;
            }
        }
        let t = |i: usize| demo.trajectory.get(i).map_or(0.0, |p| p.t_s);
        let segment = Segment {
            step: action,
            frame: frame.map(|(name, _)| name),
            execution: [start, end],
            demo: [a, b],
            demo_t_s: [t(a), t(b)],
            cost_per_sample: cost,
            tail_from,
        };
        if in_order {
            self.from = b;
        }
        Ok(segment)
    }
}

impl Iterator for Aligner<'_> {
    type Item = Result<Segment, AlignError>;

    fn next(&mut self) -> Option<Self::Item> {
        let (k, execution) = (self.next, self.execution);
        let record = execution.steps.get(k)?;
        let segment = self.segment(k, record);
        // After an error, nothing more.
        self.next = if segment.is_ok() { k + 1 } else { execution.steps.len() };
        Some(segment)
    }
}

/// The object a step acts on: its first argument that the demo tracks and the scene has,
/// with its scene index.
fn step_object(step: &str, demo: &Demo, scene: &SceneSpec) -> Option<(String, usize)> {
    let step = Step::parse_lowercase(step).ok()?;
    step.args.iter().find_map(|a| {
        let tracked = demo.meta.tracked_objects.iter().any(|t| t == a);
        scene.object_index(a).filter(|_| tracked).map(|i| (a.clone(), i))
    })
}

/// The pose of the scene's object `index` at execution sample `i`.
fn exec_pose(execution: &Execution, index: usize, i: usize) -> Option<PoseRecord> {
    execution.samples.get(i).and_then(|s| s.objects.get(index)).map(PoseRecord::from_pose7)
}

/// The pose of the tracked object `name` at demo sample `i`.
fn demo_pose<'d>(demo: &'d Demo, name: &str, i: usize) -> Option<&'d PoseRecord> {
    demo.trajectory.get(i).and_then(|p| p.objects.get(name))
}

/// How far an object must be displaced to count as moved, metres.
const MOVED_M: f64 = 0.02;

/// How far apart two tool positions relative to an object may be and still be the same way
/// of ending a step, metres: above a human-styled demo's approach offsets (3.5 cm sideways,
/// jitter, noise), below the spacing of neighbouring items (12 cm on the kitchen's shelf).
const END_OFFSET_M: f32 = 0.06;

/// How far a step must displace its object to count as carrying it, metres (well above
/// [`MOVED_M`], so that jitter cannot make a step carry what a demo segment leaves alone).
const CARRIED_M: f64 = 0.05;

/// An object displaced at least [`MOTION_M`] over [`MOTION_SPAN_SAMPLES`] samples is in
/// motion (over one sample, sensor noise looks like motion: a human-styled demo's is up to
/// 0.8 mm per axis).
const MOTION_M: f64 = 0.01;
/// See [`MOTION_M`].
const MOTION_SPAN_SAMPLES: usize = 10;

/// Pauses in an object's motion up to this many samples long join its two motions.
const MOTION_GAP_SAMPLES: usize = 15;

/// How far an object is displaced between two of its poses (unknown poses: `None`).
fn displacement(from: Option<&PoseRecord>, to: Option<&PoseRecord>) -> Option<f64> {
    let (a, b) = (from?, to?);
    let d: f64 = a.xyz_m.iter().zip(&b.xyz_m).map(|(x, y)| (x - y) * (x - y)).sum();
    Some(d.sqrt())
}

/// Whether an object moved between two of its poses (unknown poses: no).
fn moved(from: Option<&PoseRecord>, to: Option<&PoseRecord>) -> bool {
    displacement(from, to).is_some_and(|d| d > MOVED_M)
}

/// The demo sample ranges `[lo, hi]` (inclusive) around each of `name`'s motions that
/// carry it at least [`CARRIED_M`], widened by `pad` samples on either side (a step's
/// approach and retreat lie outside its object's motion).
fn carrying_windows(demo: &Demo, name: &str, pad: usize) -> Vec<(usize, usize)> {
    let pose = |i: usize| demo_pose(demo, name, i);
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for k in MOTION_SPAN_SAMPLES..demo.trajectory.len() {
        let from = k - MOTION_SPAN_SAMPLES;
        if displacement(pose(from), pose(k)).is_none_or(|d| d < MOTION_M) {
            continue;
        }
        match runs.last_mut() {
            Some((_, end)) if from <= *end + MOTION_GAP_SAMPLES => *end = k,
            _ => runs.push((from, k)),
        }
    }
    let last = demo.trajectory.len().saturating_sub(1);
    runs.into_iter()
        .filter(|&(a, b)| displacement(pose(a), pose(b)).is_some_and(|d| d > CARRIED_M))
        .map(|(a, b)| (a.saturating_sub(pad), (b + pad).min(last)))
        .collect()
}

/// How many samples (at 30 Hz) a match's end may be from where the tool ends the step.
const END_SLACK_SAMPLES: usize = 15;

/// Whether two tool positions relative to an object are within [`END_OFFSET_M`].
fn near(a: [f32; 3], b: [f32; 3]) -> bool {
    let d: f32 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
    d.sqrt() <= END_OFFSET_M
}

/// A trajectory point's end-effector pose and gripper opening, as DTW compares them.
pub fn demo_sample(p: &TrajectoryPoint) -> Sample {
    let pose = p.ee.to_pose();
    Sample {
        position_m: pose.translation_m,
        rotation_xyzw: pose.rotation_xyzw,
        gripper: p.gripper as f32,
    }
}

/// How far a matched segment is from the true one, in seconds: the larger of the start and
/// end offsets.
pub fn boundary_error_s(demo: &Demo, found: [usize; 2], truth: [usize; 2]) -> f64 {
    let t = |i: usize| demo.trajectory.get(i).map_or(0.0, |p| p.t_s);
    (t(found[0]) - t(truth[0])).abs().max((t(found[1]) - t(truth[1])).abs())
}
