//! What the inducer returns: the PDDL texts and the explanations behind them (segments per
//! action, learned preconditions and effects, what was dropped and why, memory atoms).

use serde::Serialize;

/// One annotated segment an action was learned from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SegmentUse {
    /// The annotated step, from 1.
    pub step: usize,
    /// The step as written.
    pub text: String,
    /// Its sample range (inclusive).
    pub samples: [usize; 2],
    /// Its time range, seconds.
    pub t_s: [f64; 2],
}

/// One learned action, explained.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LearnedAction {
    /// Its name.
    pub name: String,
    /// Its parameters, `?i - item`.
    pub parameters: Vec<String>,
    /// The segments it was learned from.
    pub segments: Vec<SegmentUse>,
    /// Its preconditions (true in the state before every segment), as PDDL.
    pub preconditions: Vec<String>,
    /// Its effects (what every segment changed), as PDDL.
    pub effects: Vec<String>,
    /// Preconditions left out because the vocabulary implies them from the others.
    pub implied_preconditions: Vec<String>,
    /// Preconditions dropped because the model's replay of the demonstration contradicts
    /// them (the model could not express some change that made them true), with the step.
    pub dropped_preconditions: Vec<String>,
    /// Observed changes across its segments that no learned effect explains.
    pub unexplained_changes: Vec<String>,
}

/// A demonstrated step the goal does not witness by its final state, and what was done.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MemoryNote {
    /// The memory atom, `(done_inspect dipstick)`.
    pub atom: String,
    /// The annotated steps (from 1) it stands for.
    pub steps: Vec<usize>,
    /// Whether the goal asks for it.
    pub in_goal: bool,
    /// Why (or why not).
    pub reason: String,
}

/// A PDDL object and its type.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ObjectInfo {
    /// Its name.
    pub name: String,
    /// Its type.
    pub ty: String,
}

/// The induced PDDL and its explanation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Induced {
    /// The domain file's text.
    pub domain: String,
    /// The problem file's text.
    pub problem: String,
    /// The objects.
    pub objects: Vec<ObjectInfo>,
    /// The learned actions, in order of first occurrence.
    pub actions: Vec<LearnedAction>,
    /// Steps the final state does not witness, and their memory atoms.
    pub memory: Vec<MemoryNote>,
    /// The initial state's atoms.
    pub init: Vec<String>,
    /// The goal's literals.
    pub goal: Vec<String>,
    /// Actions of the task's library that the demonstration never shows (so not learned).
    pub unlearned_actions: Vec<String>,
    /// Anything else worth knowing.
    pub notes: Vec<String>,
}
