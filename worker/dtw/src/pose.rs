//! End-effector samples, rigid poses and the small quaternion math they need.
//!
//! Quaternions are `[x, y, z, w]` arrays with `w` the scalar part, Hamilton convention, and
//! rotate vectors actively: `quat_rotate(q, v)` is `q v q*`. A [`Pose`] named `a_from_b` maps
//! coordinates in frame `b` to coordinates in frame `a`.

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

/// A rigid transform `a_from_b`: rotate by `rotation_xyzw`, then translate by `translation_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Origin of frame `b` expressed in frame `a`, in metres.
    pub translation_m: [f32; 3],
    /// Orientation of frame `b` in frame `a`, a unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f32; 4],
}

/// The identity rotation.
pub const QUAT_IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

impl Pose {
    /// The transform that changes nothing.
    pub const IDENTITY: Pose = Pose { translation_m: [0.0; 3], rotation_xyzw: QUAT_IDENTITY };

    /// The inverse transform: for `a_from_b` this is `b_from_a`.
    pub fn inverse(&self) -> Pose {
        let rotation_xyzw = quat_conjugate(self.rotation_xyzw);
        let [x, y, z] = quat_rotate(rotation_xyzw, self.translation_m);
        Pose { translation_m: [-x, -y, -z], rotation_xyzw }
    }

    /// Composition: `a_from_b.compose(&b_from_c)` is `a_from_c` (apply `other` first).
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            translation_m: self.transform_point(other.translation_m),
            rotation_xyzw: quat_mul(self.rotation_xyzw, other.rotation_xyzw),
        }
    }

    /// Maps a point given in frame `b` to frame `a`.
    pub fn transform_point(&self, point_m: [f32; 3]) -> [f32; 3] {
        let [x, y, z] = quat_rotate(self.rotation_xyzw, point_m);
        let [tx, ty, tz] = self.translation_m;
        [x + tx, y + ty, z + tz]
    }

    /// Maps an end-effector sample given in frame `b` to frame `a`; the gripper is unchanged.
    pub fn transform_sample(&self, sample: &Sample) -> Sample {
        Sample {
            position_m: self.transform_point(sample.position_m),
            rotation_xyzw: quat_mul(self.rotation_xyzw, sample.rotation_xyzw),
            gripper: sample.gripper,
        }
    }
}

/// Expresses a world-frame trajectory in the frame of an object at `frame_in_world`
/// (that is, `world_from_object` at the object's initial pose): every sample is mapped by
/// `object_from_world`. This is the relative trajectory PDDL-ART matches per action.
pub fn relative_to(frame_in_world: &Pose, trajectory_in_world: &[Sample]) -> Vec<Sample> {
    let object_from_world = frame_in_world.inverse();
    trajectory_in_world.iter().map(|s| object_from_world.transform_sample(s)).collect()
}

/// Hamilton product `a b` (rotate by `b`, then by `a`).
pub fn quat_mul(a: [f32; 4], b: [f32; 4]) -> [f32; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

/// The conjugate, which is the inverse of a unit quaternion.
pub fn quat_conjugate(q: [f32; 4]) -> [f32; 4] {
    [-q[0], -q[1], -q[2], q[3]]
}

/// Rotates `v` by the unit quaternion `q` (`q v q*`, without building the matrix).
pub fn quat_rotate(q: [f32; 4], v: [f32; 3]) -> [f32; 3] {
    let u = [q[0], q[1], q[2]];
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [v[0] + q[3] * t[0] + ut[0], v[1] + q[3] * t[1] + ut[1], v[2] + q[3] * t[2] + ut[2]]
}

/// `q` scaled to unit length; a quaternion too short (or too long) to normalise reliably
/// becomes the identity, so the result is always a unit quaternion.
pub fn quat_normalize(q: [f32; 4]) -> [f32; 4] {
    let norm_sq = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    if norm_sq > 1e-12 && norm_sq.is_finite() {
        let inv = 1.0 / norm_sq.sqrt();
        q.map(|c| c * inv)
    } else {
        QUAT_IDENTITY
    }
}

/// The rotation by `angle_rad` about `axis` (normalised here; a zero axis gives the identity).
pub fn quat_from_axis_angle(axis: [f32; 3], angle_rad: f32) -> [f32; 4] {
    let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if len <= 1e-12 || !len.is_finite() {
        return QUAT_IDENTITY;
    }
    let (sin, cos) = (0.5 * angle_rad).sin_cos();
    let k = sin / len;
    [axis[0] * k, axis[1] * k, axis[2] * k, cos]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close3(a: [f32; 3], b: [f32; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
    }

    /// Equal as rotations: `q` and `-q` are the same rotation.
    fn same_rotation(a: [f32; 4], b: [f32; 4]) -> bool {
        let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        (1.0 - dot.abs()) < 1e-6
    }

    fn sample_poses() -> Vec<Pose> {
        vec![
            Pose::IDENTITY,
            Pose {
                translation_m: [0.3, -0.2, 1.1],
                rotation_xyzw: quat_from_axis_angle([0.0, 0.0, 1.0], 1.2),
            },
            Pose {
                translation_m: [-1.0, 0.5, 0.0],
                rotation_xyzw: quat_from_axis_angle([1.0, -2.0, 0.5], -2.7),
            },
        ]
    }

    #[test]
    fn quarter_turn_about_z_maps_x_to_y() {
        let q = quat_from_axis_angle([0.0, 0.0, 1.0], std::f32::consts::FRAC_PI_2);
        assert!(close3(quat_rotate(q, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        assert!(close3(quat_rotate(q, [0.0, 0.0, 2.0]), [0.0, 0.0, 2.0]));
    }

    #[test]
    fn product_rotates_by_right_factor_first() {
        let a = quat_from_axis_angle([0.0, 0.0, 1.0], 0.7);
        let b = quat_from_axis_angle([1.0, 1.0, 0.0], -1.3);
        let v = [0.2, -0.4, 0.9];
        assert!(close3(quat_rotate(quat_mul(a, b), v), quat_rotate(a, quat_rotate(b, v))));
    }

    #[test]
    fn conjugate_and_normalize_round_trip() {
        let q = quat_from_axis_angle([0.3, -1.0, 2.0], 2.2);
        assert!(same_rotation(quat_mul(q, quat_conjugate(q)), QUAT_IDENTITY));
        assert!(same_rotation(quat_normalize(q.map(|c| 3.5 * c)), q));
        assert_eq!(quat_normalize([0.0; 4]), QUAT_IDENTITY);
        assert_eq!(quat_normalize([f32::NAN; 4]), QUAT_IDENTITY);
        let v = [1.0, 2.0, -3.0];
        assert!(close3(quat_rotate(quat_conjugate(q), quat_rotate(q, v)), v));
    }

    #[test]
    fn pose_inverse_and_compose_round_trip() {
        let p = [0.4, -0.1, 0.25];
        for a in sample_poses() {
            assert!(close3(a.inverse().transform_point(a.transform_point(p)), p));
            let id = a.compose(&a.inverse());
            assert!(close3(id.translation_m, [0.0; 3]));
            assert!(same_rotation(id.rotation_xyzw, QUAT_IDENTITY));
            for b in sample_poses() {
                let ab = a.compose(&b);
                assert!(close3(ab.transform_point(p), a.transform_point(b.transform_point(p))));
            }
        }
    }

    #[test]
    fn sample_keeps_gripper_and_rotates_orientation() {
        let a = sample_poses()[1];
        let s = Sample { position_m: [0.1, 0.0, 0.0], rotation_xyzw: QUAT_IDENTITY, gripper: 0.6 };
        let t = a.transform_sample(&s);
        assert_eq!(t.gripper, 0.6);
        assert!(same_rotation(t.rotation_xyzw, a.rotation_xyzw));
        assert!(close3(t.position_m, a.transform_point(s.position_m)));
    }
}
