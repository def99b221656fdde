//! The built-in provider's simulated-mistakes mode: its first draft carries one seeded
//! VLM-typical mistake ([`crate::mistakes::mutation`]; a direct plan, one of [`crate::mistakes::plan_mistakes`],
//! which no loop corrects), and it repairs the mistake only when the
//! pipeline's feedback points at it (a diagnostic naming the misspelt predicate, the
//! planner's verdict, the failed step, the mismatching atoms); otherwise its "correction"
//! returns the files unchanged, as a model that misreads the feedback would. Every output
//! says it is simulated: the label, and a sentence before the PDDL of every draft and
//! correction, so the run record shows what was injected and what was undone.

pub mod mutation;
pub mod plan_mistakes;

use std::sync::{Mutex, PoisonError};

use demo::Annotations;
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
    /// The provider whose drafts are made wrong and which answers the cross-checks.
    pub inner: BuiltinProvider,
    /// Chooses the operator (unless forced) and its target.
    pub seed: u64,
    /// The operator every draft gets, if forced.
    pub operator: Option<Operator>,
    state: Mutex<State>,
}

#[derive(Debug, Default)]
struct State {
    /// Every mutation injected, in order.
    injected: Vec<Mutation>,
    /// Those not yet undone.
    pending: Vec<Mutation>,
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
    /// among the operators that apply; the built-in provider it wraps learns from
    /// `annotations` ([`BuiltinProvider::new`]).
    pub fn new(seed: u64, annotations: Annotations) -> MistakesProvider {
        MistakesProvider {
            inner: BuiltinProvider::oracle(annotations),
            seed,
            operator: None,
            state: Mutex::default(),
        }
    }

    /// A provider whose drafts always get a mistake of kind `op` (target chosen by `seed`);
    /// a draft `op` does not apply to is left as it is.
    pub fn with_operator(seed: u64, op: Operator, annotations: Annotations) -> MistakesProvider {
        MistakesProvider { operator: Some(op), ..MistakesProvider::new(seed, annotations) }
    }

    /// Every mutation injected so far, in order.
    pub fn injected(&self) -> Vec<Mutation> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner).injected.clone()
    }

    /// The injected mutations not yet undone.
    pub fn pending(&self) -> Vec<Mutation> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner).pending.clone()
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
        state.pending.clear();
        match chosen {
            Some((mutated, m)) => {
                let note = format!(
                    "Simulated mistake (seed {seed}, `{}`): {}. The built-in provider made this draft wrong on purpose; it repairs it only if the pipeline's feedback points at the mistake.",
                    m.operator, m.description
                );
                state.injected.push(m.clone());
                state.pending.push(m);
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

    /// A correction from `feedback` alone: the reply text, or `None` when no mistake is
    /// pending (then the built-in provider answers).
    fn correct(&self, check: Stage, files: &PddlPair, feedback: &str) -> Option<String> {
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        if state.pending.is_empty() {
            return None;
        }
        let found = state.pending.iter().position(|m| recognises(m, check, feedback).is_some());
        let Some(k) = found else {
            return Some(format!(
                "Simulated correction: nothing in the {} feedback points at a mistake I recognise, so the files are returned unchanged.\n\n{}",
                check.describe(),
                fence(files)
            ));
        };
        let m = state.pending[k].clone();
        let why = recognises(&m, check, feedback).unwrap_or_default();
        match m.undo(files) {
            Some(repaired) => {
                state.pending.remove(k);
                Some(format!(
                    "Simulated correction: the {} feedback {why}; undid the injected mistake ({}).\n\n{}",
                    check.describe(),
                    m.description,
                    fence(&repaired)
                ))
            }
            None => Some(format!(
                "Simulated correction: the {} feedback {why}, but the files changed since the mistake was made, so they are returned unchanged.\n\n{}",
                check.describe(),
                fence(files)
            )),
        }
    }
}

/// Whether `feedback` names `name` as PDDL or prose would: `(name ...`, `` `name` ``.
fn names(feedback: &str, name: &str) -> bool {
    let name = name.to_ascii_lowercase();
    if name.is_empty() {
        return false;
    }
    [format!("({name} "), format!("({name})"), format!("`{name}`")]
        .iter()
        .any(|p| feedback.contains(p.as_str()))
}

/// Whether `feedback` contains `atom` (one line, any case).
fn contains_atom(feedback: &str, atom: &str) -> bool {
    let atom = atom.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase();
    !atom.is_empty() && feedback.contains(&atom)
}

/// Why `feedback` from `check` points at `m`, in words, or `None`.
pub fn recognises(m: &Mutation, check: Stage, feedback: &str) -> Option<String> {
    let f = feedback.to_ascii_lowercase();
    let unsolvable =
        check == Stage::Feasibility && (f.contains("no plan") || f.contains("unsolvable"));
    let trivial = check == Stage::Feasibility && f.contains("empty plan");
    let action = m.action.as_deref().filter(|a| names(&f, a));
    let related = m.related_actions.iter().find(|a| names(&f, a));
    let predicate = m.predicates.iter().find(|p| names(&f, p));
    // An execution failure is about the step that failed: the first line.
    let failed_step = if check == Stage::Execution { f.lines().next().unwrap_or("") } else { "" };
    let at_failed = |a: &str| names(failed_step, a);
    let failed_action = m
        .action
        .as_deref()
        .filter(|a| at_failed(a))
        .or_else(|| m.related_actions.iter().map(String::as_str).find(|a| at_failed(a)));
    let step_level = matches!(check, Stage::PlanSemantics | Stage::CrossValidation);
    match m.operator {
        Operator::SyntaxSlip => {
            let file = m.edits.first().map_or("", |e| e.file.file_name());
            (check == Stage::Syntax && f.contains("`)`") && f.contains(file))
                .then(|| format!("reports a missing `)` in {file}"))
        }
        Operator::UndeclaredPredicate => {
            let wrong = m.introduced.as_deref()?;
            (check == Stage::Syntax && names(&f, wrong))
                .then(|| format!("names the undeclared predicate `{wrong}`"))
        }
        Operator::WrongArity => {
            let p = predicate?;
            (check == Stage::Syntax).then(|| format!("names the predicate `{p}`"))
        }
        Operator::WrongType => {
            let ty = m.introduced.as_deref().unwrap_or("");
            if check == Stage::Syntax && names(&f, ty) {
                Some(format!("names the type `{ty}`"))
            } else if unsolvable {
                Some(
                    "says the problem is unsolvable, which a wrong parameter type can cause".into(),
                )
            } else {
                failed_action.map(|a| format!("says `{a}` failed on the robot"))
            }
        }
        Operator::DropPrecondition => {
            if let Some(a) = failed_action {
                Some(format!("says the step `{a}` failed on the robot"))
            } else if step_level {
                action
                    .or(related.map(String::as_str))
                    .map(|a| format!("names `{a}`"))
                    .or_else(|| predicate.map(|p| format!("names the predicate `{p}`")))
            } else {
                None
            }
        }
        Operator::DropEffect => {
            if unsolvable {
                Some("says no plan exists, which a missing effect causes".into())
            } else if let Some(a) = failed_action {
                Some(format!("says the step `{a}` failed on the robot"))
            } else if step_level {
                predicate.map(|p| format!("names the predicate `{p}`")).or_else(|| {
                    action.or(related.map(String::as_str)).map(|a| format!("names `{a}`"))
                })
            } else {
                None
            }
        }
        Operator::WrongInitAtom | Operator::MissingInitAtom => {
            let named = m.atoms.iter().chain(m.introduced.iter()).find(|a| contains_atom(&f, a));
            if check == Stage::InitialState && named.is_some() {
                named.map(|a| format!("names the initial-state atom `{a}`"))
            } else if unsolvable {
                Some("says no plan exists, which a wrong initial state causes".into())
            } else {
                None
            }
        }
        Operator::TrivialGoal => {
            if trivial {
                Some("says the goal already holds initially".into())
            } else {
                (check == Stage::PlanSemantics)
                    .then(|| "says the plan does not do the task, so the goal is wrong".into())
            }
        }
        Operator::MissingMemoryPredicate => {
            if trivial {
                Some("says the goal already holds initially, so part of the goal is missing".into())
            } else if step_level {
                related
                    .map(|a| {
                        format!(
                            "says `{a}` is missing from the plan, so the goal does not require it"
                        )
                    })
                    .or_else(|| predicate.map(|p| format!("names the predicate `{p}`")))
            } else {
                None
            }
        }
    }
}

impl Provider for MistakesProvider {
    fn label(&self) -> String {
        let forced = self.operator.map(|op| format!(", operator {op}")).unwrap_or_default();
        format!(
            "builtin-mistakes (the oracle with simulated mistakes, seed {}{forced}: drafts from the demo's annotated action segments, grading data, with injected VLM-typical mistakes, repaired from the pipeline's feedback)",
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
            Question::Correct { check, domain, problem, feedback, .. } => {
                let files = PddlPair { domain: domain.clone(), problem: problem.clone() };
                match self.correct(*check, &files, &feedback.text()) {
                    Some(text) => Box::pin(async move { Ok(Reply { text, ..Reply::default() }) }),
                    None => self.inner.ask(question, tools, context),
                }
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

    #[test]
    fn feedback_is_recognised_only_when_it_points_at_the_mistake() {
        let files = PddlPair { domain: DOMAIN.into(), problem: PROBLEM.into() };
        let Some((_, m)) = mutation::apply(Operator::SyntaxSlip, &files, 0) else {
            panic!("no slip")
        };
        let syntax = "problem.pddl:1:1: error: missing `)`: `(define` opened at 1:1 is not closed";
        assert!(
            recognises(&m, Stage::Syntax, syntax).is_some()
                == m.edits[0].file.file_name().starts_with("problem")
        );
        assert_eq!(recognises(&m, Stage::Feasibility, "The planner found no plan (⊥)"), None);
        let files = PddlPair {
            domain: "(define (domain d) (:predicates (p) (q)))".into(),
            problem: "(define (problem x) (:domain d) (:init (p)) (:goal (q)))".into(),
        };
        let Some((_, m)) = mutation::apply(Operator::TrivialGoal, &files, 0) else {
            panic!("no trivial goal")
        };
        assert!(
            recognises(&m, Stage::Feasibility, "The planner returned the empty plan").is_some()
        );
    }
}
