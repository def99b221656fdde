//! Shared by the pipeline's integration tests: the five tasks that are not the paper's six.

#![allow(dead_code)] // Each test file uses a part.

/// The tasks of `fixtures/new_tasks.json`: built-in scenes, their own descriptions, objects,
/// expert plans and success criteria (no reference PDDL).
pub fn new_tasks() -> Vec<grading::Task> {
    let text = include_str!("../../../pipeline/tests/fixtures/new_tasks.json");
    // Each entry holds a scenario's and a grading's fields.
    let scenarios: Vec<sim::scenario::ScenarioSpec> = serde_json::from_str(text).unwrap();
    let gradings: Vec<grading::GradingSpec> = serde_json::from_str(text).unwrap();
    scenarios
        .into_iter()
        .zip(gradings)
        .map(|(s, g)| grading::Task::from_specs(s, g).unwrap())
        .collect()
}
