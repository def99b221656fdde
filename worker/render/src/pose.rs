//! A rigid transform: a translation in metres and a unit quaternion.

use serde::{Deserialize, Serialize};

use crate::mat4::{Vec3, add, cross, scale};

/// A rigid transform `parent_from_child`: a point `p` in the child frame is at
/// `rotation * p + translation` in the parent frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// The child frame's origin in the parent frame, in metres.
    pub translation_m: Vec3,
    /// The rotation as a quaternion `[x, y, z, w]`; it is normalised before use.
    pub rotation_xyzw: [f32; 4],
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose =
        Pose { translation_m: [0.0; 3], rotation_xyzw: [0.0, 0.0, 0.0, 1.0] };

    /// A pure translation.
    #[must_use]
    pub fn from_translation(translation_m: Vec3) -> Pose {
        Pose { translation_m, ..Pose::IDENTITY }
    }

    /// A rotation of `angle_rad` about `axis` (any length but zero) followed by a translation.
    /// A zero axis gives no rotation.
    #[must_use]
    pub fn from_axis_angle(translation_m: Vec3, axis: Vec3, angle_rad: f32) -> Pose {
        let Some(axis) = crate::mat4::normalize(axis) else {
            return Pose::from_translation(translation_m);
        };
        let (sin, cos) = (angle_rad * 0.5).sin_cos();
        Pose { translation_m, rotation_xyzw: [axis[0] * sin, axis[1] * sin, axis[2] * sin, cos] }
    }

    /// The normalised quaternion, or `None` when it is zero or not finite.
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
        let [x, y, z, w] = self.rotation_xyzw;
        let axis = [x, y, z];
        // v' = v + 2w (q x v) + 2 q x (q x v), the usual expansion of q v q*.
        let t = scale(cross(axis, v), 2.0);
        add(add(v, scale(t, w)), cross(axis, t))
    }

    /// Transforms a point from the child frame into the parent frame. Assumes a unit quaternion.
    #[must_use]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        add(self.rotate(p), self.translation_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
    }

    #[test]
    fn quarter_turn_about_z_maps_x_to_y() {
        let pose =
            Pose::from_axis_angle([1.0, 2.0, 3.0], [0.0, 0.0, 2.0], std::f32::consts::FRAC_PI_2);
        assert!(close(pose.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        assert!(close(pose.transform_point([1.0, 0.0, 0.0]), [1.0, 3.0, 3.0]));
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
}
