//! What a camera sees: a recorded state as a renderer scene (fixtures, objects, doors at
//! their hinge angle, the gripper with its fingers apart as far as it is open, the engine's
//! oil gauge and oil while it flows), as a `scene::Scene`. Pure data; the `render` crate
//! draws it.

use rapier3d::math::{Pose, Rotation, Vector};
use scene::{Camera, Part, PlaceKind, Primitive, Scene, SceneSpec, Shape};

use crate::geometry::{ToPose, vec3};
use crate::sample::{Sample, from_pose7};
use crate::world::Flow;

const GRIPPER_RGB: [f32; 3] = [0.22, 0.22, 0.25];
const FINGER_RGB: [f32; 3] = [0.55, 0.57, 0.60];
const OIL_RGB: [f32; 3] = [0.85, 0.55, 0.05];
const GAUGE_RGB: [f32; 3] = [0.93, 0.93, 0.90];

fn to_scene(pose: &Pose) -> scene::Pose {
    let q = pose.rotation;
    scene::Pose { translation_m: pose.translation.to_array(), rotation_xyzw: [q.x, q.y, q.z, q.w] }
}

fn push_parts(out: &mut Vec<Primitive>, body: &Pose, parts: &[Part], label: &str) {
    for part in parts {
        let world_from_shape = *body * part.pose.to_pose();
        out.push(Primitive {
            shape: part.shape,
            world_from_shape: to_scene(&world_from_shape),
            color_rgba: part.color,
            label: Some(label.to_string()),
        });
    }
}

fn solid(shape: Shape, pose: Pose, rgb: [f32; 3], label: &str) -> Primitive {
    Primitive::new(shape, to_scene(&pose), rgb).with_label(label)
}

/// The scene in state `sample`, seen from `camera` (for the scene file's own camera,
/// `scene.camera.to_camera()`).
pub fn frame(scene: &SceneSpec, sample: &Sample, camera: Camera) -> Scene {
    let mut objects = Vec::new();
    for f in &scene.fixtures {
        push_parts(&mut objects, &f.pose.to_pose(), &f.parts, &f.name);
    }
    for (o, pose) in scene.objects.iter().zip(&sample.objects) {
        push_parts(&mut objects, &from_pose7(pose), &o.parts, &o.name);
    }
    let mut d = 0;
    for place in &scene.places {
        if let PlaceKind::Container { door: Some(door), .. } = &place.kind {
            let angle = sample.doors.get(d).copied().unwrap_or(0.0);
            let axis = vec3(door.axis).normalize_or_zero();
            let pose = Pose::from_parts(vec3(door.hinge_m), Rotation::from_axis_angle(axis, angle));
            push_parts(&mut objects, &pose, &door.parts, &format!("{} door", place.name));
            d += 1;
        }
    }
    push_gripper(&mut objects, &from_pose7(&sample.tcp), sample.gripper);
    push_oil(&mut objects, scene, sample);
    let mut out = Scene::new(camera);
    out.objects = objects;
    out
}

/// A parallel-jaw gripper: wrist, palm and two fingers, the tool point between the
/// fingertips and the approach direction along the tool's z axis.
fn push_gripper(out: &mut Vec<Primitive>, tcp: &Pose, opening: f32) {
    let at = |x: f32, z: f32| *tcp * Pose::from_translation(Vector::new(x, 0.0, z));
    out.push(solid(
        Shape::Cylinder { radius_m: 0.02, half_height_m: 0.05 },
        at(0.0, -0.135),
        GRIPPER_RGB,
        "gripper",
    ));
    out.push(solid(
        Shape::Box { half_extents_m: [0.05, 0.015, 0.012] },
        at(0.0, -0.075),
        GRIPPER_RGB,
        "gripper",
    ));
    let half_gap = 0.008 + 0.034 * opening.clamp(0.0, 1.0);
    for side in [-1.0, 1.0] {
        let finger = at(side * (half_gap + 0.005), -0.03);
        out.push(solid(
            Shape::Box { half_extents_m: [0.005, 0.012, 0.033] },
            finger,
            FINGER_RGB,
            "gripper",
        ));
    }
}

/// The engine's oil gauge (a white scale with an amber column as high as the oil level,
/// full at the top mark) and a stream of oil while it flows.
fn push_oil(out: &mut Vec<Primitive>, scene: &SceneSpec, sample: &Sample) {
    let Some(oil) = scene.oil else { return };
    if let Some(g) = oil.gauge {
        const HALF_M: f32 = 0.08;
        let base = vec3(g.center_m) - Vector::Z * HALF_M;
        let normal = vec3(g.facing).normalize_or_zero();
        let face = Rotation::from_rotation_arc(Vector::X, normal);
        out.push(solid(
            Shape::Box { half_extents_m: [0.003, 0.02, HALF_M] },
            Pose::from_parts(vec3(g.center_m), face),
            GAUGE_RGB,
            "oil gauge",
        ));
        let level = (sample.engine_oil_l / oil.full_l).clamp(0.0, 1.0);
        let column = 2.0 * HALF_M * 0.9 * level;
        if column > 0.0 {
            let centre = base + Vector::Z * (column / 2.0) + normal * 0.004;
            out.push(solid(
                Shape::Box { half_extents_m: [0.003, 0.012, column / 2.0] },
                Pose::from_parts(centre, face),
                OIL_RGB,
                "oil gauge",
            ));
        }
        let mark = base + Vector::Z * (2.0 * HALF_M * 0.9) + normal * 0.005;
        out.push(solid(
            Shape::Box { half_extents_m: [0.003, 0.022, 0.002] },
            Pose::from_parts(mark, face),
            [0.1, 0.1, 0.1],
            "oil gauge",
        ));
    }
    if sample.flow != Flow::None {
        for (i, (o, pose)) in scene.objects.iter().zip(&sample.objects).enumerate() {
            let Some(spout) = o.spout else { continue };
            if sample.container_oil_l.get(i).is_none_or(|l| *l <= 0.0) {
                continue;
            }
            let tip = from_pose7(pose) * vec3(spout.xyz_m);
            let length = if sample.flow == Flow::IntoEngine { 0.1 } else { 0.3 };
            let centre = tip - Vector::Z * (length / 2.0);
            out.push(solid(
                Shape::Cylinder { radius_m: 0.004, half_height_m: length / 2.0 },
                Pose::from_translation(centre),
                OIL_RGB,
                "oil",
            ));
        }
    }
}
