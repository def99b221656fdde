#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
#![cfg(not(target_arch = "wasm32"))]
//! Native GPU tests: the golden image, orientation, blending, resizing and errors.

use std::path::PathBuf;

use render::{Image, RenderError, Renderer};
use scene::{Camera, Pose, Primitive, Scene, Shape};
use test_support::{ImageDiff, table_top_scene};

/// The renderer every test uses; no adapter is a failure with instructions, never a skip.
fn renderer() -> Renderer {
    match Renderer::new_headless() {
        Ok(renderer) => renderer,
        Err(error) => panic!(
            "no GPU adapter for the render tests ({error}); install Mesa's software Vulkan \
             driver (`apt-get install -y mesa-vulkan-drivers libvulkan1`) or run with \
             WGPU_BACKEND=gl and llvmpipe (`libegl1 libgl1-mesa-dri`)"
        ),
    }
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(name)
}

#[test]
fn table_top_matches_the_golden_image() {
    let mut renderer = renderer();
    let image = renderer.render(&table_top_scene(512, 384)).unwrap();
    assert_eq!((image.width, image.height), (512, 384));
    let path = golden_path("basic.png");
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, image.to_png().unwrap()).unwrap();
        return;
    }
    let golden = Image::from_png(&std::fs::read(&path).unwrap()).unwrap();
    let diff = diff(&image, &golden);
    eprintln!("golden diff on {}: {diff:?}", renderer.adapter_summary());
    if !diff.is_within(2.0, 0.01) {
        let actual = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("basic.actual.png");
        std::fs::write(&actual, image.to_png().unwrap()).unwrap();
        panic!(
            "the render differs from {} ({diff:?}) on {}; the render is at {} \
             (UPDATE_GOLDEN=1 rewrites the golden)",
            path.display(),
            renderer.adapter_summary(),
            actual.display()
        );
    }
}

/// A camera looking along +x at the origin with z up, so +y is to the left.
fn camera(width_px: u32, height_px: u32) -> Camera {
    Camera::look_at([-3.0, 0.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0], 0.6, width_px, height_px)
}

fn sphere_at(translation_m: [f32; 3], rgb: [f32; 3]) -> Primitive {
    Primitive::new(Shape::Sphere { radius_m: 0.15 }, Pose::from_translation(translation_m), rgb)
}

fn is_reddish(p: [u8; 4]) -> bool {
    p[0] > 100 && p[1] < 60 && p[2] < 60
}

#[test]
fn images_are_upright_and_not_mirrored() {
    let mut scene = Scene::new(camera(128, 96));
    scene.objects.push(sphere_at([0.0, 0.0, 0.4], [1.0, 0.0, 0.0])); // Above the centre.
    scene.objects.push(sphere_at([0.0, -0.5, 0.0], [0.0, 0.0, 1.0])); // Right (-y is right).
    let image = renderer().render(&scene).unwrap();
    let up = scene.camera.project_to_pixel([0.0, 0.0, 0.4]).unwrap();
    let right = scene.camera.project_to_pixel([0.0, -0.5, 0.0]).unwrap();
    assert!(up[1] < 40.0 && right[0] > 80.0, "{up:?} {right:?}");
    let red = image.pixel(up[0] as u32, up[1] as u32).unwrap();
    let blue = image.pixel(right[0] as u32, right[1] as u32).unwrap();
    assert!(is_reddish(red), "expected red above the centre, got {red:?}");
    assert!(blue[2] > 100 && blue[0] < 60, "expected blue right of the centre, got {blue:?}");
    let mirrored = image.pixel(up[0] as u32, 95 - up[1] as u32).unwrap();
    assert!(!is_reddish(mirrored), "the image is upside down");
}

#[test]
fn nearer_objects_hide_farther_ones_whatever_the_order() {
    let near = sphere_at([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    let far = Primitive::new(
        Shape::Box { half_extents_m: [0.1, 0.5, 0.5] },
        Pose::from_translation([0.5, 0.0, 0.0]),
        [0.0, 1.0, 0.0],
    );
    let mut renderer = renderer();
    for objects in [vec![near.clone(), far.clone()], vec![far, near]] {
        let mut scene = Scene::new(camera(64, 48));
        scene.objects = objects;
        let centre = renderer.render(&scene).unwrap().pixel(32, 24).unwrap();
        assert!(is_reddish(centre), "the near red sphere must cover the centre: {centre:?}");
    }
}

#[test]
fn an_empty_scene_is_the_background_and_opaque() {
    let mut scene = Scene::new(camera(40, 30));
    scene.background_rgb = [1.0, 0.5, 0.0];
    let image = renderer().render(&scene).unwrap();
    // sRGB 0.5 is byte 127 or 128 depending on rounding.
    for p in image.rgba.chunks_exact(4) {
        assert!(p[0] == 255 && (127..=128).contains(&p[1]) && p[2] == 0 && p[3] == 255, "{p:?}");
    }
}

#[test]
fn translucent_objects_blend_over_what_is_behind() {
    let mut scene = Scene::new(camera(64, 48));
    scene.background_rgb = [0.0, 0.0, 0.0];
    scene.lights.ambient_rgb = [1.0; 3];
    scene.lights.key_rgb = [0.0; 3];
    let mut glass = sphere_at([0.0; 3], [1.0, 1.0, 1.0]);
    glass.color_rgba[3] = 0.5;
    scene.objects.push(glass);
    let centre = renderer().render(&scene).unwrap().pixel(32, 24).unwrap();
    // Half of linear white over black is linear 0.5, sRGB byte 188.
    assert!((185..=191).contains(&centre[0]) && centre[3] == 255, "{centre:?}");
}

#[test]
fn one_renderer_draws_several_sizes() {
    let mut renderer = renderer();
    for (w, h) in [(512, 384), (100, 75), (513, 385), (1, 1)] {
        let image = renderer.render(&table_top_scene(w, h)).unwrap();
        assert_eq!((image.width, image.height, image.rgba.len()), (w, h, (w * h * 4) as usize));
    }
}

#[test]
fn bad_scenes_are_errors_not_panics() {
    let mut renderer = renderer();
    let mut scene = table_top_scene(512, 384);
    scene.camera.width_px = 0;
    assert!(matches!(renderer.render(&scene), Err(RenderError::InvalidScene { .. })));
    let mut scene = table_top_scene(100_000, 10);
    scene.camera.fov_y_rad = 0.5;
    assert!(matches!(renderer.render(&scene), Err(RenderError::InvalidScene { .. })));
    let mut scene = table_top_scene(64, 48);
    scene.objects[1].shape = Shape::Sphere { radius_m: f32::NAN };
    assert!(matches!(renderer.render(&scene), Err(RenderError::InvalidScene { .. })));
    // The renderer still works afterwards.
    assert!(renderer.render(&table_top_scene(64, 48)).is_ok());
}

#[test]
fn rendering_is_deterministic_on_one_adapter() {
    let mut renderer = renderer();
    let scene = table_top_scene(256, 192);
    let first = renderer.render(&scene).unwrap();
    let second = renderer.render(&scene).unwrap();
    assert_eq!(diff(&first, &second).max_abs, 0);
}

/// How much two images differ, at the usual per-pixel threshold.
fn diff(a: &Image, b: &Image) -> ImageDiff {
    ImageDiff::between(a, b, ImageDiff::DEFAULT_PIXEL_THRESHOLD)
}
