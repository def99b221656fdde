//! Recognition finds the demonstrated steps without the annotations: on a human-styled demo
//! of every built-in task, the recognised steps are the annotated ones.

#![cfg(not(target_arch = "wasm32"))] // Native tests; see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use grading::builtin_tasks;
use record::Style;

#[test]
fn every_tasks_steps_are_recognised() {
    for task in builtin_tasks().unwrap() {
        let file = record::record_without_images(&task, 1, &Style::human(), 1.0).unwrap();
        let scene = induce::scene_of(&file.demo).unwrap();
        let found = induce::recognize(&file.demo, &scene).unwrap();
        let truth: Vec<String> = file.annotations.steps.iter().map(|s| s.step.clone()).collect();
        assert_eq!(found.plan(), truth, "{}: {:?}", task.id(), found);
        assert!(found.notes.is_empty(), "{:?}", found.notes);
    }
}

#[test]
fn steps_are_recognised_in_a_scene_with_other_placements() {
    for (id, seed) in [("cooking-prep-1", 3), ("oil-change", 7)] {
        let task = grading::builtin_task(id).unwrap();
        let moved = grading::Task {
            scenario: task.scenario.perturbed(seed),
            grading: task.grading.clone(),
        };
        let file = record::record_without_images(&moved, seed, &Style::human(), 1.0).unwrap();
        // The demo shows other placements than the built-in scene's...
        let first = &file.demo.trajectory[0];
        let shifted = task.scenario.scene.objects.iter().filter(|o| {
            first.objects.get(&o.name).is_some_and(|p| {
                let d = (p.xyz_m[0] - f64::from(o.pose.xyz_m[0]))
                    .hypot(p.xyz_m[1] - f64::from(o.pose.xyz_m[1]));
                d > 0.005
            })
        });
        assert!(shifted.count() >= 2, "{id}: the perturbation moved too little");
        // ...and recognition, given only the built-in scene, still finds every step.
        let found = induce::recognize(&file.demo, &task.scenario.scene).unwrap();
        let truth: Vec<String> = file.annotations.steps.iter().map(|s| s.step.clone()).collect();
        assert_eq!(found.plan(), truth, "{id}: {:?}", found.notes);
    }
}

#[test]
fn a_demo_of_nothing_recognisable_says_so() {
    let task = grading::builtin_task("check-oil").unwrap();
    let mut file = record::record_without_images(&task, 0, &Style::human(), 1.0).unwrap();
    // The tool moves in a circle far from everything: no step of the task looks like it.
    for (k, p) in file.demo.trajectory.iter_mut().enumerate() {
        let a = k as f64 / 30.0;
        p.ee.xyz_m = [2.0 + 0.3 * a.cos(), 2.0 + 0.3 * a.sin(), 1.5];
    }
    let found = induce::recognize(&file.demo, &task.scenario.scene).unwrap();
    assert!(found.steps.is_empty(), "{:?}", found.steps);
    assert!(
        found.notes[0].contains("no step the robot can carry out resembles"),
        "{:?}",
        found.notes
    );
    file.demo.meta.task.actions = vec!["fly".into()];
    let e = induce::recognize(&file.demo, &task.scenario.scene).unwrap_err();
    assert!(e.to_string().contains("none of the task's actions (fly)"), "{e}");
}
