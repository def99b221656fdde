//! The PDDL-ART pipeline (the paper's Algorithm 1): from a demonstration, a task description
//! and action names to a domain and problem that are checked and corrected at the syntactic,
//! semantic and execution levels.
//!
//! [`run()`] drives it over any [`Provider`] (a VLM through the proxy, the built-in offline
//! provider, [`ScriptedProvider`] test data, a [`ReplayProvider`]): PDDLGen's draft
//! ([`Question::Generate`]), then the [`checks`]: syntax, planning feasibility (no plan or
//! the empty plan is an error), the initial-state and plan-vs-task cross-checks, execution
//! through Λ and per-action cross-validation (DTW segments, predicates on demo and execution
//! frames, with the proximity and temporal tools). Each failed check gets at most
//! `rounds_per_check` minimal corrections, asked with its typed [`Feedback`]; every version
//! is kept with its diff. The [`Event`]s are the [`RunRecord`].
//!
//! The modules are grouped by role: [`checks`] (what each stage checks, and the feedback a
//! failed check gives), [`providers`] (who answers), [`run`] (the runner, its stages, its
//! events and record), [`baselines`] (NL2PLAN), [`mistakes`] (the simulated-mistakes mode),
//! and [`question`] and [`reply`] (what is asked, and reading what is answered).
//!
//! **API boundary.** Values in, values out; no I/O, clock or threads. Frames are referenced
//! ([`FrameRef`]) and resolved by the caller's [`FrameSource`] (execution frames are
//! rendered at the edge). Cancellable through a [`CancelToken`] between any two steps; a
//! host with an event loop gets its turns through a [`Pause`] ([`run_pausing`]).

pub mod baselines;
pub mod checks;
pub mod mistakes;
pub mod providers;
pub mod question;
pub mod reply;
pub mod run;

pub use checks::feedback::Feedback;
pub use mistakes::MistakesProvider;
pub use providers::builtin::BuiltinProvider;
pub use providers::replay::ReplayProvider;
pub use providers::scripted::ScriptedProvider;
pub use providers::vlm::VlmProvider;
pub use providers::{Context, FrameSource, NoFrames, Provider, ProviderError, Reply};
pub use question::{FrameRef, Question, TaskText};
pub use reply::PddlPair;
pub use run::cancel::CancelToken;
pub use run::event::Event;
pub use run::pause::{NoPause, Pause};
pub use run::record::{Method, ModelFailure, RunRecord};
pub use run::stage::Stage;
pub use run::{Config, Input, run, run_pausing};
