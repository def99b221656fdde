//! The built-in scene files read, validate and round-trip through JSON.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use scene::{Camera, Primitive, Scene, SceneSpec, Shape};

const SCENES: &[(&str, &str)] = &[
    ("engine", include_str!("../../../assets/scenes/engine.json")),
    ("kitchen", include_str!("../../../assets/scenes/kitchen.json")),
];

#[test]
fn the_built_in_scene_files_read_and_round_trip() {
    for (name, text) in SCENES {
        let spec = SceneSpec::from_json(name, text).unwrap();
        assert_eq!(&spec.name, name);
        let parts = spec
            .fixtures
            .iter()
            .flat_map(|f| &f.parts)
            .chain(spec.objects.iter().flat_map(|o| &o.parts));
        for part in parts {
            part.shape.validate().unwrap();
        }
        let json = serde_json::to_string(&spec).unwrap();
        assert!(json.contains(r#""shape":{"kind":"#), "{name}");
        assert_eq!(SceneSpec::from_json(name, &json).unwrap(), spec);
    }
}

#[test]
fn a_scene_files_parts_draw_without_physics() {
    let spec = SceneSpec::from_json("engine", SCENES[0].1).unwrap();
    let camera: Camera = spec.camera.to_camera();
    camera.validate().unwrap();
    let mut picture = Scene::new(camera);
    for fixture in &spec.fixtures {
        for part in &fixture.parts {
            // Unrotated parts only: turning rpy into a quaternion is the simulator's.
            if part.pose.rpy_rad.is_none() && part.pose.rotation_xyzw.is_none() {
                let [x, y, z] = part.pose.xyz_m;
                let [fx, fy, fz] = fixture.pose.xyz_m;
                let pose = scene::Pose::from_translation([x + fx, y + fy, z + fz]);
                let [r, g, b, _] = part.color;
                picture.objects.push(Primitive::new(part.shape, pose, [r, g, b]));
            }
        }
    }
    assert!(picture.objects.iter().any(|p| matches!(p.shape, Shape::Box { .. })));
    let engine = spec.fixtures.iter().find(|f| f.name == "engine").unwrap();
    let pixel = picture.camera.project_to_pixel(engine.pose.xyz_m).unwrap();
    let (w, h) = (spec.camera.width_px as f32, spec.camera.height_px as f32);
    assert!((0.0..w).contains(&pixel[0]) && (0.0..h).contains(&pixel[1]), "{pixel:?}");
}

#[test]
fn the_old_externally_tagged_shapes_are_rejected_in_words() {
    let old = SCENES[0].1.replacen(
        r#"{ "kind": "box", "half_extents_m": [2.0, 2.0, 0.05] }"#,
        r#"{ "box": { "half_extents_m": [2.0, 2.0, 0.05] } }"#,
        1,
    );
    assert_ne!(old, SCENES[0].1);
    let e = SceneSpec::from_json("engine", &old).unwrap_err().to_string();
    assert!(e.starts_with("scene `engine` is not valid JSON for a scene: "), "{e}");
}
