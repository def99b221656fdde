//! The events of a run, in order: the run record's body. Serialisable and enough to replay
//! the run exactly (every model reply is in it); frames are referenced, never copied.

use serde::{Deserialize, Serialize};

use crate::checks::execution::ExecutionReport;
use crate::checks::feasibility::FeasibilityReport;
use crate::checks::predicate_table::AtomRow;
use crate::checks::syntax::SyntaxReport;
use crate::providers::{ProviderError, Reply};
use crate::question::Question;
use crate::run::stage::Stage;
use crate::run::version::Version;

/// One thing that happened.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// A stage began.
    StageStarted {
        /// The stage.
        stage: Stage,
    },
    /// A model was asked a question.
    Asked {
        /// The question.
        question: Question,
        /// The reply, or why there was none.
        reply: Result<Reply, ProviderError>,
    },
    /// A reply could not be used (the next correction round is shown why).
    UnusableReply {
        /// What was wrong with it.
        reason: String,
    },
    /// A new version of the files.
    Version {
        /// The version (files and diff).
        version: Version,
    },
    /// The syntax check's result on a version.
    Syntax {
        /// The version checked.
        version: usize,
        /// What the checker found.
        report: SyntaxReport,
    },
    /// The planner's result on a version.
    Planner {
        /// The version planned on.
        version: usize,
        /// Its verdict.
        report: FeasibilityReport,
    },
    /// A cross-check's verdict (initial state, plan vs task, predicates of one action).
    Verdict {
        /// The stage.
        stage: Stage,
        /// The version checked.
        version: usize,
        /// The plan step it concerns (cross-validation), from 1.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        step: Option<usize>,
        /// The mismatches (none: the check passed); for predicates, computed from `table`.
        mismatches: Vec<String>,
        /// Predicate evaluation's table: each atom's value on the demonstration and on the
        /// execution (empty for the other checks).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        table: Vec<AtomRow>,
    },
    /// The plan was executed.
    Executed {
        /// The version whose plan ran.
        version: usize,
        /// The plan.
        plan: Vec<String>,
        /// What happened.
        report: ExecutionReport,
    },
    /// Where one executed step matched in the demonstration.
    Segment {
        /// The step, from 1.
        step: usize,
        /// The match.
        segment: demo::Segment,
    },
    /// No demonstrated motion resembles an executed step: it is not cross-validated.
    Unmatched {
        /// The step, from 1.
        step: usize,
        /// The version whose plan ran.
        version: usize,
        /// The best match's DTW cost per sample.
        cost_per_sample: f64,
    },
    /// A correction was asked for.
    Correction {
        /// The failed check.
        check: Stage,
        /// The round of corrections for this check, from 1.
        round: usize,
    },
    /// A stage ended.
    StageFinished {
        /// The stage.
        stage: Stage,
        /// Whether its check passed (possibly after corrections).
        passed: bool,
        /// Why not, or what it did not check.
        #[serde(default, skip_serializing_if = "String::is_empty")]
        note: String,
        /// Whether its check could not run at all (`note` says why); such a stage never
        /// passes.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        not_run: bool,
    },
    /// A step that a stage could not check (its question got no usable answer).
    NotChecked {
        /// The stage.
        stage: Stage,
        /// The plan step, from 1.
        step: usize,
        /// The version whose plan it is.
        version: usize,
        /// Why.
        reason: String,
    },
}
