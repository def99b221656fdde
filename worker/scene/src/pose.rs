//! A rigid transform (a translation in metres and a unit quaternion) and the small quaternion
//! math it needs.
//!
//! Quaternions are `[x, y, z, w]` arrays with `w` the scalar part, Hamilton convention, and
//! rotate vectors actively: `quat_rotate(q, v)` is `q v q*`. A [`Pose`] named `a_from_b` maps
//! coordinates in frame `b` to coordinates in frame `a`.

use serde::{Deserialize, Serialize};

use crate::mat4::{Vec3, cross};

/// The identity rotation.
pub const QUAT_IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// A rigid transform `parent_from_child` (`a_from_b`): a point `p` in the child frame is at
/// `rotation * p + translation` in the parent frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// The child frame's origin in the parent frame, in metres.
    pub translation_m: Vec3,
    /// The child frame's orientation in the parent frame, a quaternion `[x, y, z, w]`. The
    /// renderer normalises it before use ([`Pose::normalized`]); the other methods assume a
    /// unit quaternion.
    pub rotation_xyzw: [f32; 4],
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

impl Pose {
    /// The transform that changes nothing.
    pub const IDENTITY: Pose = Pose { translation_m: [0.0; 3], rotation_xyzw: QUAT_IDENTITY };

    /// A pure translation.
    #[must_use]
    pub fn from_translation(translation_m: Vec3) -> Pose {
        Pose { translation_m, ..Pose::IDENTITY }
    }

    /// A rotation of `angle_rad` about `axis` (any length but zero) followed by a translation.
    /// A zero axis gives no rotation (see [`quat_from_axis_angle`]).
    #[must_use]
    pub fn from_axis_angle(translation_m: Vec3, axis: Vec3, angle_rad: f32) -> Pose {
        Pose { translation_m, rotation_xyzw: quat_from_axis_angle(axis, angle_rad) }
    }

    /// The normalised quaternion, or `None` when it is zero or not finite (or the
    /// translation is not finite).
    #[must_use]
    pub fn unit_rotation(&self) -> Option<[f32; 4]> {
        let q = self.rotation_xyzw;
        let norm = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        (norm.is_finite() && norm > 1e-12 && self.translation_m.iter().all(|t| t.is_finite()))
            .then(|| q.map(|c| c / norm))
    }

    /// The pose with its quaternion normalised, or `None` when the pose is degenerate
    /// (zero or non-finite quaternion, non-finite translation).
    #[must_use]
    pub fn normalized(&self) -> Option<Pose> {
        self.unit_rotation().map(|rotation_xyzw| Pose { rotation_xyzw, ..*self })
    }

    /// Rotates a vector (no translation). Assumes a unit quaternion (see [`Pose::normalized`]).
    #[must_use]
    pub fn rotate(&self, v: Vec3) -> Vec3 {
        quat_rotate(self.rotation_xyzw, v)
    }

    /// Maps a point given in frame `b` to frame `a` (child to parent). Assumes a unit
    /// quaternion.
    #[must_use]
    pub fn transform_point(&self, point_m: Vec3) -> Vec3 {
        let [x, y, z] = self.rotate(point_m);
        let [tx, ty, tz] = self.translation_m;
        [x + tx, y + ty, z + tz]
    }

    /// The inverse transform: for `a_from_b` this is `b_from_a`.
    #[must_use]
    pub fn inverse(&self) -> Pose {
        let rotation_xyzw = quat_conjugate(self.rotation_xyzw);
        let [x, y, z] = quat_rotate(rotation_xyzw, self.translation_m);
        Pose { translation_m: [-x, -y, -z], rotation_xyzw }
    }

    /// Composition: `a_from_b.compose(&b_from_c)` is `a_from_c` (apply `other` first).
    #[must_use]
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            translation_m: self.transform_point(other.translation_m),
            rotation_xyzw: quat_mul(self.rotation_xyzw, other.rotation_xyzw),
        }
    }
}

/// Hamilton product `a b` (rotate by `b`, then by `a`).
#[must_use]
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
#[must_use]
pub fn quat_conjugate(q: [f32; 4]) -> [f32; 4] {
    [-q[0], -q[1], -q[2], q[3]]
}

/// Rotates `v` by the unit quaternion `q` (`q v q*`, without building the matrix).
#[must_use]
pub fn quat_rotate(q: [f32; 4], v: Vec3) -> Vec3 {
    let u = [q[0], q[1], q[2]];
    // v' = v + 2w (u x v) + 2 u x (u x v), the usual expansion of q v q*.
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [v[0] + q[3] * t[0] + ut[0], v[1] + q[3] * t[1] + ut[1], v[2] + q[3] * t[2] + ut[2]]
}

/// `q` scaled to unit length; a quaternion too short (or too long) to normalise reliably
/// becomes the identity, so the result is always a unit quaternion.
#[must_use]
pub fn quat_normalize(q: [f32; 4]) -> [f32; 4] {
    let norm_sq = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    if norm_sq > 1e-12 && norm_sq.is_finite() {
        let inv = 1.0 / norm_sq.sqrt();
        q.map(|c| c * inv)
    } else {
        QUAT_IDENTITY
    }
}

/// The rotation by `angle_rad` about `axis` (normalised here; a zero or non-finite axis
/// gives the identity).
#[must_use]
pub fn quat_from_axis_angle(axis: Vec3, angle_rad: f32) -> [f32; 4] {
    let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if len <= 1e-12 || !len.is_finite() {
        return QUAT_IDENTITY;
    }
    let (sin, cos) = (0.5 * angle_rad).sin_cos();
    let k = sin / len;
    [axis[0] * k, axis[1] * k, axis[2] * k, cos]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close3(a: Vec3, b: Vec3) -> bool {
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
        let pose =
            Pose::from_axis_angle([1.0, 2.0, 3.0], [0.0, 0.0, 2.0], std::f32::consts::FRAC_PI_2);
        assert!(close3(pose.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        assert!(close3(pose.transform_point([1.0, 0.0, 0.0]), [1.0, 3.0, 3.0]));
        assert_eq!(
            Pose::from_axis_angle([1.0; 3], [0.0; 3], 1.0),
            Pose::from_translation([1.0; 3])
        );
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
    fn degenerate_quaternions_are_rejected() {
        let pose = Pose { translation_m: [0.0; 3], rotation_xyzw: [0.0; 4] };
        assert_eq!(pose.normalized(), None);
        let pose =
            Pose { translation_m: [f32::NAN, 0.0, 0.0], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] };
        assert_eq!(pose.normalized(), None);
        let pose = Pose { translation_m: [0.0; 3], rotation_xyzw: [0.0, 0.0, 0.0, 2.0] };
        assert_eq!(pose.normalized(), Some(Pose::IDENTITY));
    }

    #[test]
    fn poses_serialise_as_translation_and_quaternion() {
        let json = serde_json::to_string(&Pose::from_translation([1.0, 0.0, 0.5])).unwrap();
        assert_eq!(json, r#"{"translation_m":[1.0,0.0,0.5],"rotation_xyzw":[0.0,0.0,0.0,1.0]}"#);
    }
}
