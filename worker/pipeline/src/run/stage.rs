//! The steps of Algorithm 1 (and of the NL2PLAN baseline), one enum for all that names them:
//! stage events, corrections (a correction answers the failed check of its stage) and the
//! questions' stage names.

use serde::{Deserialize, Serialize};

/// A step of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// PDDLGen's first draft (or the user's own files). A correction of this stage asks
    /// again because the previous reply could not be used (records of version 1 wrote it
    /// `reply`).
    #[serde(alias = "reply")]
    Generate,
    /// The syntax check: our parser and checker found errors.
    Syntax,
    /// The planning feasibility check: no plan, or only the empty plan.
    Feasibility,
    /// The initial-state cross-check against the first frame.
    InitialState,
    /// The plan-vs-task check.
    PlanSemantics,
    /// Execution through Λ.
    Execution,
    /// Per-action DTW and predicate cross-validation.
    CrossValidation,
    /// NL2PLAN: type extraction.
    #[serde(rename = "nl2plan_types")]
    Nl2PlanTypes,
    /// NL2PLAN: hierarchy construction.
    #[serde(rename = "nl2plan_hierarchy")]
    Nl2PlanHierarchy,
    /// NL2PLAN: action extraction.
    #[serde(rename = "nl2plan_actions")]
    Nl2PlanActions,
    /// NL2PLAN: action construction, one question per action (records of version 1 wrote
    /// it `nl2plan_action_construction`).
    #[serde(rename = "nl2plan_action", alias = "nl2plan_action_construction")]
    Nl2PlanAction,
    /// NL2PLAN: task extraction.
    #[serde(rename = "nl2plan_task")]
    Nl2PlanTask,
}

impl Stage {
    /// Whether the stage is one of NL2PLAN's model stages.
    pub fn is_nl2plan(self) -> bool {
        matches!(
            self,
            Stage::Nl2PlanTypes
                | Stage::Nl2PlanHierarchy
                | Stage::Nl2PlanActions
                | Stage::Nl2PlanAction
                | Stage::Nl2PlanTask
        )
    }

    /// Its name in run records, prompt files and scripted fixtures (`cross_validation`).
    pub fn name(self) -> &'static str {
        match self {
            Stage::Generate => "generate",
            Stage::Syntax => "syntax",
            Stage::Feasibility => "feasibility",
            Stage::InitialState => "initial_state",
            Stage::PlanSemantics => "plan_semantics",
            Stage::Execution => "execution",
            Stage::CrossValidation => "cross_validation",
            Stage::Nl2PlanTypes => "nl2plan_types",
            Stage::Nl2PlanHierarchy => "nl2plan_hierarchy",
            Stage::Nl2PlanActions => "nl2plan_actions",
            Stage::Nl2PlanAction => "nl2plan_action",
            Stage::Nl2PlanTask => "nl2plan_task",
        }
    }

    /// The check the stage makes, in words (what a correction is asked to fix).
    pub fn describe(self) -> &'static str {
        match self {
            Stage::Generate => "reply check",
            Stage::Syntax => "syntax check",
            Stage::Feasibility => "planning feasibility check",
            Stage::InitialState => "initial-state cross-check",
            Stage::PlanSemantics => "plan-vs-task check",
            Stage::Execution => "execution check",
            Stage::CrossValidation => "predicate cross-validation",
            Stage::Nl2PlanTypes => "type extraction",
            Stage::Nl2PlanHierarchy => "hierarchy construction",
            Stage::Nl2PlanActions => "action extraction",
            Stage::Nl2PlanAction => "action construction",
            Stage::Nl2PlanTask => "task extraction",
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // Tests fail by panicking.

    use super::*;

    #[test]
    fn stages_keep_their_names_and_read_old_ones() {
        let name = |s: Stage| serde_json::to_string(&s).unwrap();
        assert_eq!(name(Stage::CrossValidation), "\"cross_validation\"");
        assert_eq!(name(Stage::Nl2PlanAction), "\"nl2plan_action\"");
        for s in [Stage::Generate, Stage::InitialState, Stage::Nl2PlanTask] {
            assert_eq!(name(s), format!("\"{}\"", s.name()));
        }
        let read = |t: &str| serde_json::from_str::<Stage>(t).unwrap();
        assert_eq!(read("\"reply\""), Stage::Generate);
        assert_eq!(read("\"nl2plan_action_construction\""), Stage::Nl2PlanAction);
    }
}
