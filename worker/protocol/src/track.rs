//! What the page's 3D view draws: a recorded motion (the demonstration, or the final plan's
//! execution) as a compact sequence of drawable frames, and the plan's steps with their
//! intervals on each.
//!
//! A [`Track`] holds the primitives' template once (shape, colour, label, and the pose of
//! frame 0) and, per frame, only the poses of the slots that move somewhere in the track
//! (seven numbers each: translation, then an `x y z w` quaternion). A frame whose primitive
//! list differs structurally from the template (the oil stream appears, the gauge's column
//! grows) carries its whole primitive list instead. [`Track::scene_at`] turns a frame back
//! into a [`scene::Scene`].

use scene::{Camera, Pose, Primitive, Scene, Shape};
use serde::{Deserialize, Serialize};

/// A pose as seven numbers: translation (metres) then the quaternion `x y z w`.
pub type Pose7 = [f32; 7];

/// Both tracks of a run and its plan's steps (the page's 3D view and timeline).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tracks {
    /// The scene file's camera (the view's starting viewpoint).
    pub camera: Camera,
    /// The demonstration, as the camera recorded it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub demo: Option<Track>,
    /// The final plan executed in the scenario (none: no plan, or no scenario to run it in).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub execution: Option<Track>,
    /// The final plan's steps, in order, with their intervals on the tracks.
    #[serde(default)]
    pub steps: Vec<StepSpan>,
    /// Why a track is missing, in words (for the view to say).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// The final plan simulated on the final PDDL: the symbolic state at each step (none:
    /// the run has no final files, or they do not parse).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub states: Option<PlanStates>,
}

/// The final plan simulated symbolically on the final domain and problem.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanStates {
    /// One entry per step simulated, in order (the last is the failing one, if any).
    pub steps: Vec<StepState>,
    /// The atoms true after the last applied step.
    pub end: Vec<String>,
    /// The goal's top-level literals and whether each holds at the end.
    pub goals: Vec<GoalLiteral>,
}

/// The state before one plan step and what the step changed.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepState {
    /// The atoms true before the step.
    pub before: Vec<String>,
    /// The atoms it made true.
    pub added: Vec<String>,
    /// The atoms it made false.
    pub deleted: Vec<String>,
    /// Its precondition literals that were false (empty: it was applicable).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unsatisfied: Vec<String>,
}

/// A goal literal and whether it holds at the plan's end.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GoalLiteral {
    /// The literal, e.g. `(in_tube dipstick dipstick_tube)`.
    pub literal: String,
    /// Whether it holds.
    pub holds: bool,
}

/// One plan step and where it is on the tracks (frame indices, inclusive).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepSpan {
    /// The step, `(action arg ...)`.
    pub step: String,
    /// Where cross-validation's DTW matched the step in the demonstration (none: it was not
    /// matched, or the run did not get that far).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub demo: Option<[usize; 2]>,
    /// The step's frames in the execution (none: it was not executed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub execution: Option<[usize; 2]>,
    /// Why the robot could not execute this step, in words (the execution stops here).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refused: Option<String>,
}

impl StepSpan {
    /// The step's arguments (the objects it is about), lower case as written.
    pub fn arguments(&self) -> Vec<&str> {
        let inner = self.step.trim().trim_start_matches('(').trim_end_matches(')');
        inner.split_whitespace().skip(1).collect()
    }
}

/// A primitive without its pose: what stays the same from frame to frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Slot {
    /// The geometry.
    pub shape: Shape,
    /// The colour (sRGB, alpha).
    pub color_rgba: [f32; 4],
    /// The object's name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
}

impl Slot {
    fn of(p: &Primitive) -> Slot {
        Slot { shape: p.shape, color_rgba: p.color_rgba, label: p.label.clone() }
    }

    fn matches(&self, p: &Primitive) -> bool {
        self.shape == p.shape && self.color_rgba == p.color_rgba && self.label == p.label
    }

    fn at(&self, pose: &Pose7) -> Primitive {
        Primitive {
            shape: self.shape,
            world_from_shape: from_pose7(pose),
            color_rgba: self.color_rgba,
            label: self.label.clone(),
        }
    }
}

/// One frame of a track.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackFrame {
    /// The template's primitives, the moving slots at these poses (in `Track::moving`
    /// order).
    Poses(Vec<Pose7>),
    /// A frame that differs from the template: every primitive.
    Full(Vec<Primitive>),
}

/// A recorded motion as drawable frames.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// Each frame's time, seconds (increasing).
    pub times_s: Vec<f32>,
    /// Each frame's sample in the recording it was taken from.
    pub samples: Vec<usize>,
    /// The primitives of frame 0 without their poses.
    pub template: Vec<Slot>,
    /// The poses of frame 0, one per template slot.
    pub rest: Vec<Pose7>,
    /// The template slots whose pose changes somewhere in the track.
    pub moving: Vec<usize>,
    /// The frames.
    pub frames: Vec<TrackFrame>,
    /// The end effector's position in each frame, metres.
    pub ee_path_m: Vec<[f32; 3]>,
    /// Frames that are keyframes (for the demonstration: the proximity heuristic's).
    #[serde(default)]
    pub keyframes: Vec<usize>,
}

/// The seven numbers of `pose`.
pub fn pose7(pose: &Pose) -> Pose7 {
    let [x, y, z] = pose.translation_m;
    let [qx, qy, qz, qw] = pose.rotation_xyzw;
    [x, y, z, qx, qy, qz, qw]
}

/// The pose of seven numbers.
pub fn from_pose7(p: &Pose7) -> Pose {
    Pose { translation_m: [p[0], p[1], p[2]], rotation_xyzw: [p[3], p[4], p[5], p[6]] }
}

/// Whether `p` can be drawn: finite sizes that are not negative, a pose whose rotation can be
/// normalised, finite colours (what `render` accepts).
pub fn is_drawable(p: &Primitive) -> bool {
    p.shape.validate().is_ok()
        && p.world_from_shape.translation_m.iter().all(|x| x.is_finite())
        && p.world_from_shape.normalized().is_some()
        && p.color_rgba.iter().all(|c| c.is_finite())
}

/// What a [`TrackBuilder`] left out of odd input (non-finite numbers would not survive JSON,
/// and times or samples out of order would break the track's lookups).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cleaned {
    /// Frames left out: their time was not a finite number, or not after the previous
    /// frame's, or their sample not after the previous frame's.
    pub frames_skipped: usize,
    /// Primitives left out of their frame: not drawable ([`is_drawable`]).
    pub primitives_dropped: usize,
    /// End-effector positions that were not finite (the previous one is kept instead).
    pub ee_replaced: usize,
}

impl Cleaned {
    /// What was left out of `what` (`the demonstration`), in words; none when nothing was.
    pub fn note(&self, what: &str) -> Option<String> {
        let mut parts = Vec::new();
        if self.frames_skipped > 0 {
            parts.push(format!(
                "{} frame(s) skipped (a time or sample that is not a number or out of order)",
                self.frames_skipped
            ));
        }
        if self.primitives_dropped > 0 {
            parts.push(format!(
                "{} object pose(s) or size(s) that are not finite numbers left undrawn",
                self.primitives_dropped
            ));
        }
        if self.ee_replaced > 0 {
            parts.push(format!(
                "{} end-effector position(s) that are not finite replaced by the previous one",
                self.ee_replaced
            ));
        }
        (!parts.is_empty()).then(|| format!("{what}: {}", parts.join("; ")))
    }
}

/// Builds a [`Track`] frame by frame ([`Track::builder`]).
#[derive(Debug, Default)]
pub struct TrackBuilder {
    frames: Vec<Vec<Primitive>>,
    times_s: Vec<f32>,
    samples: Vec<usize>,
    ee_path_m: Vec<[f32; 3]>,
    cleaned: Cleaned,
}

impl TrackBuilder {
    /// Adds the frame of recording sample `sample` at `t_s` with the end effector at
    /// `ee_m`, drawn as `primitives`. A frame whose time is not finite or not after the
    /// last one's, or whose sample is not after the last one's, is skipped; primitives
    /// that cannot be drawn are dropped; a non-finite end effector keeps the last position
    /// (all counted in [`TrackBuilder::cleaned`]). Whether the frame was added.
    pub fn push(
        &mut self,
        sample: usize,
        t_s: f32,
        ee_m: [f32; 3],
        mut primitives: Vec<Primitive>,
    ) -> bool {
        let in_order = t_s.is_finite()
            && self.times_s.last().is_none_or(|&last| t_s > last)
            && self.samples.last().is_none_or(|&last| sample > last);
        if !in_order {
            self.cleaned.frames_skipped += 1;
            return false;
        }
        let n = primitives.len();
        primitives.retain(is_drawable);
        self.cleaned.primitives_dropped += n - primitives.len();
        let ee_m = if ee_m.iter().all(|x| x.is_finite()) {
            ee_m
        } else {
            self.cleaned.ee_replaced += 1;
            self.ee_path_m.last().copied().unwrap_or([0.0; 3])
        };
        self.frames.push(primitives);
        self.times_s.push(t_s);
        self.samples.push(sample);
        self.ee_path_m.push(ee_m);
        true
    }

    /// What was left out so far.
    pub fn cleaned(&self) -> Cleaned {
        self.cleaned
    }

    /// The track, `keyframes` given as recording samples (each is mapped to the frame
    /// taken at or just before it; in order, each once).
    pub fn finish(self, keyframe_samples: &[usize]) -> Track {
        let TrackBuilder { frames, times_s, samples, ee_path_m, cleaned: _ } = self;
        let first = frames.first().cloned().unwrap_or_default();
        let template: Vec<Slot> = first.iter().map(Slot::of).collect();
        let rest: Vec<Pose7> = first.iter().map(|p| pose7(&p.world_from_shape)).collect();
        let fits = |f: &[Primitive]| {
            f.len() == template.len() && template.iter().zip(f).all(|(s, p)| s.matches(p))
        };
        let mut is_moving = vec![false; template.len()];
        for f in frames.iter().filter(|f| fits(f)) {
            for (k, p) in f.iter().enumerate() {
                if pose7(&p.world_from_shape) != rest[k] {
                    is_moving[k] = true;
                }
            }
        }
        let moving: Vec<usize> = (0..template.len()).filter(|&k| is_moving[k]).collect();
        let frames = frames
            .into_iter()
            .map(|f| {
                if fits(&f) {
                    TrackFrame::Poses(
                        moving.iter().map(|&k| pose7(&f[k].world_from_shape)).collect(),
                    )
                } else {
                    TrackFrame::Full(f)
                }
            })
            .collect();
        let mut track = Track {
            times_s,
            samples,
            template,
            rest,
            moving,
            frames,
            ee_path_m,
            keyframes: vec![],
        };
        let mut keyframes: Vec<usize> =
            keyframe_samples.iter().filter_map(|&s| track.frame_of_sample(s)).collect();
        keyframes.sort_unstable();
        keyframes.dedup();
        track.keyframes = keyframes;
        track
    }
}

impl Track {
    /// A builder of a track.
    pub fn builder() -> TrackBuilder {
        TrackBuilder::default()
    }

    /// The number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether the track has no frames.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The track's duration, seconds (the last frame's time).
    pub fn duration_s(&self) -> f32 {
        self.times_s.last().copied().unwrap_or(0.0)
    }

    /// The frame taken at recording sample `sample` or the last one before it (none: before
    /// the first frame, or no frames).
    pub fn frame_of_sample(&self, sample: usize) -> Option<usize> {
        match self.samples.binary_search(&sample) {
            Ok(k) => Some(k),
            Err(0) => None,
            Err(k) => Some(k - 1),
        }
    }

    /// The frame shown at `t_s` seconds: the last one at or before it (the first before it
    /// starts).
    pub fn frame_at_time(&self, t_s: f32) -> usize {
        self.times_s.partition_point(|&t| t <= t_s).saturating_sub(1)
    }

    /// The primitives of frame `index` (none past the end, or for a malformed frame).
    pub fn primitives(&self, index: usize) -> Option<Vec<Primitive>> {
        match self.frames.get(index)? {
            TrackFrame::Full(all) => Some(all.clone()),
            TrackFrame::Poses(poses) => {
                if poses.len() != self.moving.len() || self.rest.len() != self.template.len() {
                    return None;
                }
                let mut out: Vec<Primitive> =
                    self.template.iter().zip(&self.rest).map(|(s, p)| s.at(p)).collect();
                for (&k, pose) in self.moving.iter().zip(poses) {
                    let slot = self.template.get(k)?;
                    *out.get_mut(k)? = slot.at(pose);
                }
                Some(out)
            }
        }
    }

    /// Frame `index` as a drawable scene seen by `camera` (none past the end).
    pub fn scene_at(&self, index: usize, camera: Camera) -> Option<Scene> {
        let mut scene = Scene::new(camera);
        scene.objects = self.primitives(index)?;
        Some(scene)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(x: f32, label: &str) -> Primitive {
        Primitive::new(
            Shape::Box { half_extents_m: [0.1; 3] },
            Pose { translation_m: [x, 0.0, 0.0], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] },
            [0.5, 0.5, 0.5],
        )
        .with_label(label)
    }

    fn camera() -> Camera {
        Camera::look_at([2.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.8, 64, 48)
    }

    #[test]
    fn frames_round_trip_and_only_moving_slots_are_sent() {
        let mut b = Track::builder();
        for k in 0..4 {
            let x = k as f32 * 0.1;
            b.push(k * 2, k as f32 / 15.0, [x, 0.0, 0.0], vec![cube(5.0, "table"), cube(x, "cup")]);
        }
        let track = b.finish(&[0, 3, 4]);
        assert_eq!(track.moving, [1]);
        assert_eq!(track.len(), 4);
        assert_eq!(track.keyframes, [0, 1, 2]);
        for k in 0..4 {
            let x = k as f32 * 0.1;
            assert_eq!(track.primitives(k).unwrap(), vec![cube(5.0, "table"), cube(x, "cup")]);
        }
        let text = serde_json::to_string(&track).unwrap();
        let back: Track = serde_json::from_str(&text).unwrap();
        assert_eq!(back, track);
        assert_eq!(back.scene_at(3, camera()).unwrap().objects[1], cube(0.3, "cup"));
        assert!(track.scene_at(4, camera()).is_none());
    }

    #[test]
    fn a_frame_of_another_structure_carries_every_primitive() {
        let mut b = Track::builder();
        b.push(0, 0.0, [0.0; 3], vec![cube(0.0, "cup")]);
        b.push(1, 0.1, [0.0; 3], vec![cube(0.1, "cup"), cube(0.0, "oil")]);
        b.push(2, 0.2, [0.0; 3], vec![cube(0.2, "cup")]);
        let track = b.finish(&[]);
        assert!(matches!(&track.frames[1], TrackFrame::Full(all) if all.len() == 2));
        assert!(matches!(&track.frames[2], TrackFrame::Poses(p) if p.len() == 1));
        assert_eq!(track.primitives(1).unwrap()[1], cube(0.0, "oil"));
        assert_eq!(track.primitives(2).unwrap(), vec![cube(0.2, "cup")]);
    }

    #[test]
    fn times_and_samples_map_to_frames() {
        let mut b = Track::builder();
        for k in 0..3 {
            b.push(10 + k * 2, k as f32, [0.0; 3], vec![]);
        }
        let track = b.finish(&[]);
        assert_eq!(track.frame_of_sample(9), None);
        assert_eq!(track.frame_of_sample(11), Some(0));
        assert_eq!(track.frame_of_sample(99), Some(2));
        assert_eq!(track.frame_at_time(-1.0), 0);
        assert_eq!(track.frame_at_time(1.5), 1);
        assert_eq!(track.frame_at_time(9.0), 2);
        assert_eq!(track.duration_s(), 2.0);
        assert!(Track::default().primitives(0).is_none());
        assert_eq!(Track::default().frame_at_time(1.0), 0);
    }

    #[test]
    fn a_malformed_frame_is_none_not_a_panic() {
        let mut b = Track::builder();
        b.push(0, 0.0, [0.0; 3], vec![cube(0.0, "cup")]);
        b.push(1, 0.1, [0.0; 3], vec![cube(0.1, "cup")]);
        let mut track = b.finish(&[]);
        track.frames[1] = TrackFrame::Poses(vec![]);
        assert!(track.primitives(1).is_none());
        track.moving = vec![7];
        track.frames[1] = TrackFrame::Poses(vec![[0.0; 7]]);
        assert!(track.primitives(1).is_none());
    }

    #[test]
    fn odd_input_is_left_out_and_counted() {
        let mut b = Track::builder();
        assert!(b.push(0, 0.0, [0.0; 3], vec![cube(0.0, "cup")]));
        assert!(
            !b.push(1, f32::NAN, [0.0; 3], vec![cube(0.0, "cup")]),
            "a time that is not a number"
        );
        assert!(!b.push(2, 0.0, [0.0; 3], vec![cube(0.0, "cup")]), "a time not after the last");
        assert!(!b.push(0, 0.5, [0.0; 3], vec![cube(0.0, "cup")]), "a sample not after the last");
        assert!(b.push(3, 0.1, [f32::NAN, 0.0, 0.0], vec![cube(f32::INFINITY, "cup")]));
        let mut flat = cube(0.2, "cup");
        flat.world_from_shape.rotation_xyzw = [0.0; 4];
        let mut tiny = cube(0.2, "crumb");
        tiny.shape = Shape::Sphere { radius_m: -1.0 };
        assert!(b.push(4, 0.2, [1.0, 2.0, 3.0], vec![cube(0.3, "cup"), flat, tiny]));
        assert_eq!(
            b.cleaned(),
            Cleaned { frames_skipped: 3, primitives_dropped: 3, ee_replaced: 1 }
        );
        let note = b.cleaned().note("the demonstration").unwrap();
        assert!(note.starts_with("the demonstration: 3 frame(s) skipped"), "{note}");
        let track = b.finish(&[4, 0, 3, 3]);
        assert_eq!(track.samples, [0, 3, 4]);
        assert_eq!(track.ee_path_m, [[0.0; 3], [0.0; 3], [1.0, 2.0, 3.0]]);
        assert_eq!(track.keyframes, [0, 1, 2], "in order, each once");
        assert!(track.primitives(1).unwrap().is_empty());
        assert_eq!(track.primitives(2).unwrap(), vec![cube(0.3, "cup")]);
        // Everything left is finite, so the track survives JSON.
        let back: Track = serde_json::from_str(&serde_json::to_string(&track).unwrap()).unwrap();
        assert_eq!(back, track);
        assert_eq!(Cleaned::default().note("x"), None);
    }

    #[test]
    fn an_empty_track_answers_without_panicking() {
        let track = Track::builder().finish(&[0, 5]);
        assert!(track.is_empty() && track.keyframes.is_empty());
        assert_eq!(track.duration_s(), 0.0);
        assert_eq!(track.frame_of_sample(3), None);
        assert!(track.scene_at(0, camera()).is_none());
    }

    #[test]
    fn a_steps_arguments_are_its_objects() {
        let s = StepSpan {
            step: "(pour oil_bottle engine)".into(),
            demo: None,
            execution: None,
            refused: None,
        };
        assert_eq!(s.arguments(), ["oil_bottle", "engine"]);
        let s = StepSpan { step: "(home)".into(), demo: None, execution: None, refused: None };
        assert!(s.arguments().is_empty());
    }
}
