//! Demonstrations in a browser (wasm-bindgen-test, headless Chromium): a recorded demo
//! survives files and zip, keyframes are found, per-action DTW finds the steps, and garbage
//! is reported, not panicked on.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use demo::align::{align, boundary_error_s};
use demo::archive::{unzip, zip};
use demo::read_demo;
use demo::write::to_files;
use record::draft;
use record::{Style, record};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn a_recorded_demo_round_trips_and_aligns() {
    let task = grading::builtin_task("check-oil").unwrap();
    let rec = record(&task, 1, &Style::human()).unwrap();
    let d = draft(&task, &rec, 1.0);
    let png = render::Image::filled(512, 384, [40, 40, 40, 255]).to_png().unwrap();
    let frames = vec![png; d.frame_samples.len()];
    let file = d.finish(frames).unwrap();
    assert!(!file.demo.meta.keyframes.is_empty());
    let files = to_files(&file.demo, &file.annotations).unwrap();
    assert_eq!(read_demo(&unzip(&zip(&files).unwrap()).unwrap()).unwrap(), file);
    let demo = &file.demo;
    let execution = task.scenario.execute(&task.expert_steps().unwrap()).unwrap();
    let segments = align(demo, &task.scenario.scene, &execution, &dtw::Weights::default()).unwrap();
    for (s, t) in segments.iter().zip(&file.annotations.steps) {
        assert!(boundary_error_s(demo, s.demo, [t.start, t.end]) <= 1.5, "{s:?} vs {t:?}");
    }
}

#[wasm_bindgen_test]
fn garbage_is_an_error() {
    assert!(unzip(b"PK\x03\x04 not really a zip").is_err());
    let mut files = demo::Files::new();
    files.insert("demo.json".into(), b"{\"format\": 3".to_vec());
    let e = read_demo(&files).unwrap_err();
    assert!(e.defects[0].to_string().starts_with("demo.json"), "{e}");
}
