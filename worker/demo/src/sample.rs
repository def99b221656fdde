//! Simulator samples as demo trajectory points: the one place that maps a `sim::Sample`
//! (end effector, gripper, objects in scene order, doors) onto a [`TrajectoryPoint`], for the
//! recorder (with its sensor noise) and for executions read like demos.

use scene::SceneSpec;
use sim::Sample;
use sim::sample::Pose7;

use crate::format::{PoseRecord, TrajectoryPoint};

/// The trajectory point of sample `s` at time `t_s`: the end effector's pose first, then each
/// object of `scene` (in scene order, zipped with the sample's objects), each pose made by
/// `pose`; the gripper opening and the door angles (`doors`, zipped with the sample's) widened
/// to f64; no frame.
pub fn trajectory_point(
    scene: &SceneSpec,
    doors: &[String],
    t_s: f64,
    s: &Sample,
    pose: &mut impl FnMut(&Pose7) -> PoseRecord,
) -> TrajectoryPoint {
    let ee = pose(&s.tcp);
    TrajectoryPoint {
        t_s,
        ee,
        gripper: f64::from(s.gripper),
        objects: scene
            .objects
            .iter()
            .zip(&s.objects)
            .map(|(o, p)| (o.name.clone(), pose(p)))
            .collect(),
        articulations: doors
            .iter()
            .zip(&s.doors)
            .map(|(d, a)| (d.clone(), f64::from(*a)))
            .collect(),
        frame: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_are_made_end_effector_first_then_in_scene_order() {
        let Ok(scene) = sim::scenario::builtin_scene("kitchen") else { panic!("no kitchen") };
        let Ok(world) = sim::World::new(&scene) else { panic!("no world") };
        let s = world.sample();
        let doors = crate::door_names(&scene);
        let mut order = Vec::new();
        let point = trajectory_point(&scene, &doors, 0.5, &s, &mut |p| {
            order.push(*p);
            PoseRecord::from_pose7(p)
        });
        let mut expected = vec![s.tcp];
        expected.extend(s.objects.iter().take(scene.objects.len()));
        assert_eq!(order, expected);
        assert_eq!(point.t_s, 0.5);
        assert_eq!(point.ee, PoseRecord::from_pose7(&s.tcp));
        assert_eq!(point.gripper, f64::from(s.gripper));
        assert_eq!(point.objects.len(), scene.objects.len());
        assert!(!doors.is_empty() && point.articulations.len() == doors.len());
        assert!(point.frame.is_none());
    }

    #[test]
    fn a_pose7_is_widened_exactly() {
        let p = [0.1f32, -0.2, 0.3, 0.5, 0.5, 0.5, 0.5000001];
        let r = PoseRecord::from_pose7(&p);
        assert_eq!(r.xyz_m, [f64::from(0.1f32), f64::from(-0.2f32), f64::from(0.3f32)]);
        assert_eq!(r.xyzw[3], f64::from(0.5000001f32));
    }
}
