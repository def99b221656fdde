//! A fixed table-top scene: the golden-image test, the demo example and smoke tests draw it.

use std::f32::consts::FRAC_PI_2;

use scene::{Camera, Pose, Primitive, Scene, Shape};

/// A grey table with a red cylinder standing on it, a blue sphere and a green capsule
/// lying down, seen from the front right and above (z up), at the given size.
#[must_use]
pub fn table_top_scene(width_px: u32, height_px: u32) -> Scene {
    let table_top_z_m = 0.40;
    let camera = Camera::look_at(
        [1.25, -1.05, 1.15],
        [0.0, 0.0, table_top_z_m + 0.02],
        [0.0, 0.0, 1.0],
        40.0_f32.to_radians(),
        width_px,
        height_px,
    );
    let mut scene = Scene::new(camera);
    scene.objects = vec![
        Primitive::new(
            Shape::Box { half_extents_m: [0.60, 0.40, 0.02] },
            Pose::from_translation([0.0, 0.0, table_top_z_m - 0.02]),
            [0.55, 0.55, 0.55],
        )
        .with_label("table"),
        Primitive::new(
            Shape::Cylinder { radius_m: 0.05, half_height_m: 0.10 },
            Pose::from_translation([-0.25, 0.10, table_top_z_m + 0.10]),
            [0.85, 0.12, 0.10],
        )
        .with_label("red_cylinder"),
        Primitive::new(
            Shape::Sphere { radius_m: 0.07 },
            Pose::from_translation([0.05, -0.12, table_top_z_m + 0.07]),
            [0.12, 0.25, 0.85],
        )
        .with_label("blue_sphere"),
        Primitive::new(
            Shape::Capsule { radius_m: 0.04, half_height_m: 0.10 },
            // The capsule's axis (local z) turned onto the world's y axis: lying down.
            Pose::from_axis_angle([0.32, 0.12, table_top_z_m + 0.04], [1.0, 0.0, 0.0], FRAC_PI_2),
            [0.15, 0.65, 0.20],
        )
        .with_label("green_capsule"),
    ];
    scene
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_object_is_in_view() {
        let scene = table_top_scene(512, 384);
        for object in &scene.objects {
            let [u, v] =
                scene.camera.project_to_pixel(object.world_from_shape.translation_m).unwrap();
            assert!((0.0..512.0).contains(&u) && (0.0..384.0).contains(&v), "{:?}", object.label);
        }
    }

    #[test]
    fn the_scene_round_trips_through_json() {
        let scene = table_top_scene(512, 384);
        let json = serde_json::to_string(&scene).unwrap();
        let back: Scene = serde_json::from_str(&json).unwrap();
        assert_eq!(back, scene);
    }
}
