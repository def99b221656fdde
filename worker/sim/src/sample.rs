//! One recorded state of the world, and digests of trajectories (for determinism checks).

use rapier3d::math::{Pose, Rotation, Vector};
use serde::{Deserialize, Serialize};

use crate::world::Flow;

/// A pose as seven numbers: position (metres) then a unit quaternion `x y z w`.
pub type Pose7 = [f32; 7];

/// A pose as seven numbers.
pub fn pose7(p: &Pose) -> Pose7 {
    let t = p.translation;
    let q = p.rotation;
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

/// A pose from seven numbers.
pub fn from_pose7(p: &Pose7) -> Pose {
    Pose::from_parts(Vector::new(p[0], p[1], p[2]), Rotation::from_xyzw(p[3], p[4], p[5], p[6]))
}

/// The state at one instant: what a demonstration records (and a bit more).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time since the start, seconds.
    pub t_s: f32,
    /// The gripper's tool pose in the world (e_t).
    pub tcp: Pose7,
    /// Gripper opening, 0 closed .. 1 open (g_t).
    pub gripper: f32,
    /// Every object's pose in the world, in scene order.
    pub objects: Vec<Pose7>,
    /// Every door's hinge angle, radians.
    pub doors: Vec<f32>,
    /// The object held, if any (scene index).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held: Option<u16>,
    /// The door held, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_door: Option<u16>,
    /// Per object, the mount place it is fixed to.
    pub mounts: Vec<Option<u16>>,
    /// Oil in the engine, litres.
    #[serde(default)]
    pub engine_oil_l: f32,
    /// Oil in each object (containers), litres.
    #[serde(default)]
    pub container_oil_l: Vec<f32>,
    /// Where oil is flowing at this instant.
    #[serde(default)]
    pub flow: Flow,
    /// Oil spilled outside the engine so far, litres.
    #[serde(default)]
    pub spilled_oil_l: f32,
}

/// A 64-bit FNV-1a digest of every number of every sample (bit patterns), in order: the
/// recordings' reference (goldens hold it).
pub fn digest(samples: &[Sample]) -> u64 {
    let mut h = scene::Fnv1a64::new();
    each_number_bits(samples, |bits| h.write_u32(bits));
    h.finish()
}

/// The bit patterns of the numbers [`digest`] covers, in its order: time, tool pose, gripper,
/// object poses, door angles, the object held, engine oil and spilled oil, sample by sample.
/// For a caller's own digest of the same numbers.
pub fn each_number_bits(samples: &[Sample], mut eat: impl FnMut(u32)) {
    for s in samples {
        eat(s.t_s.to_bits());
        s.tcp.iter().for_each(|x| eat(x.to_bits()));
        eat(s.gripper.to_bits());
        s.objects.iter().flatten().for_each(|x| eat(x.to_bits()));
        s.doors.iter().for_each(|x| eat(x.to_bits()));
        eat(s.held.map_or(u32::MAX, u32::from));
        eat(s.engine_oil_l.to_bits());
        eat(s.spilled_oil_l.to_bits());
    }
}
