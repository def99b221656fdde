//! What a failed check tells PDDLGen, typed: the diagnostics, the planner's verdict, the
//! step that failed on the robot with its refusal, the mismatches of a cross-check, the
//! predicates that differ at a step. The page shows it as data; only a model-facing
//! provider turns it into words ([`Feedback::text`], the text the prompts have always held).
//!
//! **Recorded as its text.** A run record holds the correction question as the model saw it:
//! the feedback serialises as [`Feedback::text`] and reads back as [`Feedback::Recorded`]
//! (the typed detail is in the record too, in the check's own event just before the
//! correction). Feedback compares by its text, so a replayed correction equals the recorded
//! one.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::checks::feasibility::MAX_EXPANSIONS;
use crate::run::stage::Stage;

/// Why the planner gave no usable plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PlannerVerdict {
    /// The empty plan: the goal already holds initially.
    Trivial,
    /// No plan exists (⊥).
    Unsolvable,
    /// No plan within the expansion budget.
    Limit,
}

/// What a failed check found.
#[derive(Clone, Debug)]
pub enum Feedback {
    /// The parser and checker found errors.
    Syntax {
        /// Every diagnostic (errors and warnings).
        diagnostics: Vec<pddl::Diagnostic>,
        /// The same, rendered with source lines and carets.
        rendered: String,
    },
    /// The planner found no usable plan.
    Planner {
        /// Which way it failed.
        verdict: PlannerVerdict,
        /// The planner's explanation (an unreachable goal atom, the search's statistics).
        explanation: String,
    },
    /// The planner could not run on the files (grounding failed).
    PlannerFailed {
        /// Why.
        reason: String,
    },
    /// A correction left files with syntax errors, so the planner did not run on them.
    SyntaxAfterCorrection,
    /// A plan step failed on the robot.
    Execution {
        /// The failed step and the physical reason.
        failure: sim::Failure,
        /// The whole plan.
        plan: Vec<String>,
    },
    /// A cross-check (initial state, plan vs task) found mismatches.
    Mismatches {
        /// The check.
        stage: Stage,
        /// What it found, one sentence each.
        mismatches: Vec<String>,
    },
    /// Per-action cross-validation found predicates whose values differ between the
    /// demonstration and the execution at a step.
    Predicates {
        /// The step, from 1.
        step: usize,
        /// The step's action, `(action arg ...)`.
        action: String,
        /// The predicates that differ, with their values.
        mismatches: Vec<String>,
        /// The steps before it.
        before: Vec<String>,
    },
    /// Feedback read back from a run record: its text only.
    Recorded(String),
}

impl Feedback {
    /// The feedback in words, as the correction prompt shows it.
    pub fn text(&self) -> String {
        match self {
            Feedback::Syntax { rendered, .. } => {
                format!("The PDDL parser and checker report:\n{rendered}")
            }
            Feedback::Planner { verdict: PlannerVerdict::Trivial, explanation } => format!(
                "The planner returned the empty plan: the goal already holds in the initial state, so the problem does not describe the task ({explanation}). The initial state and/or the goal are wrong."
            ),
            Feedback::Planner { verdict: PlannerVerdict::Unsolvable, explanation } => format!(
                "The planner found no plan (⊥): {explanation}. The domain, the problem or both are wrong."
            ),
            Feedback::Planner { verdict: PlannerVerdict::Limit, explanation } => format!(
                "The planner found no plan within its budget of {MAX_EXPANSIONS} expansions: {explanation}."
            ),
            Feedback::PlannerFailed { reason } => {
                format!("The planner could not run on these files: {reason}")
            }
            Feedback::SyntaxAfterCorrection => "the corrected files have syntax errors".into(),
            Feedback::Execution { failure, plan } => {
                let prefix: Vec<&str> =
                    plan.iter().take(failure.step.saturating_sub(1)).map(String::as_str).collect();
                format!(
                    "Executing the plan on the robot failed at step {} of {}, `{}`: {}.\nThe steps before it were executed successfully: {}.\nThe full plan was:\n{}",
                    failure.step,
                    plan.len(),
                    failure.action,
                    failure.reason,
                    if prefix.is_empty() { "none".to_string() } else { prefix.join(" ") },
                    plan.join("\n")
                )
            }
            Feedback::Mismatches { stage, mismatches } => format!(
                "The {} found these mismatches:\n- {}",
                stage.describe(),
                mismatches.join("\n- ")
            ),
            Feedback::Predicates { step, action, mismatches, before } => format!(
                "Cross-validating step {step}, `{action}`, against the demonstration found predicates whose values differ between the demonstration and the execution:\n- {}\nThe steps before it: {}.",
                mismatches.join("\n- "),
                if before.is_empty() { "none".to_string() } else { before.join(" ") }
            ),
            Feedback::Recorded(text) => text.clone(),
        }
    }
}

impl std::fmt::Display for Feedback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text())
    }
}

impl PartialEq for Feedback {
    fn eq(&self, other: &Feedback) -> bool {
        self.text() == other.text()
    }
}

impl Serialize for Feedback {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.text())
    }
}

impl<'de> Deserialize<'de> for Feedback {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Feedback, D::Error> {
        String::deserialize(deserializer).map(Feedback::Recorded)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // Tests fail by panicking.

    use super::*;

    #[test]
    fn feedback_is_recorded_as_its_words_and_equal_when_read_back() {
        let f = Feedback::Mismatches {
            stage: Stage::InitialState,
            mismatches: vec!["(open fridge) is stated in :init but does not hold".into()],
        };
        let json = serde_json::to_string(&f).unwrap();
        assert_eq!(
            json,
            "\"The initial-state cross-check found these mismatches:\\n- (open fridge) is stated in :init but does not hold\""
        );
        let back: Feedback = serde_json::from_str(&json).unwrap();
        assert!(matches!(back, Feedback::Recorded(_)));
        assert_eq!(back, f);
    }

    #[test]
    fn an_execution_failure_names_the_prefix_and_the_plan() {
        let failure = sim::Failure {
            step: 2,
            action: "(grasp cap)".into(),
            reason: sim::Refusal::Recorded("the gripper is not at `cap`".into()),
        };
        let plan = vec!["(move_to dipstick)".to_string(), "(grasp cap)".to_string()];
        let text = Feedback::Execution { failure, plan }.text();
        assert!(text.starts_with("Executing the plan on the robot failed at step 2 of 2, `(grasp cap)`: the gripper is not at `cap`.\nThe steps before it were executed successfully: (move_to dipstick)."), "{text}");
    }
}
