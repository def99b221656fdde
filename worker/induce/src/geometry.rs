//! Small f64 vector and quaternion helpers for the predicates' geometry (libm for the
//! transcendental functions, so results are the same natively and in wasm; square roots
//! are `f64::sqrt`, correctly rounded by IEEE 754 on every target, and in wasm one
//! instruction where libm's is a software loop).

/// A point or direction, metres.
pub(crate) type V3 = [f64; 3];
/// A unit quaternion `x y z w`.
pub(crate) type Quat = [f64; 4];

/// `a - b`.
pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a * s`.
pub(crate) fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The dot product.
pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The cross product.
pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// The Euclidean length.
pub(crate) fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// The distance between two points.
pub(crate) fn dist(a: V3, b: V3) -> f64 {
    norm(sub(a, b))
}

/// `a` scaled to unit length (zero stays zero).
pub(crate) fn unit(a: V3) -> V3 {
    let n = norm(a);
    if n > 0.0 && n.is_finite() { scale(a, 1.0 / n) } else { [0.0; 3] }
}

/// `q` scaled to unit length (a degenerate quaternion becomes the identity).
pub(crate) fn unit_quat(q: Quat) -> Quat {
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n > 0.0 && n.is_finite() { q.map(|x| x / n) } else { [0.0, 0.0, 0.0, 1.0] }
}

/// The conjugate (the inverse of a unit quaternion).
pub(crate) fn conjugate(q: Quat) -> Quat {
    [-q[0], -q[1], -q[2], q[3]]
}

/// `v` rotated by `q` (normalised first).
pub(crate) fn rotate(q: Quat, v: V3) -> V3 {
    let q = unit_quat(q);
    let u = [q[0], q[1], q[2]];
    let t = scale(cross(u, v), 2.0);
    add(add(v, scale(t, q[3])), cross(u, t))
}

/// The rotation by `angle_rad` about the unit axis `axis`.
pub(crate) fn axis_angle(axis: V3, angle_rad: f64) -> Quat {
    let a = unit(axis);
    let s = libm::sin(angle_rad / 2.0);
    [a[0] * s, a[1] * s, a[2] * s, libm::cos(angle_rad / 2.0)]
}

/// Where `point` is relative to the ray from `origin` along the unit `direction`: the
/// distance along the ray (negative behind the origin) and the distance from the ray's line.
pub(crate) fn along_and_lateral(origin: V3, direction: V3, point: V3) -> (f64, f64) {
    let d = sub(point, origin);
    let along = dot(d, direction);
    let lateral = norm(sub(d, scale(direction, along)));
    (along, lateral)
}

/// Converts a simulator vector.
pub(crate) fn from_f32(a: [f32; 3]) -> V3 {
    a.map(f64::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: V3, b: V3) -> bool {
        dist(a, b) < 1e-9
    }

    #[test]
    fn rotations_turn_vectors_the_right_way() {
        let quarter_about_z = axis_angle([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
        assert!(close(rotate(quarter_about_z, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        let half_about_x = axis_angle([1.0, 0.0, 0.0], std::f64::consts::PI);
        assert!(close(rotate(half_about_x, [0.0, 0.0, 1.0]), [0.0, 0.0, -1.0]));
        assert!(close(rotate(conjugate(quarter_about_z), [0.0, 1.0, 0.0]), [1.0, 0.0, 0.0]));
    }

    #[test]
    fn degenerate_input_does_not_blow_up() {
        assert_eq!(unit([0.0; 3]), [0.0; 3]);
        assert_eq!(unit_quat([0.0; 4]), [0.0, 0.0, 0.0, 1.0]);
        assert!(close(rotate([0.0; 4], [1.0, 2.0, 3.0]), [1.0, 2.0, 3.0]));
        let (along, lateral) = along_and_lateral([0.0; 3], [0.0, 0.0, 1.0], [0.3, 0.4, 2.0]);
        assert!((along - 2.0).abs() < 1e-12 && (lateral - 0.5).abs() < 1e-12);
    }
}
