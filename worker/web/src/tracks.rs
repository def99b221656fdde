//! What the page's 3D view draws of a run ([`protocol::Tracks`]): the demonstration's
//! trajectory and the final plan executed in the scenario, each as frames of
//! `sim::frame` primitives at most [`MAX_FPS`] a second, and the plan's steps with the
//! demonstration interval cross-validation's DTW matched each to and its execution frames.

use std::collections::BTreeMap;

use demo::{Demo, TrajectoryPoint};
use pipeline::{Event, RunRecord};
use protocol::{GoalLiteral, PlanStates, StepSpan, StepState, Track, Tracks};
use sim::{Sample, Scenario, Step};

/// The most frames a second a track keeps (the recordings are sampled at 30 Hz).
pub const MAX_FPS: f32 = 15.0;

/// The tracks of a finished run on `demo` (with `scenario`, when its scene is built in).
pub fn tracks(record: &RunRecord, demo: &Demo, scenario: Option<&Scenario>) -> Tracks {
    let mut tracks = tracks_of(&record.result.plan, &record.events, demo, scenario);
    tracks.states = record.result.files.as_ref().and_then(|files| {
        plan_states(&files.domain, &files.problem, &record.result.plan, &mut tracks.notes)
    });
    tracks
}

/// `plan` simulated on `domain` and `problem` (none, with a note, when they do not parse).
fn plan_states(
    domain: &str,
    problem: &str,
    plan: &[String],
    notes: &mut Vec<String>,
) -> Option<PlanStates> {
    let analysis = pddl::analyze(pddl::Input { domain, problem: Some(problem), plan: None });
    let Some(parsed_problem) = analysis.problem.as_ref().filter(|_| !analysis.has_errors()) else {
        notes.push("the final files have errors: there is no symbolic state to show".into());
        return None;
    };
    let text: String = plan.iter().map(|s| format!("{s}\n")).collect();
    let trace =
        planner::validate::trace(&analysis.domain, parsed_problem, &pddl::parse_plan(&text).value);
    Some(PlanStates {
        steps: trace
            .steps
            .into_iter()
            .map(|s| StepState {
                before: s.before,
                added: s.added,
                deleted: s.deleted,
                unsatisfied: s.unsatisfied,
            })
            .collect(),
        end: trace.end,
        goals: trace
            .goals
            .into_iter()
            .map(|(literal, holds)| GoalLiteral { literal, holds })
            .collect(),
    })
}

/// The tracks of `plan`, the final plan of a run whose events are `events`. Nothing here
/// fails: what cannot be drawn is left out and said in [`Tracks::notes`].
fn tracks_of(
    plan: &[String],
    events: &[Event],
    demo: &Demo,
    scenario: Option<&Scenario>,
) -> Tracks {
    let mut notes = Vec::new();
    let Some(scenario) = scenario else {
        return Tracks {
            camera: finite_camera(demo_camera(demo)),
            demo: None,
            execution: None,
            steps: plan
                .iter()
                .map(|s| StepSpan { step: s.clone(), demo: None, execution: None, refused: None })
                .collect(),
            notes: vec![
                "this demonstration's scene is not a built-in one: there is nothing to draw it with, and no scenario to execute the plan in".into(),
            ],
            states: None,
        };
    };
    let camera = finite_camera(scenario.scene.camera.to_camera());
    let demo_track = demo_track(demo, scenario, &mut notes);
    let (execution, step_ranges, refusal) = if plan.is_empty() {
        notes.push("the run has no plan: there is no execution to show".into());
        (None, Vec::new(), None)
    } else {
        match execution_track(scenario, plan, &mut notes) {
            Some(Executed { track, ranges, refusal }) => (Some(track), ranges, refusal),
            None => (None, Vec::new(), None),
        }
    };
    let matched = demo_segments(events);
    let steps = plan
        .iter()
        .enumerate()
        .map(|(k, step)| StepSpan {
            step: step.clone(),
            demo: demo_track.as_ref().and_then(|track| {
                let [a, b] = matched.get(&(k + 1))?;
                frames_of_samples(track, *a, *b)
            }),
            execution: step_ranges.get(k).copied().flatten(),
            refused: refusal.as_ref().filter(|(step, _)| *step == k + 1).map(|(_, r)| r.clone()),
        })
        .collect();
    Tracks { camera, demo: demo_track, execution, steps, notes, states: None }
}

/// The frames of samples `a..=b` on `track`: from the frame shown at `a` (the first frame
/// when `a` is before it) to the one shown at `b` (none: `b` is before the track, or the
/// interval is backwards).
fn frames_of_samples(track: &Track, a: usize, b: usize) -> Option<[usize; 2]> {
    if a > b {
        return None;
    }
    let end = track.frame_of_sample(b)?;
    Some([track.frame_of_sample(a).unwrap_or(0).min(end), end])
}

/// `camera` when its numbers are finite (they travel as JSON), or the default view.
fn finite_camera(camera: scene::Camera) -> scene::Camera {
    let finite =
        camera.eye_m.iter().chain(&camera.target_m).chain(&camera.up).all(|x| x.is_finite())
            && [camera.fov_y_rad, camera.near_m, camera.far_m].iter().all(|x| x.is_finite())
            && camera
                .intrinsics_px
                .is_none_or(|k| [k.fx, k.fy, k.cx, k.cy].iter().all(|x| x.is_finite()));
    if finite && camera.validate().is_ok() { camera } else { default_camera() }
}

fn default_camera() -> scene::Camera {
    scene::Camera::look_at([1.5, -1.5, 1.2], [0.0; 3], [0.0, 0.0, 1.0], 0.8, 640, 480)
}

/// The demo's own camera when no scene file gives one.
fn demo_camera(demo: &Demo) -> scene::Camera {
    let c = &demo.meta.camera;
    let k = scene::Intrinsics {
        fx: c.intrinsics.fx as f32,
        fy: c.intrinsics.fy as f32,
        cx: c.intrinsics.cx as f32,
        cy: c.intrinsics.cy as f32,
    };
    scene::Camera::from_intrinsics(k, c.world_from_camera.to_pose(), c.width_px, c.height_px)
        .unwrap_or_else(|_| default_camera())
}

/// Whether a frame at `t_s` is kept after one kept at `last_s` (at most [`MAX_FPS`]).
fn keep(last_s: Option<f32>, t_s: f32) -> bool {
    last_s.is_none_or(|last| t_s - last >= 1.0 / MAX_FPS - 1e-4)
}

/// The demonstration's trajectory drawn in the scenario's scene: each point's end effector,
/// gripper, objects (by name) and doors on the scene's initial state (none, with a note,
/// when nothing of it can be drawn).
fn demo_track(demo: &Demo, scenario: &Scenario, notes: &mut Vec<String>) -> Option<Track> {
    let scene = &scenario.scene;
    let base = match sim::World::new(scene) {
        Ok(world) => world.sample(),
        Err(e) => {
            notes.push(format!(
                "the demonstration cannot be drawn: the scene cannot be built ({e})"
            ));
            return None;
        }
    };
    let doors = demo::door_names(scene);
    let camera = scene.camera.to_camera();
    let mut builder = Track::builder();
    let mut last = None;
    let n = demo.trajectory.len();
    for (k, p) in demo.trajectory.iter().enumerate() {
        let t_s = p.t_s as f32;
        if !(keep(last, t_s) || k + 1 == n) {
            continue;
        }
        let sample = sample_of_point(&base, scene, &doors, p);
        let picture = sim::frame::frame(scene, &sample, camera);
        if builder.push(k, t_s, [sample.tcp[0], sample.tcp[1], sample.tcp[2]], picture.objects) {
            last = Some(t_s);
        }
    }
    notes.extend(builder.cleaned().note("the demonstration"));
    let keyframes: Vec<usize> = demo.meta.keyframes.iter().map(|k| k.sample).collect();
    let track = builder.finish(&keyframes);
    if track.is_empty() {
        notes.push("the demonstration has no trajectory points to draw".into());
        return None;
    }
    Some(track)
}

/// A trajectory point as a simulator sample on `base` (the scene's initial state: oil, mounts).
fn sample_of_point(
    base: &Sample,
    scene: &scene::SceneSpec,
    doors: &[String],
    p: &TrajectoryPoint,
) -> Sample {
    let mut s = base.clone();
    s.t_s = p.t_s as f32;
    s.tcp = protocol::track::pose7(&p.ee.to_pose());
    s.gripper = p.gripper as f32;
    for (o, pose) in scene.objects.iter().zip(s.objects.iter_mut()) {
        if let Some(r) = p.objects.get(&o.name) {
            *pose = protocol::track::pose7(&r.to_pose());
        }
    }
    for (name, angle) in doors.iter().zip(s.doors.iter_mut()) {
        if let Some(a) = p.articulations.get(name) {
            *angle = *a as f32;
        }
    }
    s.held = None;
    s.held_door = None;
    s
}

/// The final plan executed for the view.
struct Executed {
    track: Track,
    /// Each executed step's frames (none: not executed).
    ranges: Vec<Option<[usize; 2]>>,
    /// The step the robot could not execute (from 1) and why.
    refusal: Option<(usize, String)>,
}

/// The plan executed from the scenario's initial state (as the pipeline's execution check
/// does; the simulation is deterministic), and each step's frames (none: not executed).
/// None, with a note, when nothing was executed.
fn execution_track(
    scenario: &Scenario,
    plan: &[String],
    notes: &mut Vec<String>,
) -> Option<Executed> {
    let mut steps = Vec::with_capacity(plan.len());
    for (k, text) in plan.iter().enumerate() {
        match Step::parse_lowercase(text) {
            Ok(step) => steps.push(step),
            Err(e) => {
                notes.push(format!(
                    "the execution stops before step {} ({text}), which cannot be read: {e}",
                    k + 1
                ));
                break;
            }
        }
    }
    let run = match scenario.execute(&steps) {
        Ok(run) => run,
        Err(e) => {
            notes.push(format!("the plan cannot be executed for the view: {e}"));
            return None;
        }
    };
    if let Some(failure) = &run.failure {
        notes.push(format!("the execution stops: {failure}"));
    }
    let refusal = run.failure.as_ref().map(|f| (f.step, f.reason.to_string()));
    let scene = &scenario.scene;
    let camera = scene.camera.to_camera();
    let mut builder = Track::builder();
    let mut last = None;
    let n = run.samples.len();
    let boundaries: Vec<usize> = run.steps.iter().flat_map(|s| [s.start, s.end]).collect();
    for (k, s) in run.samples.iter().enumerate() {
        if !(keep(last, s.t_s) || k + 1 == n || boundaries.contains(&k)) {
            continue;
        }
        let picture = sim::frame::frame(scene, s, camera);
        if builder.push(k, s.t_s, [s.tcp[0], s.tcp[1], s.tcp[2]], picture.objects) {
            last = Some(s.t_s);
        }
    }
    notes.extend(builder.cleaned().note("the execution"));
    let track = builder.finish(&boundaries);
    if track.is_empty() {
        notes.push("the execution has no samples to draw".into());
        return None;
    }
    let ranges = run.steps.iter().map(|s| frames_of_samples(&track, s.start, s.end)).collect();
    Some(Executed { track, ranges, refusal })
}

/// The demonstration samples cross-validation matched each step of the final execution to
/// (steps from 1): the segments after the last `executed` event.
fn demo_segments(events: &[Event]) -> BTreeMap<usize, [usize; 2]> {
    let mut out = BTreeMap::new();
    for event in events {
        match event {
            Event::Executed { .. } => out.clear(),
            Event::Segment { step, segment } => {
                out.insert(*step, segment.demo);
            }
            _ => {}
        }
    }
    out
}

#[cfg(all(test, not(target_arch = "wasm32")))]
#[allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
mod tests {
    use super::*;

    /// check-oil's scenario, its expert demonstration (no images) and its expert plan.
    fn check_oil() -> (Scenario, Demo, Vec<String>) {
        let task = grading::builtin_task("check-oil").unwrap();
        let file = record::record_without_images(&task, 0, &record::Style::human(), 5.0).unwrap();
        (task.scenario.clone(), file.demo, task.grading.spec.expert_plan.clone())
    }

    fn segment(step: usize, demo: [usize; 2]) -> Event {
        Event::Segment {
            step,
            segment: demo::Segment {
                step: String::new(),
                frame: None,
                execution: [0, 0],
                demo,
                demo_t_s: [0.0, 0.0],
                cost_per_sample: 0.0,
                tail_from: None,
            },
        }
    }

    fn executed() -> Event {
        Event::Executed {
            version: 0,
            plan: vec![],
            report: pipeline::checks::execution::ExecutionReport {
                ok: true,
                steps: vec![],
                failure: None,
                feedback: String::new(),
            },
        }
    }

    #[test]
    fn frames_are_kept_at_most_fifteen_a_second() {
        let times: Vec<f32> = (0..31).map(|k| k as f32 / 30.0).collect();
        let mut last = None;
        let kept = times
            .iter()
            .filter(|&&t| {
                let k = keep(last, t);
                if k {
                    last = Some(t);
                }
                k
            })
            .count();
        assert_eq!(kept, 16);
    }

    #[test]
    fn the_demo_and_the_executed_plan_make_two_tracks_with_each_steps_interval() {
        let (scenario, demo, plan) = check_oil();
        let events = [segment(1, [0, 40]), executed(), segment(1, [3, 30]), segment(2, [31, 60])];
        let tracks = tracks_of(&plan, &events, &demo, Some(&scenario));
        assert!(tracks.notes.is_empty(), "{:?}", tracks.notes);
        let track = tracks.demo.as_ref().unwrap();
        let execution = tracks.execution.as_ref().unwrap();
        // Only the segments after the last execution count; samples become frames.
        assert_eq!(tracks.steps[0].demo, frames_of_samples(track, 3, 30));
        assert_eq!(tracks.steps[1].demo, frames_of_samples(track, 31, 60));
        assert!(tracks.steps[2..].iter().all(|s| s.demo.is_none()));
        let [a, b] = tracks.steps[0].demo.unwrap();
        assert!(a < b && track.samples[b] <= 30 && track.samples[a] <= 3, "{a} {b}");
        // Each executed step has its frames, in order, within the execution track.
        let ranges: Vec<[usize; 2]> = tracks.steps.iter().map(|s| s.execution.unwrap()).collect();
        assert_eq!(ranges.len(), plan.len());
        assert!(ranges.windows(2).all(|w| w[0][1] <= w[1][0]), "{ranges:?}");
        assert!(ranges.iter().all(|[a, b]| a <= b && *b < execution.len()));
        assert!(track.keyframes.iter().all(|&k| k < track.len()));
        // The tracks survive the page's JSON.
        let text = serde_json::to_string(&tracks).unwrap();
        assert_eq!(serde_json::from_str::<Tracks>(&text).unwrap(), tracks);
    }

    #[test]
    fn odd_runs_and_demos_are_said_in_notes_not_panics() {
        let (scenario, demo, plan) = check_oil();
        // No plan: the demo alone.
        let tracks = tracks_of(&[], &[], &demo, Some(&scenario));
        assert!(tracks.demo.is_some() && tracks.execution.is_none() && tracks.steps.is_empty());
        assert!(tracks.notes[0].contains("no plan"), "{:?}", tracks.notes);
        // A step that cannot be read: the steps before it are executed.
        let mut unreadable = plan.clone();
        unreadable[2] = "(".into();
        let tracks = tracks_of(&unreadable, &[], &demo, Some(&scenario));
        assert!(tracks.steps[..2].iter().all(|s| s.execution.is_some()), "{:?}", tracks.steps);
        assert!(tracks.steps[2..].iter().all(|s| s.execution.is_none()));
        assert!(tracks.notes.iter().any(|n| n.contains("before step 3")), "{:?}", tracks.notes);
        // A step the robot cannot do: the execution stops there.
        let mut refused = plan.clone();
        refused.insert(0, plan[plan.len() - 1].clone());
        let tracks = tracks_of(&refused, &[], &demo, Some(&scenario));
        assert!(
            tracks.notes.iter().any(|n| n.contains("the execution stops")),
            "{:?}",
            tracks.notes
        );
        // The step refused says why; no other step does.
        assert!(
            tracks.steps[0].refused.as_ref().is_some_and(|r| !r.is_empty()),
            "{:?}",
            tracks.steps
        );
        assert!(tracks.steps[1..].iter().all(|s| s.refused.is_none()), "{:?}", tracks.steps);
        // A zero-length demonstration, and a demonstration whose poses are not numbers.
        let mut empty = demo.clone();
        empty.trajectory.clear();
        let tracks = tracks_of(&plan, &[segment(1, [0, 4])], &empty, Some(&scenario));
        assert!(tracks.demo.is_none() && tracks.execution.is_some());
        assert!(tracks.steps.iter().all(|s| s.demo.is_none()));
        assert!(
            tracks.notes.iter().any(|n| n.contains("no trajectory points")),
            "{:?}",
            tracks.notes
        );
        let mut nan = demo.clone();
        nan.trajectory[0].ee.xyz_m[0] = f64::NAN;
        nan.trajectory[1].t_s = f64::NAN;
        for r in nan.trajectory[2].objects.values_mut() {
            r.xyz_m = [f64::INFINITY; 3];
        }
        let tracks = tracks_of(&plan, &[], &nan, Some(&scenario));
        assert!(tracks.demo.is_some());
        let note = tracks.notes.iter().find(|n| n.starts_with("the demonstration:"));
        assert!(note.is_some_and(|n| n.contains("not finite")), "{:?}", tracks.notes);
        let text = serde_json::to_string(&tracks).unwrap();
        assert_eq!(serde_json::from_str::<Tracks>(&text).unwrap(), tracks, "finite numbers only");
        // No built-in scene: nothing drawn, the steps still listed.
        let tracks = tracks_of(&plan, &[], &demo, None);
        assert!(tracks.demo.is_none() && tracks.execution.is_none());
        assert_eq!(tracks.steps.len(), plan.len());
        assert_eq!(tracks.notes.len(), 1);
    }

    #[test]
    fn samples_map_to_frames_or_to_nothing() {
        let mut b = Track::builder();
        for k in 0..4 {
            b.push(10 + k * 10, k as f32, [0.0; 3], vec![]);
        }
        let track = b.finish(&[]);
        assert_eq!(frames_of_samples(&track, 0, 25), Some([0, 1]));
        assert_eq!(frames_of_samples(&track, 20, 99), Some([1, 3]));
        assert_eq!(frames_of_samples(&track, 0, 5), None, "before the track");
        assert_eq!(frames_of_samples(&track, 30, 20), None, "backwards");
        assert_eq!(frames_of_samples(&Track::default(), 0, 5), None);
    }

    #[test]
    fn a_camera_that_is_not_finite_is_replaced() {
        let mut c = default_camera();
        c.eye_m[1] = f32::NAN;
        assert_eq!(finite_camera(c), default_camera());
        let fine = scene::Camera::look_at([2.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.7, 64, 48);
        assert_eq!(finite_camera(fine), fine);
    }
}
