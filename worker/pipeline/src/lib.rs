//! The PDDL-ART pipeline (the paper's Algorithm 1): from a demonstration, a task description
//! and action names to a domain and problem that are checked and corrected at the syntactic,
//! semantic and execution levels.
//!
//! [`run`] drives it over any [`Provider`] (a VLM through the proxy, the built-in offline
//! provider, [`ScriptedProvider`] test data, a [`ReplayProvider`]): PDDLGen's draft
//! ([`Question::Generate`]), the syntax check ([`syntax`]), planning feasibility
//! ([`feasibility`]: no plan or the empty plan is an error), the initial-state and plan-vs-
//! task cross-checks, execution through Λ ([`execution`]) and per-action cross-validation
//! ([`cross_validation`]: DTW segments, predicates on demo and execution frames, with the
//! [`tools`]). Each failed check gets at most `rounds_per_check` minimal corrections; every
//! version is kept with its diff ([`version`]). The [`Event`]s are the [`RunRecord`].
//!
//! **API boundary.** Values in, values out; no I/O, clock or threads. Frames are referenced
//! ([`FrameRef`]) and resolved by the caller's [`FrameSource`] (execution frames are
//! rendered at the edge). Cancellable through a [`CancelToken`] between any two steps.

pub mod builtin;
pub mod cancel;
pub mod cross_validation;
pub mod event;
pub mod execution;
pub mod feasibility;
pub mod join;
pub mod mistakes;
pub mod mutation;
pub mod nl2plan;
pub mod plan_mistakes;
pub mod provider;
pub mod question;
pub mod ready;
pub mod record;
pub mod replay;
pub mod reply;
pub mod run;
pub mod scripted;
pub mod symbolic;
pub mod syntax;
pub mod tools;
pub mod version;
pub mod vlm_provider;

pub use builtin::BuiltinProvider;
pub use cancel::CancelToken;
pub use event::{Event, Stage};
pub use mistakes::MistakesProvider;
pub use provider::{Context, FrameSource, NoFrames, Provider, ProviderError, Reply};
pub use question::{Check, FrameRef, Question, TaskText};
pub use record::{Method, RunRecord};
pub use replay::ReplayProvider;
pub use reply::PddlPair;
pub use run::{Config, Input, run};
pub use scripted::ScriptedProvider;
pub use vlm_provider::VlmProvider;
