//! Executing a plan in the simulator through Λ: each step is refined in the state the
//! previous steps left and run on the physics; the result is the state trajectory with each
//! step's sample range and the first physical failure (step, action, reason). Whether the
//! run did the task is for the `grading` crate to judge, not the simulator.

use rapier3d::math::Pose;
use serde::{Deserialize, Serialize};

use crate::motion::{Limits, Motion, Runner};
use crate::refine::{Refusal, Step, refine};
use crate::sample::Sample;
use crate::world::{World, WorldError};

/// Where a step's motion is in the trajectory.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepRecord {
    /// The step as written, `(action arg ...)`.
    pub step: String,
    /// The first sample of the step.
    pub start: usize,
    /// The last sample of the step.
    pub end: usize,
}

/// Why execution stopped.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Failure {
    /// The failing step, from 1.
    pub step: usize,
    /// The step as written.
    pub action: String,
    /// Why it is physically impossible now (serialised as its message; see [`Refusal`]).
    pub reason: Refusal,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "step {}, `{}`, cannot be executed: {}", self.step, self.action, self.reason)
    }
}

/// The outcome of executing a plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Execution {
    /// The state trajectory (30 Hz), starting with the initial state.
    pub samples: Vec<Sample>,
    /// The steps executed, with their sample ranges.
    pub steps: Vec<StepRecord>,
    /// The first step that could not be executed, if any.
    pub failure: Option<Failure>,
}

/// How motions are changed while executing (demonstration styles hook in here).
pub trait MotionFilter {
    /// The motions to run for step `index` (from 0), given Λ's and the tool pose the step
    /// starts from.
    fn filter(
        &mut self,
        index: usize,
        step: &Step,
        start: Pose,
        motions: Vec<Motion>,
    ) -> Vec<Motion>;
    /// The speed limits for step `index`.
    fn limits(&mut self, _index: usize) -> Limits {
        Limits::default()
    }
}

/// Λ's motions unchanged.
pub struct Exact;

impl MotionFilter for Exact {
    fn filter(
        &mut self,
        _index: usize,
        _step: &Step,
        _start: Pose,
        motions: Vec<Motion>,
    ) -> Vec<Motion> {
        motions
    }
}

/// Executes `plan` from the scene's initial state.
pub fn execute(world: &mut World, plan: &[Step]) -> Result<Execution, WorldError> {
    execute_with(world, plan, &mut Exact)
}

/// Executes `plan`, letting `filter` change motions and speeds.
pub fn execute_with(
    world: &mut World,
    plan: &[Step],
    filter: &mut dyn MotionFilter,
) -> Result<Execution, WorldError> {
    let mut executor = Executor::new(world, plan, filter);
    while executor.step()? {}
    Ok(executor.finish())
}

/// A plan's execution one step at a time, so that the caller may do other work between
/// steps (a browser's worker reads its messages); [`execute_with`] runs it to the end. The
/// trajectory is the same however the steps are driven.
pub struct Executor<'a> {
    stepper: Stepper<'a>,
    plan: &'a [Step],
    filter: &'a mut dyn MotionFilter,
    failure: Option<Failure>,
}

impl<'a> Executor<'a> {
    /// Starts executing `plan` in `world` (which settles first), `filter` changing motions
    /// and speeds.
    pub fn new(
        world: &'a mut World,
        plan: &'a [Step],
        filter: &'a mut dyn MotionFilter,
    ) -> Executor<'a> {
        Executor { stepper: Stepper::new(world), plan, filter, failure: None }
    }

    /// Runs the next step; whether steps remain (false once the plan is done or a step
    /// could not be executed).
    pub fn step(&mut self) -> Result<bool, WorldError> {
        let k = self.stepper.steps.len();
        let Some(step) = self.plan.get(k).filter(|_| self.failure.is_none()) else {
            return Ok(false);
        };
        if let Err(reason) = self.stepper.run(step, &mut *self.filter)? {
            self.failure = Some(Failure { step: k + 1, action: step.to_string(), reason });
            return Ok(false);
        }
        Ok(self.stepper.steps.len() < self.plan.len())
    }

    /// Ends the execution (the world settles) and returns it, with the steps run so far.
    pub fn finish(self) -> Execution {
        let (samples, steps) = self.stepper.finish();
        Execution { samples, steps, failure: self.failure }
    }
}

/// Steps chosen one at a time, each refined in the state the previous ones left: what
/// [`Executor`] runs a plan with, and what a caller that decides the next step by looking
/// at the world uses directly ([`Stepper::preview`] shows a step's tool path first, without
/// running it).
pub struct Stepper<'a> {
    runner: Runner<'a>,
    steps: Vec<StepRecord>,
}

impl<'a> Stepper<'a> {
    /// Starts in `world`, which settles first.
    pub fn new(world: &'a mut World) -> Stepper<'a> {
        let mut runner = Runner::new(world, Limits::default());
        runner.settle(0.2);
        Stepper { runner, steps: Vec::new() }
    }

    /// Goes on in `world` from its current state (no settling first), as in a
    /// [`World::fork`] of another stepper's world.
    pub fn resume(world: &'a mut World) -> Stepper<'a> {
        Stepper { runner: Runner::new(world, Limits::default()), steps: Vec::new() }
    }

    /// The world in its current state.
    pub fn world(&self) -> &World {
        self.runner.world
    }

    /// The samples recorded so far, from the initial state.
    pub fn samples(&self) -> &[Sample] {
        &self.runner.samples
    }

    /// The steps run so far, with their sample ranges.
    pub fn steps(&self) -> &[StepRecord] {
        &self.steps
    }

    /// The tool path (pose, opening; one per sample, from the current one) that running
    /// `step` now with Λ's motions at the default speeds would record, or why Λ refuses it;
    /// the world does not change.
    pub fn preview(&self, step: &Step) -> Result<Vec<(Pose, f32)>, Refusal> {
        let motions = refine(self.runner.world, step)?;
        let w = &self.runner.world;
        Ok(crate::motion::preview_from(
            w.tcp,
            w.opening,
            &motions,
            &Limits::default(),
            STEP_SETTLE_S,
            self.runner.phase(),
        ))
    }

    /// Runs `step` (its motions and speeds through `filter`), or says why Λ refuses it now
    /// (nothing is run then).
    pub fn run(
        &mut self,
        step: &Step,
        filter: &mut dyn MotionFilter,
    ) -> Result<Result<(), Refusal>, WorldError> {
        let k = self.steps.len();
        let start = self.runner.samples.len() - 1;
        let motions = match refine(self.runner.world, step) {
            Ok(m) => m,
            Err(reason) => return Ok(Err(reason)),
        };
        self.runner.limits = filter.limits(k);
        let start_tcp = self.runner.world.tcp;
        for m in filter.filter(k, step, start_tcp, motions) {
            self.runner.run(&m)?;
        }
        self.runner.settle(STEP_SETTLE_S);
        let end = self.runner.samples.len() - 1;
        self.steps.push(StepRecord { step: step.to_string(), start, end });
        Ok(Ok(()))
    }

    /// Ends (the world settles): the samples and the steps run.
    pub fn finish(mut self) -> (Vec<Sample>, Vec<StepRecord>) {
        self.runner.settle(0.5);
        (std::mem::take(&mut self.runner.samples), self.steps)
    }
}

/// How long the world settles after each step, seconds.
const STEP_SETTLE_S: f32 = 0.1;
