//! Per-action DTW: Λ's execution of each task's expert plan, matched step by step against a
//! human-styled demonstration (other speeds, pauses, detours, approach offsets, jitter, sensor
//! noise), finds every action's true demo segment: both boundaries within
//! [`TOLERANCE_S`] of the recorded truth, on all six tasks and several seeds.

#![cfg(not(target_arch = "wasm32"))] // Native tests; the matcher's wasm test is in dtw.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use demo::align::{align, boundary_error_s};
use dtw::Weights;
use grading::builtin_tasks;
use record::draft;
use record::{Style, record};

/// The largest offset allowed between a found boundary and the true one, seconds. A pause
/// before a step (the human style pauses up to 1 s) looks the same whether it is counted as
/// the end of the previous step or the start of this one, so a boundary may land on either
/// side of it: the tolerance is the longest pause plus half a second.
const TOLERANCE_S: f64 = 1.5;

#[test]
fn every_action_is_found_in_a_styled_demo() {
    let mut report = Vec::new();
    let mut errors = Vec::new();
    for task in builtin_tasks().unwrap() {
        let execution = task.scenario.execute(&task.expert_steps().unwrap()).unwrap();
        for seed in 0..2 {
            let rec = record(&task, seed, &Style::human()).unwrap();
            let d = draft(&task, &rec, 1.0);
            let frames = vec![Vec::new(); d.frame_samples.len()];
            let demo::DemoFile { demo, annotations } = d.finish(frames).unwrap();
            let segments =
                align(&demo, &task.scenario.scene, &execution, &Weights::default()).unwrap();
            let truth = &annotations.steps;
            assert_eq!(segments.len(), truth.len());
            for (s, t) in segments.iter().zip(truth) {
                assert_eq!(s.step, t.step);
                let err = boundary_error_s(&demo, s.demo, [t.start, t.end]);
                errors.push(err);
                if err > TOLERANCE_S {
                    report.push(format!(
                        "{} seed {seed} {}: found {:?} ({:.2}..{:.2} s), truth [{}, {}], off by {err:.2} s",
                        task.id(), s.step, s.demo, s.demo_t_s[0], s.demo_t_s[1], t.start, t.end
                    ));
                }
            }
        }
    }
    errors.sort_by(f64::total_cmp);
    let (median, worst) = (errors[errors.len() / 2], errors[errors.len() - 1]);
    eprintln!("{} segments: median boundary error {median:.3} s, worst {worst:.3} s", errors.len());
    assert!(
        report.is_empty(),
        "worst {worst:.2} s; {} misses:\n{}",
        report.len(),
        report.join("\n")
    );
}

/// The plan of `task_id` with the fridge block and the cabinet block of its expert plan
/// exchanged, executed, and its steps matched against a human-styled demo (seed 0): the
/// segments and the demo's annotated steps.
fn reordered(task_id: &str) -> (Vec<demo::Segment>, demo::Annotations) {
    let task = builtin_tasks().unwrap().into_iter().find(|t| t.id() == task_id).unwrap();
    let expert = &task.grading.spec.expert_plan;
    let fridge = expert.iter().position(|s| s == "(move_to fridge)").unwrap();
    let cabinet = expert.iter().position(|s| s == "(move_to cabinet)").unwrap();
    let (first, second) = (fridge.min(cabinet), fridge.max(cabinet));
    let mut plan: Vec<String> = expert[..first].to_vec();
    plan.extend_from_slice(&expert[second..]);
    plan.extend_from_slice(&expert[first..second]);
    let steps: Vec<sim::Step> =
        plan.iter().map(|s| sim::Step::parse_lowercase(s).unwrap()).collect();
    let graded = task.run(&steps).unwrap();
    assert!(graded.execution.failure.is_none() && graded.success.success);
    let execution = graded.execution;
    let rec = record(&task, 0, &Style::human()).unwrap();
    let d = draft(&task, &rec, 1.0);
    let frames = vec![Vec::new(); d.frame_samples.len()];
    let demo::DemoFile { demo, annotations } = d.finish(frames).unwrap();
    let segments = align(&demo, &task.scenario.scene, &execution, &Weights::default()).unwrap();
    (segments, annotations)
}

/// The matches that count (cost within [`demo::align::MAX_MATCH_COST`]) of the steps that
/// `which` selects, each checked to lie on a demonstrated step of the same name (not on a
/// different action, nor on the same action on another object).
fn counted_on_their_steps(
    segments: &[demo::Segment],
    annotations: &demo::Annotations,
    which: impl Fn(&str) -> bool,
) -> Vec<demo::Segment> {
    let counted: Vec<demo::Segment> = segments
        .iter()
        .filter(|s| s.cost_per_sample <= demo::align::MAX_MATCH_COST)
        .cloned()
        .collect();
    for s in counted.iter().filter(|s| which(&s.step)) {
        let on_same_step = annotations
            .steps
            .iter()
            .any(|t| t.step == s.step && s.demo[0] <= t.end + 30 && s.demo[1] + 30 >= t.start);
        assert!(on_same_step, "{} matched onto {:?}, which is another step", s.step, s.demo);
    }
    counted
}

/// A plan in another order than the demonstration (cooking prep I with the cabinet emptied
/// before the fridge): most steps still find their demonstrated motion, a step whose whole
/// motion matches nothing is found by its second half, and every match that counts lies
/// on a demonstrated step of the same name.
#[test]
fn a_reordered_plan_still_finds_its_steps() {
    let (segments, annotations) = reordered("cooking-prep-1");
    let counted = counted_on_their_steps(&segments, &annotations, |_| true);
    assert!(counted.len() >= 17, "{} of {} steps matched", counted.len(), segments.len());
    assert!(counted.iter().any(|s| s.tail_from.is_some()), "no step was found by its second half");
}

/// Cooking prep II in the other order: no step is matched onto the same action on another
/// object, though relative to where each started, placing one item on the counter looks
/// much like placing the next, and reaching for one jar on the shelf like reaching for its
/// neighbour.
#[test]
fn no_step_is_matched_onto_another_objects_motion() {
    let (segments, annotations) = reordered("cooking-prep-2");
    let counted = counted_on_their_steps(&segments, &annotations, |_| true);
    assert!(counted.len() >= 30, "{} of {} steps matched", counted.len(), segments.len());
}
