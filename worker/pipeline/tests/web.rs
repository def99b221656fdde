//! The pipeline in a browser (wasm-bindgen-test, headless Chromium): an offline run with the
//! built-in provider produces the same record as natively would, and replays byte for byte.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use pipeline::run::at_once;
use pipeline::{BuiltinProvider, Config, Input, ReplayProvider};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn an_offline_run_finds_the_task_and_replays() {
    let task = grading::builtin_task("oil-cap").unwrap();
    let demo::DemoFile { demo, annotations } =
        record::record_without_images(&task, 0, &record::Style::human(), 1.0).unwrap();
    let input = Input::new(&demo, Some(&task.scenario));
    let record =
        at_once(&input, &BuiltinProvider::oracle(annotations), &Config::default()).unwrap();
    assert!(record.result.stopped.is_none(), "{:?}", record.result);
    let steps: Vec<sim::Step> =
        record.result.plan.iter().map(|s| sim::Step::parse_lowercase(s).unwrap()).collect();
    assert!(task.run(&steps).unwrap().success.success);
    let again = at_once(&input, &ReplayProvider::new(&record), &Config::default()).unwrap();
    assert_eq!(again.to_json(), record.to_json());
}
