//! Stage 1, planning feasibility: our planner on the current files. No plan (⊥) and the
//! empty plan (the goal already holds) are both errors the model is told about.

use serde::{Deserialize, Serialize};

use planner::report::PlanReport;
use planner::search::{Budget, LimitKind, Mode, Outcome};

use crate::checks::feedback::{Feedback, PlannerVerdict};
use crate::reply::PddlPair;

/// The planner's verdict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeasibilityReport {
    /// Whether a non-empty plan was found.
    pub ok: bool,
    /// The plan, one `(action arg ...)` per step (empty unless `ok`).
    pub plan: Vec<String>,
    /// The planner's report (status, reason, statistics), as `pddl-art plan --json` prints it.
    pub report: serde_json::Value,
    /// What to tell the model when not `ok`.
    pub feedback: String,
}

/// Why the planner could not even start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, thiserror::Error)]
pub enum FeasibilityError {
    /// The files do not parse (the syntax check should have caught it).
    #[error("the files have errors")]
    Invalid,
    /// Grounding failed (unsupported feature, too large).
    #[error("{0}")]
    Ground(String),
}

/// The planner's budget in a pipeline run: expansions, since the engine has no clock.
pub const MAX_EXPANSIONS: u64 = 2_000_000;

/// The verdict with what it was reached on.
#[derive(Clone, Debug)]
pub struct Planned {
    /// The verdict.
    pub report: FeasibilityReport,
    /// The ground task planned on.
    pub task: planner::Task,
    /// The plan's ground operators, as the planner applied them (empty unless `report.ok`).
    pub ops: Vec<planner::task::OpId>,
    /// What to tell PDDLGen when there is no usable plan (`report.feedback` in words).
    pub feedback: Option<Feedback>,
}

/// Plans on `files`; `cancel` is polled during search.
pub fn check(
    files: &PddlPair,
    cancel: &mut dyn FnMut() -> bool,
) -> Result<Planned, FeasibilityError> {
    let analysis = pddl::analyze(pddl::Input {
        domain: &files.domain,
        problem: Some(&files.problem),
        plan: None,
    });
    let problem = analysis
        .problem
        .as_ref()
        .filter(|_| !analysis.has_errors())
        .ok_or(FeasibilityError::Invalid)?;
    let task = planner::ground(&analysis.domain, problem)
        .map_err(|e| FeasibilityError::Ground(e.to_string()))?;
    let budget = Budget { max_expansions: Some(MAX_EXPANSIONS), max_memory_bytes: Some(1 << 30) };
    let mut control = || if cancel() { Some(LimitKind::Cancelled) } else { None };
    let result = planner::search::search(&task, Mode::Satisficing, budget, &mut control);
    let report = PlanReport::new(&task, &result, false);
    let explanation = PlanReport::explanation(&result).unwrap_or_default();
    let ops = match &result.outcome {
        Outcome::Plan { ops, .. } => ops.clone(),
        _ => Vec::new(),
    };
    let verdict = match &result.outcome {
        Outcome::Plan { .. } => None,
        Outcome::Trivial => Some(PlannerVerdict::Trivial),
        Outcome::Unsolvable(_) => Some(PlannerVerdict::Unsolvable),
        Outcome::Limit(_) => Some(PlannerVerdict::Limit),
    };
    let feedback = verdict.map(|verdict| Feedback::Planner { verdict, explanation });
    let ok = feedback.is_none();
    let plan = if ok { report.plan.clone().unwrap_or_default() } else { Vec::new() };
    let text = feedback.as_ref().map(Feedback::text).unwrap_or_default();
    let report = serde_json::to_value(&report).unwrap_or_default();
    let report = FeasibilityReport { ok, plan, report, feedback: text };
    Ok(Planned { report, task, ops, feedback })
}
