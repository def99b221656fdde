//! VLM-typical mistakes in a direct plan (the VLM-PLAN baselines), for the simulated-
//! mistakes mode: a step left out, two adjacent steps in the wrong order, a step on the
//! wrong object. Seeded and pure; the mistakes provider applies one to the built-in
//! provider's answer, as it applies one [`crate::mistakes::mutation`] to each PDDL draft. A direct plan
//! has no correction loop, so the mistake stays.

use pddl::GroundAtom;
use serde::{Deserialize, Serialize};

use scene::seeded_index;

/// A kind of plan mistake.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanOperator {
    /// One step is left out.
    DropStep,
    /// Two adjacent, different steps are swapped.
    SwapSteps,
    /// One argument of a step names another object of the plan.
    WrongObject,
}

impl PlanOperator {
    /// Every operator.
    pub const ALL: [PlanOperator; 3] =
        [PlanOperator::DropStep, PlanOperator::SwapSteps, PlanOperator::WrongObject];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            PlanOperator::DropStep => "drop_step",
            PlanOperator::SwapSteps => "swap_steps",
            PlanOperator::WrongObject => "wrong_object",
        }
    }
}

/// A mistake made in a plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanMistake {
    /// Its kind.
    pub operator: PlanOperator,
    /// What was changed, in words (steps written without parentheses, so that a reply
    /// holding this sentence still parses to the mistaken plan).
    pub description: String,
}

/// `(name a b)` as `name a b`.
fn bare(step: &GroundAtom) -> String {
    step.words().collect::<Vec<_>>().join(" ")
}

/// `plan` with one mistake of kind `op` (its place chosen by `seed`), or `None` if `op`
/// cannot apply (a plan too short, no two different adjacent steps, a single object, or a
/// step that is not `(name arg ...)`: the direct-plan reader writes every step so).
pub fn apply(op: PlanOperator, plan: &[String], seed: u64) -> Option<(Vec<String>, PlanMistake)> {
    let steps: Vec<GroundAtom> =
        plan.iter().map(|s| GroundAtom::parse(s)).collect::<Result<_, _>>().ok()?;
    let salt = op as u64 + 1;
    match op {
        PlanOperator::DropStep => {
            if plan.len() < 2 {
                return None;
            }
            let k = seeded_index(seed, salt, plan.len());
            let mut out = plan.to_vec();
            out.remove(k);
            let description = format!("step {} `{}` left out", k + 1, bare(&steps[k]));
            Some((out, PlanMistake { operator: op, description }))
        }
        PlanOperator::SwapSteps => {
            let places: Vec<usize> =
                (0..plan.len().saturating_sub(1)).filter(|&k| steps[k] != steps[k + 1]).collect();
            if places.is_empty() {
                return None;
            }
            let k = places[seeded_index(seed, salt, places.len())];
            let mut out = plan.to_vec();
            out.swap(k, k + 1);
            let description = format!(
                "steps {} and {} swapped (`{}` now after `{}`)",
                k + 1,
                k + 2,
                bare(&steps[k]),
                bare(&steps[k + 1])
            );
            Some((out, PlanMistake { operator: op, description }))
        }
        PlanOperator::WrongObject => {
            let mut objects: Vec<String> = steps.iter().flat_map(|s| s.args.clone()).collect();
            objects.sort();
            objects.dedup();
            // (step, argument) places whose argument has another object to become.
            let places: Vec<(usize, usize)> = steps
                .iter()
                .enumerate()
                .flat_map(|(k, s)| (0..s.args.len()).map(move |a| (k, a)))
                .collect();
            if places.is_empty() || objects.len() < 2 {
                return None;
            }
            let (k, a) = places[seeded_index(seed, salt, places.len())];
            let mut step = steps[k].clone();
            let others: Vec<&String> = objects.iter().filter(|o| **o != step.args[a]).collect();
            let new = others[seeded_index(seed, salt + 7, others.len())].clone();
            let description = format!(
                "step {} `{}` has `{new}` in place of `{}`",
                k + 1,
                bare(&step),
                step.args[a]
            );
            step.args[a] = new;
            let mut out = plan.to_vec();
            out[k] = step.to_string();
            Some((out, PlanMistake { operator: op, description }))
        }
    }
}

/// One mistake, its kind chosen by `seed` among those that apply.
pub fn seeded(plan: &[String], seed: u64) -> Option<(Vec<String>, PlanMistake)> {
    let all: Vec<(Vec<String>, PlanMistake)> =
        PlanOperator::ALL.into_iter().filter_map(|op| apply(op, plan, seed)).collect();
    let k = seeded_index(seed, 11, all.len());
    all.into_iter().nth(k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Vec<String> {
        ["(move_to cap)", "(grasp cap)", "(unscrew cap)", "(place cap side_table)"]
            .map(String::from)
            .to_vec()
    }

    #[test]
    fn each_operator_makes_the_mistake_it_names() {
        for seed in 0..20 {
            let (p, m) = apply(PlanOperator::DropStep, &plan(), seed).unwrap();
            assert_eq!(p.len(), 3);
            assert!(m.description.contains("left out") && !m.description.contains('('));
            let (p, m) = apply(PlanOperator::SwapSteps, &plan(), seed).unwrap();
            let mut sorted = p.clone();
            sorted.sort();
            let mut original = plan();
            original.sort();
            assert_eq!(sorted, original);
            assert_ne!(p, plan(), "{m:?}");
            let (p, m) = apply(PlanOperator::WrongObject, &plan(), seed).unwrap();
            let changed: Vec<_> = p.iter().zip(plan()).filter(|(a, b)| *a != b).collect();
            assert_eq!(changed.len(), 1, "{m:?}");
            assert!(changed[0].0.contains("side_table") || changed[0].0.contains("cap"));
        }
        assert_eq!(apply(PlanOperator::DropStep, &plan()[..1], 0), None);
        let same = vec!["(grasp cap)".to_string(), "(grasp cap)".to_string()];
        assert_eq!(apply(PlanOperator::SwapSteps, &same, 0), None);
        assert_eq!(apply(PlanOperator::WrongObject, &same, 0), None);
    }

    #[test]
    fn the_seed_decides_and_every_operator_is_drawn() {
        assert_eq!(seeded(&plan(), 3), seeded(&plan(), 3));
        let drawn: std::collections::BTreeSet<&str> =
            (0..40).map(|s| seeded(&plan(), s).unwrap().1.operator.name()).collect();
        assert_eq!(drawn.len(), 3, "{drawn:?}");
    }
}
