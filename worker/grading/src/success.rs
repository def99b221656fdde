//! Success criteria: facts that must hold in order at some times, and at the end. The
//! ground truth for whether a plan did the demonstrated task (the paper's metric C).

use scene::SceneSpec;
use serde::{Deserialize, Serialize};

use sim::Sample;

use crate::facts::{FactError, holds};

/// A task's success criteria.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Criteria {
    /// Groups of facts that must each hold together at some instant, in this order
    /// (instants may coincide).
    #[serde(default)]
    pub sequence: Vec<Vec<String>>,
    /// Facts that must each hold at some instant, in any order.
    #[serde(default)]
    pub ever: Vec<String>,
    /// Facts that must hold at the end.
    #[serde(default)]
    pub finally: Vec<String>,
}

/// How each criterion fared.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuccessReport {
    /// Whether every criterion is met.
    pub success: bool,
    /// Each criterion in words, whether it is met, and (for sequence groups) when.
    pub checks: Vec<Check>,
}

/// One criterion's outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// The criterion.
    pub criterion: String,
    /// Whether it is met.
    pub met: bool,
    /// The sample at which it was first met (sequence groups).
    pub at_sample: Option<usize>,
}

impl Criteria {
    /// Evaluates the criteria on a state history.
    pub fn evaluate(
        &self,
        scene: &SceneSpec,
        history: &[Sample],
    ) -> Result<SuccessReport, FactError> {
        let mut checks = Vec::new();
        let mut from = 0;
        let mut broken = false;
        for group in &self.sequence {
            let text = format!("at some point after the previous: {}", group.join(" and "));
            let mut found = None;
            if !broken {
                for (k, s) in history.iter().enumerate().skip(from) {
                    let mut all = true;
                    for f in group {
                        all &= holds(scene, s, f)?;
                    }
                    if all {
                        found = Some(k);
                        break;
                    }
                }
            }
            match found {
                Some(k) => from = k,
                None => broken = true,
            }
            checks.push(Check { criterion: text, met: found.is_some(), at_sample: found });
        }
        for f in &self.ever {
            let mut found = None;
            for (k, s) in history.iter().enumerate() {
                if holds(scene, s, f)? {
                    found = Some(k);
                    break;
                }
            }
            checks.push(Check {
                criterion: format!("at some point: {f}"),
                met: found.is_some(),
                at_sample: found,
            });
        }
        if let Some(last) = history.last() {
            for f in &self.finally {
                checks.push(Check {
                    criterion: format!("at the end: {f}"),
                    met: holds(scene, last, f)?,
                    at_sample: None,
                });
            }
        }
        Ok(SuccessReport { success: checks.iter().all(|c| c.met) && !history.is_empty(), checks })
    }
}
