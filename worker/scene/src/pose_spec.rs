//! A pose as scene files write it: a position and roll-pitch-yaw or a quaternion.

use serde::{Deserialize, Serialize};

/// A pose in a scene file: a position, and either roll-pitch-yaw (radians, applied as
/// R = Rz(yaw) · Ry(pitch) · Rx(roll)) or a unit quaternion `x y z w`. No rotation means
/// the identity. Data only: the simulator turns it into its physics pose (`sim::geometry`),
/// bit for bit the same on every target.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseSpec {
    /// Position, metres.
    pub xyz_m: [f32; 3],
    /// Roll, pitch, yaw in radians.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy_rad: Option<[f32; 3]>,
    /// A unit quaternion `x y z w` (instead of `rpy_rad`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation_xyzw: Option<[f32; 4]>,
}
