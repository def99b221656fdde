//! What a demo file says about a built-in scene: its articulations (doors) by name, and the
//! scene with its objects where the demo shows them.

use scene::{PlaceKind, SceneSpec};

/// The doors of a scene, by their container's name, in the world's door order.
pub fn door_names(scene: &SceneSpec) -> Vec<String> {
    scene
        .places
        .iter()
        .filter(|p| matches!(p.kind, PlaceKind::Container { door: Some(_), .. }))
        .map(|p| p.name.clone())
        .collect()
}

/// An object the demo shows within this distance of its place in the scene file is where
/// the file says (tracking noise), metres.
pub const PLACEMENT_TOLERANCE_M: f32 = 0.005;

/// ...and within this angle, radians.
pub const PLACEMENT_TOLERANCE_RAD: f32 = 0.05;

/// The demonstration's scene: `scene` with every object that the demo's first sample tracks
/// elsewhere than the scene file places it (beyond [`PLACEMENT_TOLERANCE_M`] or
/// [`PLACEMENT_TOLERANCE_RAD`]) where that sample shows it. A demo recorded with other
/// placements than the built-in scene's is executed and recognised in the scene it shows;
/// one recorded in the built-in scene keeps it exactly.
pub fn scene_as_demonstrated(scene: &SceneSpec, demo: &crate::Demo) -> SceneSpec {
    let mut scene = scene.clone();
    let Some(first) = demo.trajectory.first() else { return scene };
    for o in &mut scene.objects {
        let Some(p) = first.objects.get(&o.name) else { continue };
        if !p.xyz_m.iter().chain(&p.xyzw).all(|x| x.is_finite()) {
            continue;
        }
        let pose = p.to_pose();
        let filed = sim::geometry::ToPose::to_pose(&o.pose);
        let t = filed.translation.to_array();
        let d: [f32; 3] = std::array::from_fn(|k| pose.translation_m[k] - t[k]);
        let moved = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let q = filed.rotation;
        let r = pose.rotation_xyzw;
        let dot = (q.x * r[0] + q.y * r[1] + q.z * r[2] + q.w * r[3]).abs().min(1.0);
        let turned = 2.0 * libm::acosf(dot);
        if moved <= PLACEMENT_TOLERANCE_M && turned <= PLACEMENT_TOLERANCE_RAD {
            continue;
        }
        o.pose = scene::PoseSpec {
            xyz_m: pose.translation_m,
            rpy_rad: None,
            rotation_xyzw: Some(pose.rotation_xyzw),
        };
    }
    scene
}
