//! The simulator and the grading in a browser (wasm-bindgen-test, headless Chromium): every
//! task's (the paper's six and the five extra) expert execution meets its criteria and has the same digest as natively
//! (`golden/digests.txt`, shared with the native test), so trajectories are bit-identical
//! across targets.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use grading::{builtin_tasks, extra_tasks};
use sim::digest;
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

const GOLDEN: &str = include_str!("golden/digests.txt");

#[wasm_bindgen_test]
fn executions_match_the_native_golden_digests() {
    let mut got = String::new();
    for task in builtin_tasks().unwrap().into_iter().chain(extra_tasks().unwrap()) {
        let graded = task.run(&task.expert_steps().unwrap()).unwrap();
        assert!(graded.success.success, "{}", task.id());
        got.push_str(&format!("{} {:016x}\n", task.id(), digest(&graded.execution.samples)));
    }
    assert_eq!(got, GOLDEN);
}

#[wasm_bindgen_test]
fn an_impossible_step_fails_in_words() {
    let scenario = sim::builtin_scenario("check-oil").unwrap();
    let ex = scenario.execute(&[sim::Step::new("grasp", &["dipstick"])]).unwrap();
    let f = ex.failure.unwrap();
    assert_eq!(
        f.to_string(),
        "step 1, `(grasp dipstick)`, cannot be executed: the gripper is not at `dipstick`: move to it first"
    );
}
