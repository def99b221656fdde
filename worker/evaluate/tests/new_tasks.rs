//! Demonstrations of tasks that are not among the paper's six (in the built-in scenes, with
//! their own descriptions, objects, expert plans and success criteria:
//! `tests/fixtures/new_tasks.json`): the built-in provider learns their PDDL from the
//! demonstration alone, and the plan it finds, executed in the simulator, meets the new
//! task's criteria (C), for two demo seeds each.

#![cfg(not(target_arch = "wasm32"))] // Native tests; the pipeline's wasm tests are in web.rs.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use common::new_tasks;
use evaluate::judge;
use pipeline::run::at_once;
use pipeline::{BuiltinProvider, Config, Input};

#[test]
fn the_builtin_provider_does_new_tasks_from_their_demonstrations() {
    let mut failures = Vec::new();
    let mut report = Vec::new();
    for task in new_tasks() {
        let id = task.id().to_string();
        // The expert plan does the new task (else the fixture is wrong, not the provider).
        let expert = task.run(&task.expert_steps().unwrap()).unwrap();
        assert!(
            expert.execution.failure.is_none() && expert.success.success,
            "{id}: {:?}",
            expert.execution.failure
        );
        for seed in 0..2 {
            let demo::DemoFile { demo, annotations } =
                record::record_without_images(&task, seed, &record::Style::human(), 5.0).unwrap();
            let input = Input::new(&demo, Some(&task.scenario));
            let provider = BuiltinProvider::oracle(annotations);
            let record = at_once(&input, &provider, &Config::default()).unwrap();
            let o = judge(&task, &record.result.plan, false);
            report.push(format!("{id} seed {seed}: {} steps, C {}", o.plan.len(), o.aligned));
            if !o.aligned {
                failures.push(format!(
                    "{id} seed {seed}: stopped {:?}, plan {:?}, failure {:?}, unmet {:?}",
                    record.result.stopped, o.plan, o.failure, o.unmet
                ));
            }
        }
    }
    eprintln!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
