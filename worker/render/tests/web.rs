#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
#![cfg(target_arch = "wasm32")]
//! The renderer in a browser (WebGL2): offscreen against the golden image, and a canvas.

use render::{Image, Renderer};
use test_support::{ImageDiff, table_top_scene};
use wasm_bindgen::JsCast;
use wasm_bindgen_test::{console_log, wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

const GOLDEN_PNG: &[u8] = include_bytes!("golden/basic.png");

#[wasm_bindgen_test]
async fn offscreen_render_matches_the_golden_image() {
    let mut renderer = Renderer::new_headless_async().await.unwrap();
    let image = renderer.render_async(&table_top_scene(512, 384)).await.unwrap();
    let diff = diff(&image, &Image::from_png(GOLDEN_PNG).unwrap());
    console_log!("golden diff on {}: {diff:?}", renderer.adapter_summary());
    assert!(diff.is_within(2.0, 0.01), "{diff:?} on {}", renderer.adapter_summary());
}

#[wasm_bindgen_test]
async fn draws_into_a_canvas() {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement =
        document.create_element("canvas").unwrap().dyn_into().unwrap();
    document.body().unwrap().append_child(&canvas).unwrap();
    let mut renderer = Renderer::from_canvas(canvas.clone()).await.unwrap();
    renderer.draw_to_canvas(&table_top_scene(320, 240)).unwrap();
    assert_eq!((canvas.width(), canvas.height()), (320, 240));
    // Copy the WebGL canvas into a 2D canvas in the same task (before the browser may clear
    // the drawing buffer) and look at a pixel of the table and one of the background.
    let copy: web_sys::HtmlCanvasElement =
        document.create_element("canvas").unwrap().dyn_into().unwrap();
    copy.set_width(320);
    copy.set_height(240);
    let context: web_sys::CanvasRenderingContext2d =
        copy.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    context.draw_image_with_html_canvas_element(&canvas, 0.0, 0.0).unwrap();
    let pixels = context.get_image_data(0.0, 0.0, 320.0, 240.0).unwrap().data().0;
    let offscreen = renderer.render_async(&table_top_scene(320, 240)).await.unwrap();
    let on_canvas = Image { width: 320, height: 240, rgba: pixels };
    let diff = diff(&on_canvas, &offscreen);
    console_log!("canvas vs offscreen: {diff:?}");
    assert!(diff.is_within(2.0, 0.01), "the canvas differs from the offscreen image: {diff:?}");
    // The same renderer still renders offscreen.
    let image = renderer.render_async(&table_top_scene(64, 48)).await.unwrap();
    assert_eq!(image.rgba.len(), 64 * 48 * 4);
}

/// How much two images differ, at the usual per-pixel threshold.
fn diff(a: &Image, b: &Image) -> ImageDiff {
    ImageDiff::between(a, b, ImageDiff::DEFAULT_PIXEL_THRESHOLD)
}
