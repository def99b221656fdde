//! The scene vocabulary in a browser (wasm-bindgen-test, headless Chromium): a built-in scene
//! file reads and its camera projects, with no physics or GPU linked.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use scene::SceneSpec;
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn a_scene_file_reads_and_its_camera_projects() {
    let text = include_str!("../../../assets/scenes/kitchen.json");
    let spec = SceneSpec::from_json("kitchen", text).unwrap();
    assert!(!spec.objects.is_empty());
    let camera = spec.camera.to_camera();
    let pixel = camera.project_to_pixel(spec.camera.target_m).unwrap();
    let centre = [(camera.width_px as f32 - 1.0) / 2.0, (camera.height_px as f32 - 1.0) / 2.0];
    assert!((pixel[0] - centre[0]).abs() < 1e-2 && (pixel[1] - centre[1]).abs() < 1e-2);
}
