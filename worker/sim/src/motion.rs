//! Motion primitives and their execution on the world: straight tool moves with speed
//! limits and smooth velocity profiles, screwing (turning while advancing), arcs about a
//! hinge, gripper opening, attaching and detaching, mounting, pouring, waiting.

use rapier3d::math::{Pose, Rotation, Vector};

use crate::geometry::{angle_between, interpolate, rotated_about};
use crate::sample::Sample;
use crate::world::{Grip, STEPS_PER_SAMPLE, STEPS_PER_SEC, World, WorldError};

/// Speed limits of the gripper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Linear speed, metres per second.
    pub speed_m_per_s: f32,
    /// Angular speed, radians per second.
    pub angular_rad_per_s: f32,
    /// Gripper opening speed, full strokes per second.
    pub gripper_per_s: f32,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits { speed_m_per_s: 0.3, angular_rad_per_s: 1.5, gripper_per_s: 2.0 }
    }
}

/// One primitive motion of the refinement.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// Move the tool in a straight line (and spherical rotation) to a pose.
    To(Pose),
    /// Set the gripper opening (0 closed .. 1 open).
    Gripper(f32),
    /// Close on something: hold it from now on.
    Attach(Grip),
    /// Let go.
    Detach,
    /// Fix an object to a mount place.
    Mount(usize, usize),
    /// Free an object from its mount.
    Unmount(usize),
    /// Turn about an axis through a point while advancing along it (screwing).
    Screw {
        /// A point on the axis.
        point: Vector,
        /// The axis (unit).
        axis: Vector,
        /// Turn, radians (signed about `axis`).
        angle_rad: f32,
        /// Advance along `axis`, metres (signed).
        travel_m: f32,
    },
    /// Rotate the tool about an axis through a point (doors, tilting).
    Arc {
        /// A point on the axis.
        point: Vector,
        /// The axis (unit).
        axis: Vector,
        /// Rotation, radians (signed).
        angle_rad: f32,
    },
    /// Start (`Some(container)`) or stop pouring.
    Pour(Option<usize>),
    /// Stay still.
    Wait(f32),
}

/// Runs motions on a world, recording a sample every `STEPS_PER_SAMPLE` steps.
pub struct Runner<'w> {
    /// The world.
    pub world: &'w mut World,
    /// Recorded samples.
    pub samples: Vec<Sample>,
    /// Speed limits.
    pub limits: Limits,
    /// The step counter within the current sample period.
    phase: u32,
}

/// Cosine ease: 0 → 1 with zero speed at both ends.
fn ease(t: f32) -> f32 {
    0.5 - 0.5 * libm::cosf(std::f32::consts::PI * t.clamp(0.0, 1.0))
}

impl<'w> Runner<'w> {
    /// A runner that records from the world's current state.
    pub fn new(world: &'w mut World, limits: Limits) -> Runner<'w> {
        let first = world.sample();
        Runner { world, samples: vec![first], limits, phase: 0 }
    }

    fn tick(&mut self) {
        self.world.step();
        self.phase += 1;
        if self.phase == STEPS_PER_SAMPLE {
            self.phase = 0;
            self.samples.push(self.world.sample());
        }
    }

    fn steps_for(&self, secs: f32) -> u32 {
        ((secs * STEPS_PER_SEC as f32).ceil() as u32).max(1)
    }

    /// Runs one motion.
    pub fn run(&mut self, m: &Motion) -> Result<(), WorldError> {
        match *m {
            Motion::To(target) => {
                let start = self.world.tcp;
                let dist = (target.translation - start.translation).length();
                let angle = angle_between(start.rotation, target.rotation);
                let secs =
                    (dist / self.limits.speed_m_per_s).max(angle / self.limits.angular_rad_per_s);
                if secs <= 1e-4 {
                    self.world.tcp = target;
                    return Ok(());
                }
                let n = self.steps_for(secs);
                for k in 1..=n {
                    self.world.tcp = interpolate(&start, &target, ease(k as f32 / n as f32));
                    self.tick();
                }
                self.world.tcp = target;
            }
            Motion::Gripper(to) => {
                let from = self.world.opening;
                let n = self.steps_for((to - from).abs() / self.limits.gripper_per_s);
                for k in 1..=n {
                    self.world.opening = from + (to - from) * (k as f32 / n as f32);
                    self.tick();
                }
            }
            Motion::Attach(g) => self.world.attach(g),
            Motion::Detach => self.world.detach(),
            Motion::Mount(o, p) => self.world.mount(o, p)?,
            Motion::Unmount(o) => self.world.unmount(o),
            Motion::Screw { point, axis, angle_rad, travel_m } => {
                let start = self.world.tcp;
                let secs = (angle_rad.abs() / self.limits.angular_rad_per_s)
                    .max(travel_m.abs() / self.limits.speed_m_per_s);
                let n = self.steps_for(secs);
                for k in 1..=n {
                    let t = k as f32 / n as f32;
                    let turned = rotated_about(&start, point, axis, angle_rad * t);
                    self.world.tcp = Pose::from_parts(
                        turned.translation + axis * (travel_m * t),
                        turned.rotation,
                    );
                    self.tick();
                }
            }
            Motion::Arc { point, axis, angle_rad } => {
                let start = self.world.tcp;
                let n = self.steps_for(angle_rad.abs() / (0.6 * self.limits.angular_rad_per_s));
                for k in 1..=n {
                    self.world.tcp =
                        rotated_about(&start, point, axis, angle_rad * ease(k as f32 / n as f32));
                    self.tick();
                }
            }
            Motion::Pour(c) => self.world.pouring = c,
            Motion::Wait(secs) => {
                for _ in 0..self.steps_for(secs) {
                    self.tick();
                }
            }
        }
        Ok(())
    }

    /// Lets the world settle (objects come to rest) for `secs`.
    pub fn settle(&mut self, secs: f32) {
        for _ in 0..self.steps_for(secs) {
            self.tick();
        }
    }
}

/// The rotation part of a pose as a pose.
pub fn rotation_only(r: Rotation) -> Pose {
    Pose::from_rotation(r)
}
