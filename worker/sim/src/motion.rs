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

    /// Physics steps taken since the last recorded sample.
    pub(crate) fn phase(&self) -> u32 {
        self.phase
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
        steps_for(secs)
    }

    /// Runs one motion.
    pub fn run(&mut self, m: &Motion) -> Result<(), WorldError> {
        if let Some(ticks) = commanded(m, self.world.tcp, self.world.opening, &self.limits) {
            for (tcp, opening) in ticks.per_step {
                self.world.tcp = tcp;
                self.world.opening = opening;
                self.tick();
            }
            self.world.tcp = ticks.end_tcp;
            return Ok(());
        }
        match *m {
            Motion::Attach(g) => self.world.attach(g),
            Motion::Detach => self.world.detach(),
            Motion::Mount(o, p) => self.world.mount(o, p)?,
            Motion::Unmount(o) => self.world.unmount(o),
            Motion::Pour(c) => self.world.pouring = c,
            Motion::To(_)
            | Motion::Gripper(_)
            | Motion::Screw { .. }
            | Motion::Arc { .. }
            | Motion::Wait(_) => {}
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

/// How many physics steps `secs` take (at least one).
fn steps_for(secs: f32) -> u32 {
    ((secs * STEPS_PER_SEC as f32).ceil() as u32).max(1)
}

/// What a motion commands the kinematic gripper to do: its tool pose and opening at every
/// physics step, and the pose it ends at.
struct Commanded {
    per_step: Vec<(Pose, f32)>,
    end_tcp: Pose,
}

/// The kinematic part of motion `m` from tool pose `tcp` and `opening` under `limits`
/// (`None` for motions that command nothing of the gripper's pose or opening: attaching,
/// mounting, pouring). The runner and [`preview`] both follow it, so a preview is the
/// executed tool path exactly.
fn commanded(m: &Motion, tcp: Pose, opening: f32, limits: &Limits) -> Option<Commanded> {
    let mut per_step = Vec::new();
    let end_tcp = match *m {
        Motion::To(target) => {
            let dist = (target.translation - tcp.translation).length();
            let angle = angle_between(tcp.rotation, target.rotation);
            let secs = (dist / limits.speed_m_per_s).max(angle / limits.angular_rad_per_s);
            if secs > 1e-4 {
                let n = steps_for(secs);
                per_step.extend(
                    (1..=n)
                        .map(|k| (interpolate(&tcp, &target, ease(k as f32 / n as f32)), opening)),
                );
            }
            target
        }
        Motion::Gripper(to) => {
            let n = steps_for((to - opening).abs() / limits.gripper_per_s);
            per_step
                .extend((1..=n).map(|k| (tcp, opening + (to - opening) * (k as f32 / n as f32))));
            tcp
        }
        Motion::Screw { point, axis, angle_rad, travel_m } => {
            let secs = (angle_rad.abs() / limits.angular_rad_per_s)
                .max(travel_m.abs() / limits.speed_m_per_s);
            let n = steps_for(secs);
            per_step.extend((1..=n).map(|k| {
                let t = k as f32 / n as f32;
                let turned = rotated_about(&tcp, point, axis, angle_rad * t);
                (
                    Pose::from_parts(turned.translation + axis * (travel_m * t), turned.rotation),
                    opening,
                )
            }));
            per_step.last().map_or(tcp, |(p, _)| *p)
        }
        Motion::Arc { point, axis, angle_rad } => {
            let n = steps_for(angle_rad.abs() / (0.6 * limits.angular_rad_per_s));
            per_step.extend((1..=n).map(|k| {
                (rotated_about(&tcp, point, axis, angle_rad * ease(k as f32 / n as f32)), opening)
            }));
            per_step.last().map_or(tcp, |(p, _)| *p)
        }
        Motion::Wait(secs) => {
            per_step.extend((0..steps_for(secs)).map(|_| (tcp, opening)));
            tcp
        }
        Motion::Attach(_)
        | Motion::Detach
        | Motion::Mount(..)
        | Motion::Unmount(_)
        | Motion::Pour(_) => return None,
    };
    Some(Commanded { per_step, end_tcp })
}

/// The tool path that running `motions` from tool pose `tcp` and gripper `opening` records,
/// then settling for `settle_s`, without the physics: one `(tool pose, opening)` per sample
/// (every [`STEPS_PER_SAMPLE`] physics steps), starting with the current one. The gripper is
/// kinematic, so this is the path an execution of the same motions records from a sample
/// boundary, bit for bit; what the physics does to the objects is not in it.
pub fn preview(
    tcp: Pose,
    opening: f32,
    motions: &[Motion],
    limits: &Limits,
    settle_s: f32,
) -> Vec<(Pose, f32)> {
    preview_from(tcp, opening, motions, limits, settle_s, 0)
}

/// [`preview`] from `phase` physics steps into a sample period (where a runner is).
pub(crate) fn preview_from(
    tcp: Pose,
    opening: f32,
    motions: &[Motion],
    limits: &Limits,
    settle_s: f32,
    phase: u32,
) -> Vec<(Pose, f32)> {
    let mut out = vec![(tcp, opening)];
    let (mut tcp, mut opening, mut phase) = (tcp, opening, phase);
    let mut tick = |pose: Pose, g: f32, out: &mut Vec<(Pose, f32)>| {
        phase += 1;
        if phase == STEPS_PER_SAMPLE {
            phase = 0;
            out.push((pose, g));
        }
    };
    for m in motions {
        if let Some(c) = commanded(m, tcp, opening, limits) {
            for (p, g) in c.per_step {
                tick(p, g, &mut out);
                opening = g;
            }
            tcp = c.end_tcp;
        }
    }
    for _ in 0..steps_for(settle_s) {
        tick(tcp, opening, &mut out);
    }
    out
}

/// The rotation part of a pose as a pose.
pub fn rotation_only(r: Rotation) -> Pose {
    Pose::from_rotation(r)
}
