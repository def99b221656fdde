//! The run record: what was run (method, provider, task, demo), every event, and the result.
//! Versioned JSON; replaying it (see [`crate::providers::replay`]) reproduces it byte for byte.

use serde::{Deserialize, Serialize};

use crate::question::TaskText;
use crate::reply::PddlPair;
use crate::run::event::Event;
use crate::run::stage::Stage;

/// The `format` of run records.
pub const FORMAT: &str = "pddl-art-run";
/// The run record version this crate writes.
pub const VERSION: u32 = 1;

/// Which method ran (the paper's methods and ablations).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Full PDDL-ART: stage 1 and stage 2.
    PddlArt,
    /// Stage 1 only (syntax, feasibility, initial state, plan vs task).
    Stage1,
    /// PDDLGen's draft, no checks or corrections.
    ZeroShot,
    /// The NL2PLAN baseline: text only, its own five model stages, then our planner.
    #[serde(rename = "nl2plan")]
    Nl2Plan,
}

impl Method {
    /// Every method, in the paper's order.
    pub const ALL: [Method; 4] =
        [Method::Nl2Plan, Method::ZeroShot, Method::Stage1, Method::PddlArt];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::PddlArt => "pddl-art",
            Method::Stage1 => "stage1",
            Method::ZeroShot => "zero-shot",
            Method::Nl2Plan => "nl2plan",
        }
    }

    /// The stages it runs, in order.
    pub fn stages(self) -> &'static [Stage] {
        use Stage::*;
        match self {
            Method::PddlArt => &[
                Generate,
                Syntax,
                Feasibility,
                InitialState,
                PlanSemantics,
                Execution,
                CrossValidation,
            ],
            Method::Stage1 => &[Generate, Syntax, Feasibility, InitialState, PlanSemantics],
            Method::ZeroShot => &[Generate],
            Method::Nl2Plan => &[
                Nl2PlanTypes,
                Nl2PlanHierarchy,
                Nl2PlanActions,
                Nl2PlanAction,
                Nl2PlanTask,
                Syntax,
                Feasibility,
            ],
        }
    }

    /// The method called `name`.
    pub fn parse(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Which demonstration a run used (a reference, not a copy).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoRef {
    /// The built-in task it is of, if any.
    pub task: Option<String>,
    /// The seed it was recorded with, if simulated.
    pub seed: Option<u64>,
    /// Its trajectory samples.
    pub samples: usize,
    /// Its frames.
    pub frames: usize,
}

/// A check that did not run, or a step that it did not check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NotRun {
    /// The stage.
    pub stage: Stage,
    /// The plan step, from 1, if only one step went unchecked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<usize>,
    /// Why.
    pub reason: String,
}

impl NotRun {
    /// Every check of `method` that did not run in `events`, and every step a stage did not
    /// check, in order; `stopped` says why the stages never reached did not run.
    pub fn of(method: Method, events: &[Event], stopped: Option<&str>) -> Vec<NotRun> {
        let mut out = Vec::new();
        let mut finished = Vec::new();
        for e in events {
            match e {
                Event::StageFinished { stage, not_run, note, .. } => {
                    finished.push(*stage);
                    if *not_run {
                        out.push(NotRun { stage: *stage, step: None, reason: note.clone() });
                    }
                }
                Event::NotChecked { stage, step, reason, .. } => {
                    out.push(NotRun { stage: *stage, step: Some(*step), reason: reason.clone() })
                }
                Event::Unmatched { step, cost_per_sample, .. } => out.push(NotRun {
                    stage: Stage::CrossValidation,
                    step: Some(*step),
                    reason: format!(
                        "no demonstrated motion resembles it (DTW cost {cost_per_sample:.3} per sample)"
                    ),
                }),
                _ => {}
            }
        }
        for stage in method.stages() {
            if !finished.contains(stage) {
                let reason = match stopped {
                    Some(why) => format!("the run stopped before it: {why}"),
                    None => "the run ended before it".to_string(),
                };
                out.push(NotRun { stage: *stage, step: None, reason });
            }
        }
        out
    }
}

/// The outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The final files.
    pub files: Option<PddlPair>,
    /// Their plan (empty if there is none).
    pub plan: Vec<String>,
    /// The final version's number.
    pub version: Option<usize>,
    /// Why the run stopped early, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped: Option<String>,
    /// The checks that did not run and the steps left unchecked (none: every check ran).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub not_run: Vec<NotRun>,
    /// The model failed and the run stopped there: the stage it was in and the model's
    /// error. Its files and plan are then not a result (the edge writes no plan).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_failure: Option<ModelFailure>,
}

/// A model that could not answer (unreachable, an error reply, a broken stream).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
#[error("the model failed in the {} stage: {error}", stage.name())]
pub struct ModelFailure {
    /// The stage the run was in.
    pub stage: Stage,
    /// The model's error, as the transport reported it.
    pub error: String,
}

/// A run, recorded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The method.
    pub method: Method,
    /// The provider, as labelled (a scripted provider says it is test data).
    pub provider: String,
    /// Correction rounds allowed per check.
    pub rounds_per_check: usize,
    /// The task as given.
    pub task: TaskText,
    /// The demonstration.
    pub demo: DemoRef,
    /// Everything that happened.
    pub events: Vec<Event>,
    /// The result.
    pub result: RunResult,
}

impl RunRecord {
    /// The record as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}
