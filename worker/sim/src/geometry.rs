//! Scene-file poses as physics poses, and the rigid-motion helpers the simulator uses.
//! Math goes through glam (scalar, libm-backed for determinism across targets).

use rapier3d::math::{Pose, Rotation, Vector};
use scene::{Part, PoseSpec, Shape};

/// A scene file's pose as the simulator's rigid motion.
pub trait ToPose {
    /// The rigid motion this spec describes.
    fn to_pose(&self) -> Pose;
}

impl ToPose for PoseSpec {
    fn to_pose(&self) -> Pose {
        let rotation = match (self.rotation_xyzw, self.rpy_rad) {
            (Some([x, y, z, w]), _) => Rotation::from_xyzw(x, y, z, w).normalize(),
            (None, Some([r, p, y])) => from_rpy(r, p, y),
            (None, None) => Rotation::IDENTITY,
        };
        Pose::from_parts(vec3(self.xyz_m), rotation)
    }
}

/// A scene-file spec for `pose` (as a quaternion).
pub fn spec_of(pose: &Pose) -> PoseSpec {
    let q = pose.rotation;
    PoseSpec {
        xyz_m: pose.translation.to_array(),
        rpy_rad: None,
        rotation_xyzw: Some([q.x, q.y, q.z, q.w]),
    }
}

/// A vector from an array.
pub fn vec3(a: [f32; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// R = Rz(yaw) · Ry(pitch) · Rx(roll).
pub fn from_rpy(roll: f32, pitch: f32, yaw: f32) -> Rotation {
    Rotation::from_axis_angle(Vector::Z, yaw)
        * Rotation::from_axis_angle(Vector::Y, pitch)
        * Rotation::from_axis_angle(Vector::X, roll)
}

/// The angle between two orientations, radians in `[0, π]`.
pub fn angle_between(a: Rotation, b: Rotation) -> f32 {
    let d = a.dot(b).abs().min(1.0);
    2.0 * libm::acosf(d)
}

/// A pose moved `distance_m` back along its own z axis (the approach direction).
pub fn backed_off(pose: &Pose, distance_m: f32) -> Pose {
    let dir = pose.rotation * Vector::Z;
    Pose::from_parts(pose.translation - dir * distance_m, pose.rotation)
}

/// The pose rotated by `angle_rad` about the axis through `point` along `axis` (unit).
pub fn rotated_about(pose: &Pose, point: Vector, axis: Vector, angle_rad: f32) -> Pose {
    let r = Rotation::from_axis_angle(axis, angle_rad);
    Pose::from_parts(point + r * (pose.translation - point), r * pose.rotation)
}

/// Interpolates position linearly and rotation spherically.
pub fn interpolate(a: &Pose, b: &Pose, t: f32) -> Pose {
    let mut rb = b.rotation;
    if a.rotation.dot(rb) < 0.0 {
        rb = -rb;
    }
    Pose::from_parts(a.translation.lerp(b.translation, t), a.rotation.slerp(rb, t).normalize())
}

/// The half extents along the world axes of `shape` turned by `rotation` (its axis-aligned
/// bounding box about its centre).
pub fn rotated_half_extents(shape: &Shape, rotation: Rotation) -> Vector {
    let cols = [rotation * Vector::X, rotation * Vector::Y, rotation * Vector::Z];
    match *shape {
        Shape::Box { half_extents_m: h } => {
            cols[0].abs() * h[0] + cols[1].abs() * h[1] + cols[2].abs() * h[2]
        }
        Shape::Sphere { radius_m } => Vector::splat(radius_m),
        Shape::Cylinder { radius_m, half_height_m } => {
            let a = cols[2];
            let side = |c: f32| radius_m * (1.0 - c * c).max(0.0).sqrt();
            a.abs() * half_height_m + Vector::new(side(a.x), side(a.y), side(a.z))
        }
        Shape::Capsule { radius_m, half_height_m } => {
            cols[2].abs() * half_height_m + Vector::splat(radius_m)
        }
    }
}

/// The bounding box (min, max corners, relative to the body's origin) of `parts` when the
/// body is turned by `rotation`.
pub fn parts_bounds(parts: &[Part], rotation: Rotation) -> (Vector, Vector) {
    let mut lo = Vector::splat(f32::INFINITY);
    let mut hi = Vector::splat(f32::NEG_INFINITY);
    for part in parts {
        let local = part.pose.to_pose();
        let centre = rotation * local.translation;
        let half = rotated_half_extents(&part.shape, rotation * local.rotation);
        lo = lo.min(centre - half);
        hi = hi.max(centre + half);
    }
    if parts.is_empty() { (Vector::ZERO, Vector::ZERO) } else { (lo, hi) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_axis_rotations() {
        let down = PoseSpec {
            xyz_m: [0.0; 3],
            rpy_rad: Some([std::f32::consts::PI, 0.0, 0.0]),
            rotation_xyzw: None,
        };
        let z = down.to_pose().rotation * Vector::Z;
        assert!((z - Vector::new(0.0, 0.0, -1.0)).length() < 1e-5);
        let yaw = from_rpy(0.0, 0.0, std::f32::consts::FRAC_PI_2) * Vector::X;
        assert!((yaw - Vector::Y).length() < 1e-5);
        let pose = Pose::from_parts(Vector::new(0.1, 0.2, 0.3), from_rpy(0.3, -0.2, 1.1));
        let back = spec_of(&pose).to_pose();
        assert_eq!(back.translation, pose.translation);
        assert!(angle_between(back.rotation, pose.rotation) < 1e-5);
    }

    #[test]
    fn interpolation_and_rotation_about_a_point() {
        let a = Pose::from_translation(Vector::ZERO);
        let b =
            Pose::from_parts(Vector::new(1.0, 0.0, 0.0), Rotation::from_axis_angle(Vector::Z, 1.0));
        let m = interpolate(&a, &b, 0.5);
        assert!((m.translation.x - 0.5).abs() < 1e-6);
        assert!((angle_between(m.rotation, a.rotation) - 0.5).abs() < 1e-4);
        let p = Pose::from_translation(Vector::new(1.0, 0.0, 0.0));
        let r = rotated_about(&p, Vector::ZERO, Vector::Z, std::f32::consts::FRAC_PI_2);
        assert!((r.translation - Vector::Y).length() < 1e-5);
    }
}
