//! The demonstration's action-segment annotations (`source.steps` in demo.json, given apart
//! from the demo as [`Annotations`]): each step's action, its arguments and its sample range,
//! validated.

use demo::{Annotations, Demo};
use sim::Step;

use crate::entity::is_pddl_name;
use crate::error::InduceError;

/// One annotated step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Occurrence {
    /// Its position among the annotations, from 0.
    pub step: usize,
    /// The step as written.
    pub text: String,
    /// The action's name (lower case).
    pub action: String,
    /// The arguments (lower case).
    pub args: Vec<String>,
    /// Its first sample.
    pub start: usize,
    /// Its last sample.
    pub end: usize,
}

/// Every name the annotations use as an argument, in order of first use (steps that do not
/// parse are skipped: [`occurrences`] reports them).
pub(crate) fn step_names(annotations: &Annotations) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for s in &annotations.steps {
        let Ok(step) = Step::parse_lowercase(&s.step) else { continue };
        for a in step.args {
            if !names.contains(&a) {
                names.push(a);
            }
        }
    }
    names
}

/// The annotated steps of `demo`, in sample order.
pub(crate) fn occurrences(
    demo: &Demo,
    annotations: &Annotations,
) -> Result<Vec<Occurrence>, InduceError> {
    let spans = &annotations.steps;
    if spans.is_empty() {
        return Err(InduceError::NoAnnotations);
    }
    let len = demo.trajectory.len();
    if len == 0 {
        return Err(InduceError::EmptyTrajectory);
    }
    let mut out: Vec<Occurrence> = Vec::with_capacity(spans.len());
    for (k, s) in spans.iter().enumerate() {
        let Ok(step) = Step::parse_lowercase(&s.step) else {
            return Err(InduceError::BadStep { step: k + 1, text: s.step.clone() });
        };
        for name in std::iter::once(&step.name).chain(&step.args) {
            if !is_pddl_name(name) {
                return Err(InduceError::BadName { step: k + 1, name: name.clone() });
            }
        }
        if s.start > s.end || s.end >= len {
            return Err(InduceError::BadRange {
                step: k + 1,
                text: s.step.clone(),
                start: s.start,
                end: s.end,
                len,
            });
        }
        if let Some(first) = out.iter().find(|o| o.action == step.name)
            && first.args.len() != step.args.len()
        {
            return Err(InduceError::InconsistentArity {
                action: step.name.clone(),
                first: first.args.len(),
                step: k + 1,
                other: step.args.len(),
            });
        }
        out.push(Occurrence {
            step: k,
            text: s.step.clone(),
            action: step.name,
            args: step.args,
            start: s.start,
            end: s.end,
        });
    }
    out.sort_by_key(|o| (o.start, o.step));
    Ok(out)
}
