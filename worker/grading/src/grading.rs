//! A task's grading file (`assets/grading/*.json`): the expert plan, its length and the
//! paper's, where the reference PDDL is, and the success criteria. The six built-in ones (and
//! five extra ones) are compiled in with their reference PDDL texts.

use serde::{Deserialize, Serialize};

use crate::success::Criteria;

/// Where a task's reference PDDL is (paths under `assets/`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// The domain file.
    pub domain: String,
    /// The problem file.
    pub problem: String,
}

/// A grading file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GradingSpec {
    /// The task's id (its scenario's).
    pub id: String,
    /// The expert plan, one `(action arg ...)` per step.
    pub expert_plan: Vec<String>,
    /// The expert plan's length with this action library.
    pub plan_length: usize,
    /// The efficient plan's length the paper reports (none for the extra tasks).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_plan_length: Option<usize>,
    /// The reference PDDL.
    pub reference: Reference,
    /// The success criteria.
    pub success: Criteria,
}

/// A grading with its reference PDDL texts.
#[derive(Clone, Debug)]
pub struct Grading {
    /// The grading file.
    pub spec: GradingSpec,
    /// The reference domain's text (empty for tasks without one).
    pub reference_domain: &'static str,
    /// The reference problem's text (empty for tasks without one).
    pub reference_problem: &'static str,
}

/// Why a grading file is unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GradingError {
    /// Not valid JSON for a grading.
    #[error("grading `{name}` is not valid JSON for a grading: {message}")]
    Json {
        /// The grading's file.
        name: String,
        /// serde's message.
        message: String,
    },
    /// The scenario is bad.
    #[error(transparent)]
    Scenario(#[from] sim::scenario::ScenarioError),
    /// An inconsistency between the grading and its scenario.
    #[error("task `{task}`: {message}")]
    Invalid {
        /// The task.
        task: String,
        /// What is wrong.
        message: String,
    },
}

/// The built-in gradings: file, text, reference domain and problem, in the paper's order
/// (the same order as `sim::scenario::SCENARIOS`).
pub(crate) const GRADINGS: &[(&str, &str, &str, &str)] = &[
    (
        "01_check_oil.json",
        include_str!("../../../assets/grading/01_check_oil.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/check-oil.pddl"),
    ),
    (
        "02_oil_cap.json",
        include_str!("../../../assets/grading/02_oil_cap.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/oil-cap.pddl"),
    ),
    (
        "03_oil_filter.json",
        include_str!("../../../assets/grading/03_oil_filter.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/oil-filter.pddl"),
    ),
    (
        "04_oil_change.json",
        include_str!("../../../assets/grading/04_oil_change.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/oil-change.pddl"),
    ),
    (
        "05_cooking_prep_1.json",
        include_str!("../../../assets/grading/05_cooking_prep_1.json"),
        include_str!("../../../assets/pddl/household/domain.pddl"),
        include_str!("../../../assets/pddl/household/cooking-prep-1.pddl"),
    ),
    (
        "06_cooking_prep_2.json",
        include_str!("../../../assets/grading/06_cooking_prep_2.json"),
        include_str!("../../../assets/pddl/household/domain.pddl"),
        include_str!("../../../assets/pddl/household/cooking-prep-2.pddl"),
    ),
];

/// The extra tasks' gradings, in the order of `sim::scenario::EXTRA_SCENARIOS`.
pub(crate) const EXTRA_GRADINGS: &[(&str, &str, &str, &str)] = &[
    (
        "07_juice_to_shelf.json",
        include_str!("../../../assets/grading/07_juice_to_shelf.json"),
        include_str!("../../../assets/pddl/household/domain.pddl"),
        include_str!("../../../assets/pddl/household/juice-to-shelf.pddl"),
    ),
    (
        "08_apple_in_fridge.json",
        include_str!("../../../assets/grading/08_apple_in_fridge.json"),
        include_str!("../../../assets/pddl/household/domain.pddl"),
        include_str!("../../../assets/pddl/household/apple-in-fridge.pddl"),
    ),
    (
        "09_breakfast.json",
        include_str!("../../../assets/grading/09_breakfast.json"),
        include_str!("../../../assets/pddl/household/domain.pddl"),
        include_str!("../../../assets/pddl/household/breakfast.pddl"),
    ),
    (
        "10_filter_and_oil.json",
        include_str!("../../../assets/grading/10_filter_and_oil.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/filter-and-oil.pddl"),
    ),
    (
        "11_cap_and_oil.json",
        include_str!("../../../assets/grading/11_cap_and_oil.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/cap-and-oil.pddl"),
    ),
];

impl Grading {
    /// Reads a grading file's text.
    pub fn from_json(name: &str, text: &str) -> Result<GradingSpec, GradingError> {
        serde_json::from_str(text)
            .map_err(|e| GradingError::Json { name: name.to_string(), message: e.to_string() })
    }
}
