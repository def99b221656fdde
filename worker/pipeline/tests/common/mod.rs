//! Shared by the pipeline's integration tests: the five tasks that are not the paper's six.

#![allow(dead_code)] // Each test file uses a part.

/// The tasks of `fixtures/new_tasks.json`: built-in scenes, their own descriptions, objects,
/// expert plans and success criteria (no reference PDDL).
pub fn new_tasks() -> Vec<sim::Task> {
    let text = include_str!("../fixtures/new_tasks.json");
    let specs: Vec<sim::task::TaskSpec> = serde_json::from_str(text).unwrap();
    specs
        .into_iter()
        .map(|spec| {
            let scene = sim::task::builtin_scene(&spec.scene).unwrap();
            sim::Task { spec, scene, reference_domain: "", reference_problem: "" }
        })
        .collect()
}
