//! End-effector samples and their change of frame (the relative trajectories PDDL-ART
//! matches); the poses and quaternion math are the `scene` crate's.

use scene::{Pose, quat_mul};

/// One end-effector state expressed in some frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Position of the end effector in metres.
    pub position_m: [f32; 3],
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f32; 4],
    /// Gripper opening: 0 is closed, 1 is fully open.
    pub gripper: f32,
}

/// Maps an end-effector sample given in frame `b` to frame `a` by `a_from_b`; the gripper is
/// unchanged.
#[must_use]
pub fn transform_sample(a_from_b: &Pose, sample: &Sample) -> Sample {
    Sample {
        position_m: a_from_b.transform_point(sample.position_m),
        rotation_xyzw: quat_mul(a_from_b.rotation_xyzw, sample.rotation_xyzw),
        gripper: sample.gripper,
    }
}

/// Expresses a world-frame trajectory in the frame of an object at `frame_in_world`
/// (that is, `world_from_object` at the object's initial pose): every sample is mapped by
/// `object_from_world`. This is the relative trajectory PDDL-ART matches per action.
pub fn relative_to(frame_in_world: &Pose, trajectory_in_world: &[Sample]) -> Vec<Sample> {
    let object_from_world = frame_in_world.inverse();
    trajectory_in_world.iter().map(|s| transform_sample(&object_from_world, s)).collect()
}

#[cfg(test)]
mod tests {
    use scene::{QUAT_IDENTITY, quat_from_axis_angle};

    use super::*;

    /// Equal as rotations: `q` and `-q` are the same rotation.
    fn same_rotation(a: [f32; 4], b: [f32; 4]) -> bool {
        let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        (1.0 - dot.abs()) < 1e-6
    }

    fn close3(a: [f32; 3], b: [f32; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
    }

    #[test]
    fn sample_keeps_gripper_and_rotates_orientation() {
        let a = Pose {
            translation_m: [0.3, -0.2, 1.1],
            rotation_xyzw: quat_from_axis_angle([0.0, 0.0, 1.0], 1.2),
        };
        let s = Sample { position_m: [0.1, 0.0, 0.0], rotation_xyzw: QUAT_IDENTITY, gripper: 0.6 };
        let t = transform_sample(&a, &s);
        assert_eq!(t.gripper, 0.6);
        assert!(same_rotation(t.rotation_xyzw, a.rotation_xyzw));
        assert!(close3(t.position_m, a.transform_point(s.position_m)));
    }

    #[test]
    fn relative_to_undoes_the_frame() {
        let a = Pose {
            translation_m: [-1.0, 0.5, 0.0],
            rotation_xyzw: quat_from_axis_angle([1.0, -2.0, 0.5], -2.7),
        };
        let s =
            Sample { position_m: [0.4, -0.1, 0.25], rotation_xyzw: QUAT_IDENTITY, gripper: 1.0 };
        let [r] = relative_to(&a, &[transform_sample(&a, &s)])[..] else { panic!() };
        assert!(close3(r.position_m, s.position_m));
        assert!(same_rotation(r.rotation_xyzw, QUAT_IDENTITY));
    }
}
