//! Stage 2, execution: the plan through Λ in the task's simulation. A physically impossible
//! step is feedback for the model: the prefix that ran, the failed step and the reason, and
//! the whole plan. (Whether the run did the task is not known here: the success criteria
//! are the grading's, for evaluation, out of the pipeline's reach.)

use serde::{Deserialize, Serialize};

use crate::checks::feedback::Feedback;
use crate::run::cancel::CancelToken;
use crate::run::pause::Pause;
use sim::{Execution, Refusal, Scenario, Step};

/// What executing the plan showed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExecutionReport {
    /// Whether every step ran.
    pub ok: bool,
    /// The steps that ran, with their sample ranges.
    pub steps: Vec<sim::StepRecord>,
    /// The first step that could not be executed.
    pub failure: Option<sim::Failure>,
    /// What to tell the model when not `ok`.
    pub feedback: String,
}

/// Why the plan could not be run at all.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[error("the simulation failed: {0}")]
pub struct ExecutionError(pub String);

/// Executes `plan` (one `(action arg ...)` per step) in `scenario`'s simulation, awaiting
/// `pause` between steps; `Ok(None)` if `cancel` is set at a pause.
pub async fn check(
    scenario: &Scenario,
    plan: &[String],
    pause: &dyn Pause,
    cancel: &CancelToken,
) -> Result<Option<(ExecutionReport, Execution)>, ExecutionError> {
    let mut steps = Vec::with_capacity(plan.len());
    let mut unreadable = None;
    for (k, s) in plan.iter().enumerate() {
        match Step::parse_lowercase(s) {
            Ok(step) => steps.push(step),
            Err(e) => {
                let reason = Refusal::NotAStep(e);
                unreadable = Some(sim::Failure { step: k + 1, action: s.clone(), reason });
                break;
            }
        }
    }
    let error = |e: sim::world::WorldError| ExecutionError(e.to_string());
    let mut world = sim::World::new(&scenario.scene).map_err(error)?;
    let mut exact = sim::execute::Exact;
    let mut executor = sim::Executor::new(&mut world, &steps, &mut exact);
    while executor.step().map_err(error)? {
        pause.pause().await;
        if cancel.is_cancelled() {
            return Ok(None);
        }
    }
    let run = executor.finish();
    let failure = unreadable.or_else(|| run.failure.clone());
    Ok(Some((report(plan, run.steps.clone(), failure), run)))
}

fn report(
    plan: &[String],
    steps: Vec<sim::StepRecord>,
    failure: Option<sim::Failure>,
) -> ExecutionReport {
    let feedback = failure
        .as_ref()
        .map(|f| Feedback::Execution { failure: f.clone(), plan: plan.to_vec() }.text())
        .unwrap_or_default();
    ExecutionReport { ok: failure.is_none(), steps, failure, feedback }
}

impl ExecutionReport {
    /// What to tell PDDLGen when a step failed.
    pub fn typed_feedback(&self, plan: &[String]) -> Option<Feedback> {
        let failure = self.failure.clone()?;
        Some(Feedback::Execution { failure, plan: plan.to_vec() })
    }
}
