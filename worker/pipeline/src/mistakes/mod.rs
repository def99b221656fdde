//! The built-in provider's simulated-mistakes mode: its first draft carries one seeded
//! VLM-typical mistake ([`crate::mistakes::mutation`]; a direct plan, one of [`crate::mistakes::plan_mistakes`],
//! which no loop corrects). A correction sees what a model would, the current files, the
//! feedback text and the demonstration, and keeps no copy of what the mistake removed: it
//! derives again, from the demonstration, only the parts the feedback names
//! ([`repair`]: the part a diagnostic points into, a named action or predicate, named
//! initial-state atoms, the goal), and returns the files otherwise unchanged, so a repair
//! succeeds exactly when the feedback localises the fault. Every output says it is
//! simulated: the label, and a sentence before the PDDL of every draft and correction, so
//! the run record shows what was injected and what was derived again.

pub mod mutation;
pub mod plan_mistakes;
pub mod repair;

use std::sync::{Arc, Mutex, PoisonError};

use vlm::{BoxFuture, ToolSet};

use crate::providers::builtin::BuiltinProvider;
use crate::providers::{Context, Provider, ProviderError, Reply};
use crate::question::Question;
use crate::reply::{PddlPair, extract_pddl};
use crate::run::stage::Stage;
use mutation::{Mutation, Operator};

/// The built-in provider with injected mistakes.
#[derive(Debug)]
pub struct MistakesProvider {
    /// The provider whose drafts are made wrong, from whose drafts corrections derive the
    /// parts the feedback names, and which answers the cross-checks: the default
    /// (recognising) built-in provider, or the oracle, as its label says.
    pub inner: Arc<BuiltinProvider>,
    /// Chooses the operator (unless forced) and its target.
    pub seed: u64,
    /// The operator every draft gets, if forced.
    pub operator: Option<Operator>,
    state: Mutex<State>,
}

#[derive(Debug, Default)]
struct State {
    /// Every mutation injected, in order (for the label and the study; corrections do not
    /// read it).
    injected: Vec<Mutation>,
}

/// Whether `text` leaves a `(` open (`;` comments skipped).
fn unbalanced(text: &str) -> bool {
    let mut depth = 0i64;
    for line in text.lines() {
        let code = line.split(';').next().unwrap_or("");
        for c in code.chars() {
            match c {
                '(' => depth += 1,
                ')' => depth -= 1,
                _ => {}
            }
        }
    }
    depth != 0
}

/// The files as fenced PDDL. A file with a missing `)` goes last and unfenced, so that the
/// reply parser, which keeps an unclosed form to the end of the text, reads it exactly.
fn fence(files: &PddlPair) -> String {
    let (d, p) = (files.domain.as_str(), files.problem.as_str());
    match (unbalanced(d), unbalanced(p)) {
        (true, false) => format!("```pddl\n{p}\n```\n\n```pddl\n{d}"),
        (false, true) => format!("```pddl\n{d}\n```\n\n```pddl\n{p}"),
        _ => format!("```pddl\n{d}\n```\n\n```pddl\n{p}\n```\n"),
    }
}

impl MistakesProvider {
    /// A provider whose drafts get one mistake, its operator and target chosen by `seed`
    /// among the operators that apply, wrapping `inner` (shared, so that runs over one demo
    /// recognise its steps once).
    pub fn new(seed: u64, inner: Arc<BuiltinProvider>) -> MistakesProvider {
        MistakesProvider { inner, seed, operator: None, state: Mutex::default() }
    }

    /// A provider whose drafts always get a mistake of kind `op` (target chosen by `seed`);
    /// a draft `op` does not apply to is left as it is.
    pub fn with_operator(seed: u64, op: Operator, inner: Arc<BuiltinProvider>) -> MistakesProvider {
        MistakesProvider { operator: Some(op), ..MistakesProvider::new(seed, inner) }
    }

    /// Every mutation injected so far, in order.
    pub fn injected(&self) -> Vec<Mutation> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner).injected.clone()
    }

    /// Injects a mistake into the built-in draft `text`; the reply says which.
    fn draft(&self, text: &str) -> String {
        let Ok(files) = extract_pddl(text, None) else { return text.to_string() };
        let seed = self.seed;
        let chosen = match self.operator {
            Some(op) => mutation::apply(op, &files, seed),
            None => {
                let all: Vec<(PddlPair, Mutation)> = Operator::ALL
                    .into_iter()
                    .filter_map(|op| mutation::apply(op, &files, seed))
                    .collect();
                let k = scene::seeded_index(seed, 0, all.len());
                all.into_iter().nth(k)
            }
        };
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        match chosen {
            Some((mutated, m)) => {
                let note = format!(
                    "Simulated mistake (seed {seed}, `{}`): {}. The built-in provider made this draft wrong on purpose; it repairs only what the pipeline's feedback names, derived again from the demonstration.",
                    m.operator, m.description
                );
                state.injected.push(m);
                format!("{note}\n\n{}", fence(&mutated))
            }
            None => {
                let what = self.operator.map_or("no operator applies".to_string(), |op| {
                    format!("`{op}` does not apply")
                });
                format!(
                    "Simulated mistakes (seed {seed}): {what} to this draft, so it is the built-in provider's draft unchanged.\n\n{}",
                    fence(&files)
                )
            }
        }
    }

    /// Makes one seeded mistake in the built-in direct plan `text`; the reply says which.
    fn direct_plan(&self, text: &str, actions: &[String]) -> String {
        let plan = crate::reply::parse_direct_plan(text, actions);
        let seed = self.seed;
        match plan_mistakes::seeded(&plan, seed) {
            Some((wrong, m)) => format!(
                "Simulated mistake (seed {seed}, `{}`): {}. The built-in provider made this plan wrong on purpose; a direct plan gets no feedback, so it stays wrong.\n\n```plan\n{}\n```\n",
                m.operator.name(),
                m.description,
                wrong.join("\n")
            ),
            None => format!(
                "Simulated mistakes (seed {seed}): no plan mistake applies to this plan, so it is the built-in provider's plan unchanged.\n\n{text}"
            ),
        }
    }

    /// A correction from `feedback` alone: the parts of `files` it names, derived again
    /// from `reference` (the built-in provider's draft from the demonstration).
    fn correct(check: Stage, files: &PddlPair, feedback: &str, reference: &PddlPair) -> String {
        let named = repair::localise(check, feedback, files, reference);
        let (repaired, done) = repair::rederive(files, reference, &named);
        let what = check.describe();
        if named.is_empty() {
            format!(
                "Simulated correction: the {what} feedback names no part of the files (no action, predicate, initial-state atom, goal or position), so they are returned unchanged.\n\n{}",
                fence(files)
            )
        } else if done.is_empty() {
            let parts: Vec<String> = named
                .parts
                .iter()
                .map(ToString::to_string)
                .chain(named.init_atoms.iter().map(|a| format!("the initial-state atom {a}")))
                .collect();
            format!(
                "Simulated correction: the {what} feedback names {}; derived again from the demonstration they are as they were, so the files are returned unchanged.\n\n{}",
                parts.join(", "),
                fence(files)
            )
        } else {
            format!(
                "Simulated correction: from the {what} feedback, {} (from the demonstration).\n\n{}",
                done.join("; "),
                fence(&repaired)
            )
        }
    }
}

impl Provider for MistakesProvider {
    fn label(&self) -> String {
        let forced = self.operator.map(|op| format!(", operator {op}")).unwrap_or_default();
        let (who, drafts) = if self.inner.is_oracle() {
            ("the oracle", "drafts from the demo's annotated action segments, grading data")
        } else {
            (
                "builtin",
                "drafts from the steps it recognises by executing candidate steps with the robot's action library",
            )
        };
        format!(
            "builtin-mistakes ({who} with simulated mistakes, seed {}{forced}: {drafts}, with injected VLM-typical mistakes; a correction derives again only the parts the pipeline's feedback names)",
            self.seed
        )
    }

    fn ask<'a>(
        &'a self,
        question: &'a Question,
        tools: &'a mut dyn ToolSet,
        context: Context<'a>,
    ) -> BoxFuture<'a, Result<Reply, ProviderError>> {
        match question {
            Question::Generate { .. } => {
                let inner = self.inner.ask(question, tools, context);
                Box::pin(async move {
                    let reply = inner.await?;
                    Ok(Reply { text: self.draft(&reply.text), ..reply })
                })
            }
            Question::Correct { task, check, domain, problem, feedback, .. } => {
                let files = PddlPair { domain: domain.clone(), problem: problem.clone() };
                // The parts the feedback names are derived again as the built-in provider
                // drafts them from the demonstration.
                let draft = Question::Generate {
                    task: task.clone(),
                    keyframes: Vec::new(),
                    previous_error: None,
                };
                Box::pin(async move {
                    let reference = self.inner.ask(&draft, tools, context).await?;
                    let reference = extract_pddl(&reference.text, None).map_err(|e| {
                        ProviderError::Unsupported(format!("the built-in draft is unusable: {e}"))
                    })?;
                    let text = Self::correct(*check, &files, &feedback.text(), &reference);
                    Ok(Reply { text, ..Reply::default() })
                })
            }
            Question::DirectPlan { task, .. } => {
                let inner = self.inner.ask(question, tools, context);
                let actions = task.actions.clone();
                Box::pin(async move {
                    let reply = inner.await?;
                    Ok(Reply { text: self.direct_plan(&reply.text, &actions), ..reply })
                })
            }
            _ => self.inner.ask(question, tools, context),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOMAIN: &str = "(define (domain d) (:predicates (p)))";
    const PROBLEM: &str = "(define (problem x) (:domain d) (:init) (:goal (p)))";

    #[test]
    fn a_file_with_a_missing_paren_is_read_back_exactly() {
        for files in [
            PddlPair { domain: DOMAIN.into(), problem: PROBLEM.into() },
            PddlPair { domain: DOMAIN.replacen(')', "", 2), problem: PROBLEM.into() },
            PddlPair { domain: DOMAIN.into(), problem: PROBLEM.replacen("))", ")", 1) },
        ] {
            assert_eq!(extract_pddl(&fence(&files), None), Ok(files));
        }
    }
}
