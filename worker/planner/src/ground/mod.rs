//! Grounding: from a checked domain and problem to a [`Task`](crate::task::Task).
//!
//! Lowering ([`lifted`]) numbers objects, types and variables and puts conditions in negation
//! normal form; relaxed reachability ([`reach`]) finds the action instances and atoms that
//! can occur at all; instantiation ([`instantiate`]) builds operators from them, evaluating
//! static atoms and expanding quantifiers. Both enumerate assignments of objects to typed
//! variables with one loop ([`bindings`]).

mod bindings;
mod instantiate;
mod lifted;
mod reach;
mod relevance;

use pddl::diagnostic::{Diagnostic, DiagnosticKind, FileRole, Location};
use pddl::span::LineIndex;
use pddl::{Domain, Problem, Span};

use crate::task::Task;

/// Why a task could not be grounded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GroundError {
    /// The input uses a feature the planner does not support.
    Unsupported {
        /// The feature, in words.
        feature: String,
        /// Which file.
        file: FileRole,
        /// Where.
        span: Span,
    },
    /// An action cost that is not a non-negative whole number, or has no value.
    InvalidCost {
        /// What is wrong.
        message: String,
        /// The cost expression in the domain.
        span: Span,
    },
    /// The caller's limit (time, cancellation) stopped grounding.
    Limit(crate::search::LimitKind),
    /// Grounding would be too large (for its own bounds, or the caller's memory limit).
    TooLarge {
        /// What blew up.
        what: String,
    },
    /// A name that does not resolve (the input was not checked first).
    Unresolved {
        /// What.
        what: String,
        /// Which file.
        file: FileRole,
        /// Where.
        span: Span,
    },
}

impl std::fmt::Display for GroundError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GroundError::Unsupported { feature, .. } => {
                write!(f, "the planner does not support {feature}")
            }
            GroundError::InvalidCost { message, .. } => write!(f, "invalid action cost: {message}"),
            GroundError::TooLarge { what } => write!(f, "the task is too large to ground: {what}"),
            GroundError::Limit(kind) => write!(f, "grounding stopped: {kind:?} limit"),
            GroundError::Unresolved { what, .. } => {
                write!(f, "{what} cannot be resolved (check the input first)")
            }
        }
    }
}

impl std::error::Error for GroundError {}

impl GroundError {
    /// The error as a diagnostic, located in `text` (the file it points into) if it has a
    /// place.
    pub fn to_diagnostic(&self, domain_text: &str, problem_text: &str) -> Diagnostic {
        let (file, span) = match self {
            GroundError::Unsupported { file, span, .. }
            | GroundError::Unresolved { file, span, .. } => (*file, *span),
            _ => (FileRole::Problem, Span::at(0)),
        };
        let text = if file == FileRole::Domain { domain_text } else { problem_text };
        let loc = Location::new(file, &LineIndex::new(text), span);
        Diagnostic::error(DiagnosticKind::UnsupportedConstruct, loc, self.to_string())
    }
}

/// Grounds a task. The domain and problem should have been checked without errors.
pub fn ground(domain: &Domain, problem: &Problem) -> Result<Task, GroundError> {
    ground_with(domain, problem, &mut crate::search::Unlimited, None)
}

/// Grounds a task within the caller's limits: `control` is consulted every few thousand
/// facts and bindings (a time limit or a cancel ends grounding with
/// [`GroundError::Limit`]), and when `max_memory_bytes` is given, grounding stops as soon
/// as its estimate of its own tables passes it, with the estimate in the message
/// ([`GroundError::TooLarge`]).
pub fn ground_with(
    domain: &Domain,
    problem: &Problem,
    control: &mut dyn crate::search::Control,
    max_memory_bytes: Option<u64>,
) -> Result<Task, GroundError> {
    let lifted = lifted::lower(domain, problem)?;
    let mut guard = GroundGuard { control, ticks: 0, max_memory_bytes };
    let reach = reach::reachable(&lifted, &mut guard)?;
    let mut task = instantiate::instantiate(&lifted, &reach, &mut guard)?;
    if !task.has_axioms() {
        // (With derived predicates, relevance would have to follow the rules too.)
        relevance::prune_irrelevant(&mut task);
    }
    sort_operators(&mut task);
    Ok(task)
}

/// The caller's limits during grounding.
pub(crate) struct GroundGuard<'a> {
    control: &'a mut dyn crate::search::Control,
    ticks: u64,
    max_memory_bytes: Option<u64>,
}

/// Bytes a reachable fact or action instance costs in grounding's tables, roughly (the
/// atom, its hash-map entries, its per-argument index entries).
const BYTES_PER_ITEM: u64 = 160;
/// How many steps between two consultations of the caller's control.
const TICKS_PER_CHECK: u64 = 4096;

impl GroundGuard<'_> {
    /// Counts one step: true every [`TICKS_PER_CHECK`] steps, when the limits are due.
    fn due(&mut self) -> bool {
        self.ticks += 1;
        self.ticks.is_multiple_of(TICKS_PER_CHECK)
    }

    /// Counts one step; every [`TICKS_PER_CHECK`] steps, consults the limits.
    pub(crate) fn tick(&mut self, facts: usize, instances: usize) -> Result<(), GroundError> {
        if self.due() { self.check(facts, instances) } else { Ok(()) }
    }

    /// Counts one step of a phase whose tables take about `bytes`; every
    /// [`TICKS_PER_CHECK`] steps, consults the limits (`phase` says where, in the message).
    pub(crate) fn tick_bytes(
        &mut self,
        bytes: u64,
        phase: impl FnOnce() -> String,
    ) -> Result<(), GroundError> {
        if !self.due() {
            return Ok(());
        }
        self.consult(bytes, |mib, max| {
            format!(
                "{}, its tables take about {mib} MiB, more than the memory limit of {max} MiB",
                phase()
            )
        })
    }

    /// Consults the limits now.
    pub(crate) fn check(&mut self, facts: usize, instances: usize) -> Result<(), GroundError> {
        let estimate = (facts as u64 + instances as u64) * BYTES_PER_ITEM;
        self.consult(estimate, |mib, max| {
            format!(
                "after {facts} reachable facts and {instances} action instances its tables take about {mib} MiB, more than the memory limit of {max} MiB, and reachability is not done"
            )
        })
    }

    /// The caller's control, then the memory limit against tables of about `bytes`;
    /// `what(MiB, limit MiB)` words the second.
    fn consult(
        &mut self,
        bytes: u64,
        what: impl FnOnce(u64, u64) -> String,
    ) -> Result<(), GroundError> {
        if let Some(kind) = self.control.check() {
            return Err(GroundError::Limit(kind));
        }
        match self.max_memory_bytes {
            Some(max) if bytes > max => {
                Err(GroundError::TooLarge { what: what(bytes >> 20, max >> 20) })
            }
            _ => Ok(()),
        }
    }
}

/// Orders operators by name, as Fast Downward's translator outputs them (a canonical order
/// that does not depend on how grounding discovered them).
fn sort_operators(task: &mut Task) {
    let mut keyed: Vec<(String, crate::task::Operator)> = task
        .ops
        .drain(..)
        .enumerate()
        .map(|(i, op)| (task_op_key(&task.actions, &task.objects, &op, i), op))
        .collect();
    keyed.sort_by(|a, b| a.0.cmp(&b.0));
    task.ops = keyed.into_iter().map(|(_, op)| op).collect();
}

fn task_op_key(
    actions: &[String],
    objects: &[String],
    op: &crate::task::Operator,
    i: usize,
) -> String {
    if op.artificial {
        return format!("~{i:08}");
    }
    let mut s = actions[op.action as usize].clone();
    for &a in &op.args {
        s.push(' ');
        s.push_str(&objects[a as usize]);
    }
    s
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
mod tests {
    use super::*;
    use crate::search::LimitKind;

    /// One action with no parameters whose precondition quantifies over `n`³ bindings:
    /// reachability is one instance, the expansion is in instantiation.
    fn quantified(n: usize) -> (Domain, Problem) {
        let domain = "(define (domain q) (:requirements :typing :universal-preconditions)
            (:types obj) (:predicates (p ?a ?b ?c - obj) (done))
            (:action go :parameters ()
              :precondition (forall (?a ?b ?c - obj) (not (p ?a ?b ?c)))
              :effect (done)))";
        let objects: Vec<String> = (0..n).map(|k| format!("o{k}")).collect();
        let problem = format!(
            "(define (problem q1) (:domain q) (:objects {} - obj) (:init) (:goal (done)))",
            objects.join(" ")
        );
        let a = pddl::analyze(pddl::Input { domain, problem: Some(&problem), plan: None });
        assert!(!a.has_errors(), "{:?}", a.diagnostics);
        (a.domain, a.problem.expect("a problem"))
    }

    #[test]
    fn quantifier_expansion_consults_the_callers_control() {
        let (domain, problem) = quantified(200);
        let mut checks = 0;
        let mut stop_at_the_second = || {
            checks += 1;
            (checks > 1).then_some(LimitKind::Time)
        };
        let stopped = ground_with(&domain, &problem, &mut stop_at_the_second, None);
        assert!(matches!(stopped, Err(GroundError::Limit(LimitKind::Time))), "{stopped:?}");
        // A memory limit is held there too, with the phase in the message.
        let tight = ground_with(&domain, &problem, &mut crate::search::Unlimited, Some(64 << 10));
        let Err(GroundError::TooLarge { what }) = tight else { panic!("{tight:?}") };
        assert!(what.starts_with("while its operators are instantiated, its tables take about 0 MiB, more than the memory limit of 0 MiB"), "{what}");
        // Unlimited, a small one grounds to its one operator.
        let (domain, problem) = quantified(4);
        assert_eq!(ground(&domain, &problem).unwrap().ops.len(), 1);
    }
}
