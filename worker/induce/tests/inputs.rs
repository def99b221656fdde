//! Inputs the inducer must handle without panicking: a demo without annotations (a clear
//! error), tiny and damaged trajectories, bad annotations, no scene; and the states it
//! reports on a recorded demonstration (the vocabulary's meaning, checked on real data).

#![cfg(not(target_arch = "wasm32"))] // Native tests; see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use demo::format::StepSpan;
use demo::{Annotations, DemoFile};
use induce::{InduceError, induce, scene_of, states};
use record::draft;
use record::{Style, record};

fn demo_of(id: &str, seed: u64) -> DemoFile {
    let task = grading::builtin_task(id).unwrap();
    let rec = record(&task, seed, &Style::human()).unwrap();
    let d = draft(&task, &rec, 1.0);
    let frames = vec![Vec::new(); d.frame_samples.len()];
    d.finish(frames).unwrap()
}

fn checks_clean(domain: &str, problem: &str) {
    let a = pddl::analyze(pddl::Input { domain, problem: Some(problem), plan: None });
    let errors: Vec<_> = a.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}\n{domain}\n{problem}");
}

#[test]
fn a_demo_without_annotations_asks_for_them_or_a_vlm() {
    let demo = demo_of("check-oil", 0).demo;
    let e = induce(&demo, &Annotations::default(), scene_of(&demo).as_ref()).unwrap_err();
    assert_eq!(e, InduceError::NoAnnotations);
    let text = e.to_string();
    assert!(text.contains("annotations") && text.contains("VLM"), "{text}");
    // The states do not need annotations.
    let all = states(&demo, &Annotations::default(), scene_of(&demo).as_ref()).unwrap();
    assert_eq!(all.len(), demo.trajectory.len());
}

#[test]
fn bad_annotations_are_errors_that_name_the_step() {
    let demo = demo_of("check-oil", 0).demo;
    let len = demo.trajectory.len();
    let with = |steps: Vec<StepSpan>| {
        induce(&demo, &Annotations { steps }, scene_of(&demo).as_ref()).unwrap_err()
    };
    let span = |step: &str, start: usize, end: usize| StepSpan { step: step.into(), start, end };
    assert!(matches!(
        with(vec![span("grasp dipstick", 0, 1)]),
        InduceError::BadStep { step: 1, .. }
    ));
    assert!(matches!(
        with(vec![span("(grasp dipstick)", 0, len)]),
        InduceError::BadRange { step: 1, .. }
    ));
    assert!(matches!(
        with(vec![span("(grasp dipstick)", 5, 2)]),
        InduceError::BadRange { step: 1, .. }
    ));
    assert!(matches!(
        with(vec![span("(grasp dipstick)", 0, 1), span("(grasp dipstick dipstick_tube)", 1, 2)]),
        InduceError::InconsistentArity { step: 2, .. }
    ));
    assert!(matches!(
        with(vec![span("(grasp dip$tick)", 0, 1)]),
        InduceError::BadName { step: 1, .. }
    ));
    let mut empty = demo_of("check-oil", 0);
    empty.demo.trajectory.clear();
    let (demo, annotations) = (&empty.demo, &empty.annotations);
    assert_eq!(induce(demo, annotations, None).unwrap_err(), InduceError::EmptyTrajectory);
    assert_eq!(states(demo, annotations, None).unwrap_err(), InduceError::EmptyTrajectory);
}

#[test]
fn tiny_and_damaged_trajectories_do_not_panic() {
    let demo = demo_of("check-oil", 1);
    let scene = scene_of(&demo.demo);
    // Two samples, every step squeezed into them.
    let mut tiny = demo.clone();
    tiny.demo.trajectory.truncate(2);
    for s in &mut tiny.annotations.steps {
        s.start = 0;
        s.end = 1;
    }
    let induced = induce(&tiny.demo, &tiny.annotations, scene.as_ref()).unwrap();
    checks_clean(&induced.domain, &induced.problem);
    // One sample.
    tiny.demo.trajectory.truncate(1);
    for s in &mut tiny.annotations.steps {
        s.end = 0;
    }
    let induced = induce(&tiny.demo, &tiny.annotations, scene.as_ref()).unwrap();
    checks_clean(&induced.domain, &induced.problem);
    // Non-finite numbers, missing objects and articulations, an unnamed gripper argument.
    let mut broken = demo.clone();
    for (k, p) in broken.demo.trajectory.iter_mut().enumerate() {
        match k % 4 {
            0 => p.ee.xyz_m = [f64::NAN, 0.0, f64::INFINITY],
            1 => p.objects.clear(),
            2 => p.gripper = f64::NAN,
            _ => p.ee.xyzw = [0.0; 4],
        }
    }
    broken.annotations.steps.push(StepSpan { step: "(wave gripper)".into(), start: 3, end: 9 });
    let induced = induce(&broken.demo, &broken.annotations, scene.as_ref()).unwrap();
    checks_clean(&induced.domain, &induced.problem);
    let all = states(&broken.demo, &broken.annotations, scene.as_ref()).unwrap();
    assert_eq!(all.len(), broken.demo.trajectory.len());
}

#[test]
fn without_a_scene_the_pddl_is_still_well_formed() {
    for id in ["check-oil", "cooking-prep-1"] {
        let demo = demo_of(id, 0);
        let induced = induce(&demo.demo, &demo.annotations, None).unwrap();
        checks_clean(&induced.domain, &induced.problem);
        assert!(induced.notes.iter().any(|n| n.contains("no scene")));
    }
}

/// The atoms at the last sample of the annotated step `n` (from 1).
fn after_step(demo: &DemoFile, all: &[induce::State], n: usize) -> Vec<String> {
    let end = demo.annotations.steps[n - 1].end;
    all[end].atoms.iter().map(|a| a.to_string()).collect()
}

#[test]
fn the_states_of_a_recorded_demo_mean_what_they_say() {
    let demo = demo_of("check-oil", 2);
    let all = states(&demo.demo, &demo.annotations, scene_of(&demo.demo).as_ref()).unwrap();
    let first: Vec<String> = all[0].atoms.iter().map(|a| a.to_string()).collect();
    assert_eq!(first, ["(hand_empty)", "(in_tube dipstick dipstick_tube)"]);
    // (move_to dipstick) (grasp dipstick) (pull_out dipstick) (inspect dipstick) (insert ...)
    assert_eq!(
        after_step(&demo, &all, 1),
        ["(hand_empty)", "(at dipstick)", "(in_tube dipstick dipstick_tube)"]
    );
    assert_eq!(
        after_step(&demo, &all, 2),
        ["(holding dipstick)", "(at dipstick)", "(in_tube dipstick dipstick_tube)"]
    );
    assert_eq!(after_step(&demo, &all, 3), ["(holding dipstick)", "(at dipstick)"]);
    assert_eq!(
        after_step(&demo, &all, 4),
        ["(holding dipstick)", "(at dipstick)", "(inspecting dipstick)"]
    );
    assert!(all.last().unwrap().holds("(in_tube dipstick dipstick_tube)"));

    let demo = demo_of("cooking-prep-1", 0);
    let all = states(&demo.demo, &demo.annotations, scene_of(&demo.demo).as_ref()).unwrap();
    assert!(all[0].holds("inside milk fridge") && !all[0].holds("open fridge"));
    // Step 5 opens the fridge; step 7 grasps the eggs; step 8 puts them on the counter.
    assert!(after_step(&demo, &all, 5).contains(&"(open fridge)".to_string()));
    assert!(after_step(&demo, &all, 4).contains(&"(at fridge)".to_string()));
    let grasped = after_step(&demo, &all, 7);
    assert!(grasped.contains(&"(holding eggs)".to_string()), "{grasped:?}");
    assert!(!grasped.contains(&"(inside eggs fridge)".to_string()));
    assert!(after_step(&demo, &all, 8).contains(&"(on eggs counter)".to_string()));
    let last = all.last().unwrap();
    for item in ["milk", "eggs", "flour", "sugar", "bread"] {
        assert!(last.holds(&format!("on {item} counter")), "{item}: {:?}", last.atoms);
    }
    assert!(!last.holds("open fridge") && !last.holds("open cabinet") && last.holds("hand_empty"));
}

#[test]
fn induction_is_deterministic_and_explains_itself() {
    let f = demo_of("oil-cap", 0);
    let a = induce(&f.demo, &f.annotations, scene_of(&f.demo).as_ref()).unwrap();
    let b = induce(&f.demo, &f.annotations, scene_of(&f.demo).as_ref()).unwrap();
    assert_eq!(a, b);
    // Unscrewing and screwing back leaves no trace but the memory of the cap on the table.
    assert!(a.goal.contains(&"(fastened cap oil_port)".to_string()), "{:?}", a.goal);
    assert!(a.goal.contains(&"(done_place cap side_table)".to_string()), "{:?}", a.goal);
    let place = a.actions.iter().find(|x| x.name == "place").unwrap();
    assert_eq!(place.segments.len(), 1);
    assert!(place.effects.contains(&"(on ?t ?s)".to_string()), "{:?}", place.effects);
    let grasp = a.actions.iter().find(|x| x.name == "grasp").unwrap();
    assert_eq!(grasp.segments.iter().map(|s| s.step).collect::<Vec<_>>(), [2, 5]);
    assert!(grasp.preconditions.contains(&"(at ?t)".to_string()), "{:?}", grasp.preconditions);
    assert!(a.memory.iter().any(|m| m.atom == "(done_place cap side_table)" && m.in_goal));
    assert!(a.unlearned_actions.contains(&"pour".to_string()));
}
