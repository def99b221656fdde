//! A human-like demonstration style, seeded: speed changes between and within moves,
//! pauses and hesitations, small detours on long moves, approaches from slightly different
//! directions, and waypoint jitter. Applied to Λ's motions as a [`MotionFilter`], so the
//! demonstration does the same task by a visibly different trajectory.

use scene::{PlaceKind, SceneSpec, SplitMix64};
use serde::{Deserialize, Serialize};
use sim::geometry::{interpolate, rotated_about};
use sim::math::{Pose, Vector};
use sim::motion::{Limits, Motion};
use sim::{MotionFilter, Step};

/// How a demonstration deviates from Λ's motions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Style {
    /// The style's name.
    pub name: String,
    /// Per-step speed factor range (relative to Λ's limits).
    pub speed_range: [f32; 2],
    /// Chance of a pause before a step.
    pub pause_chance: f32,
    /// Pause length range, seconds.
    pub pause_range_s: [f32; 2],
    /// Chance that a long move hesitates part-way (slows, stops briefly, goes on).
    pub hesitation_chance: f32,
    /// Chance that a long move makes a detour through an offset via-point.
    pub detour_chance: f32,
    /// Largest detour offset, metres.
    pub detour_m: f32,
    /// Largest sideways offset of a pre-grasp pose (changes the approach direction), metres.
    pub approach_offset_m: f32,
    /// Waypoint jitter (uniform, each axis), metres.
    pub jitter_m: f32,
    /// Sensor noise added to recorded positions (uniform, each axis), metres.
    pub sensor_noise_m: f32,
}

impl Style {
    /// The default style: a person teleoperating at a relaxed pace.
    pub fn human() -> Style {
        Style {
            name: "human".into(),
            speed_range: [0.55, 1.35],
            pause_chance: 0.35,
            pause_range_s: [0.2, 1.0],
            hesitation_chance: 0.3,
            detour_chance: 0.6,
            detour_m: 0.07,
            approach_offset_m: 0.035,
            jitter_m: 0.004,
            sensor_noise_m: 0.0008,
        }
    }

    /// No style: exactly Λ's motions (for tests and comparisons).
    pub fn exact() -> Style {
        Style {
            name: "exact".into(),
            speed_range: [1.0, 1.0],
            pause_chance: 0.0,
            pause_range_s: [0.0, 0.0],
            hesitation_chance: 0.0,
            detour_chance: 0.0,
            detour_m: 0.0,
            approach_offset_m: 0.0,
            jitter_m: 0.0,
            sensor_noise_m: 0.0,
        }
    }

    /// The built-in style called `name`.
    pub fn named(name: &str) -> Option<Style> {
        match name {
            "human" => Some(Style::human()),
            "exact" => Some(Style::exact()),
            _ => None,
        }
    }
}

/// A style applied with a seeded generator in a scene.
pub struct Styled<'a> {
    style: &'a Style,
    scene: &'a SceneSpec,
    rng: SplitMix64,
}

impl<'a> Styled<'a> {
    /// The filter for `style` with `seed` in `scene`.
    pub fn new(style: &'a Style, scene: &'a SceneSpec, seed: u64) -> Styled<'a> {
        Styled { style, scene, rng: SplitMix64::new(seed ^ 0x5eed_de30_0000_0001) }
    }

    /// Whether `p` is inside (or within 10 cm of) a container's interior, where there is
    /// no room for detours.
    fn confined(&self, p: Vector) -> bool {
        self.scene.places.iter().any(|pl| match &pl.kind {
            PlaceKind::Container { interior_center_m: c, interior_half_extents_m: h, .. } => {
                (p.x - c[0]).abs() <= h[0] + 0.1
                    && (p.y - c[1]).abs() <= h[1] + 0.1
                    && (p.z - c[2]).abs() <= h[2] + 0.1
            }
            _ => false,
        })
    }

    fn chance(&mut self, p: f32) -> bool {
        p > 0.0 && self.rng.next_f32() < p
    }

    fn jitter(&mut self, amount: f32) -> Vector {
        Vector::new(
            self.rng.range_f32(-amount, amount),
            self.rng.range_f32(-amount, amount),
            self.rng.range_f32(-amount, amount),
        )
    }

    /// A unit vector perpendicular to `dir` (random about it).
    fn perpendicular(&mut self, dir: Vector) -> Vector {
        let d = dir.normalize_or_zero();
        let helper = if d.z.abs() < 0.9 { Vector::Z } else { Vector::X };
        let a = d.cross(helper).normalize_or_zero();
        let b = d.cross(a).normalize_or_zero();
        let phi = self.rng.range_f32(0.0, std::f32::consts::TAU);
        a * libm::cosf(phi) + b * libm::sinf(phi)
    }
}

/// Whether `motions[k]` is the last move before the gripper closes (a pre-grasp is the
/// pose before it).
fn closes_after(motions: &[Motion], k: usize) -> bool {
    motions[k + 1..]
        .iter()
        .find(|m| !matches!(m, Motion::Wait(_)))
        .is_some_and(|m| matches!(m, Motion::Gripper(g) if *g < 0.5))
}

impl MotionFilter for Styled<'_> {
    fn filter(
        &mut self,
        index: usize,
        step: &Step,
        start: Pose,
        motions: Vec<Motion>,
    ) -> Vec<Motion> {
        let s = self.style.clone();
        let mut out = Vec::new();
        if index == 0 && s.pause_chance > 0.0 {
            out.push(Motion::Wait(self.rng.range_f32(0.4, 1.4)));
        } else if self.chance(s.pause_chance) {
            out.push(Motion::Wait(self.rng.range_f32(s.pause_range_s[0], s.pause_range_s[1])));
        }
        let holding_nothing = step.name == "move_to" || step.name == "grasp";
        let mut here = start;
        let n = motions.len();
        for k in 0..n {
            let Motion::To(target) = motions[k] else {
                match motions[k] {
                    Motion::Arc { point, axis, angle_rad } => {
                        here = rotated_about(&here, point, axis, angle_rad)
                    }
                    Motion::Screw { point, axis, angle_rad, travel_m } => {
                        let turned = rotated_about(&here, point, axis, angle_rad);
                        here =
                            Pose::from_parts(turned.translation + axis * travel_m, turned.rotation);
                    }
                    _ => {}
                }
                out.push(motions[k].clone());
                continue;
            };
            let mut target = target;
            let last_move = !motions[k + 1..].iter().any(|m| matches!(m, Motion::To(_)));
            // The pre-grasp of a move_to: come from a slightly different direction.
            if step.name == "move_to" && last_move && s.approach_offset_m > 0.0 {
                let approach = target.rotation * Vector::Z;
                let side = self.perpendicular(approach);
                target.translation +=
                    side * self.rng.range_f32(0.4 * s.approach_offset_m, s.approach_offset_m);
            }
            let delta = target.translation - here.translation;
            let long = delta.length() > 0.25
                && !closes_after(&motions, k)
                && !self.confined(here.translation)
                && !self.confined(target.translation);
            if long && self.chance(s.detour_chance) {
                let t = self.rng.range_f32(0.35, 0.65);
                let mut via = Pose::from_parts(
                    here.translation + delta * t,
                    interpolate(&here, &target, t).rotation,
                );
                let side = self.perpendicular(delta);
                // Detours go sideways or up, never down into what is below.
                let mut offset = side * self.rng.range_f32(0.3 * s.detour_m, s.detour_m);
                offset.z = offset.z.abs();
                via.translation += offset + self.jitter(s.jitter_m);
                out.push(Motion::To(via));
            }
            if long && holding_nothing && self.chance(s.hesitation_chance) {
                let t = self.rng.range_f32(0.55, 0.85);
                let mut mid = interpolate(&here, &target, t);
                mid.translation += self.jitter(s.jitter_m);
                out.push(Motion::To(mid));
                out.push(Motion::Wait(self.rng.range_f32(0.1, 0.35)));
            }
            out.push(Motion::To(target));
            here = target;
        }
        out
    }

    fn limits(&mut self, _index: usize) -> Limits {
        let s = &self.style;
        let f = if s.speed_range[0] < s.speed_range[1] {
            self.rng.range_f32(s.speed_range[0], s.speed_range[1])
        } else {
            s.speed_range[0]
        };
        let base = Limits::default();
        Limits {
            speed_m_per_s: base.speed_m_per_s * f,
            angular_rad_per_s: base.angular_rad_per_s * f,
            gripper_per_s: base.gripper_per_s * f,
        }
    }
}
