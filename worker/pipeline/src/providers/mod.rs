//! Who answers the pipeline's questions: a provider (a VLM through the proxy, the built-in
//! offline provider, scripted test data, a replayed run). Every provider returns reply text
//! in the stage's contract (fenced PDDL, a JSON verdict), so one lenient parser reads them
//! all and every reply lands in the run record the same way.

pub mod builtin;
pub mod replay;
pub mod scripted;
pub mod vlm;

use ::vlm::{BoxFuture, MaybeSend, MaybeSync, ToolSet};
use serde::{Deserialize, Serialize};

use crate::question::{FrameRef, Question};

/// A model's answer to one question.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Reply {
    /// The reply text (the stage's contract: fenced PDDL, a JSON verdict).
    pub text: String,
    /// The tool calls made while answering, with their results, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tool_calls: Vec<ToolCall>,
    /// Tokens used (0 for providers without tokens).
    #[serde(default)]
    pub input_tokens: u64,
    /// Tokens produced.
    #[serde(default)]
    pub output_tokens: u64,
}

/// One tool call and its result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToolCall {
    /// The tool.
    pub name: String,
    /// Its arguments.
    pub arguments: serde_json::Value,
    /// What it returned (or the error it reported).
    pub result: Result<serde_json::Value, String>,
}

/// Why a provider could not answer.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
pub enum ProviderError {
    /// The model could not be reached or answered with an error (the message says which).
    #[error("the model failed: {0}")]
    Model(String),
    /// The provider cannot answer this kind of question with the data it has.
    #[error("{0}")]
    Unsupported(String),
    /// A scripted or replayed provider has no reply left for this question.
    #[error("no recorded reply left for the `{stage}` question")]
    Exhausted {
        /// The question's stage.
        stage: String,
    },
    /// The run was cancelled.
    #[error("cancelled")]
    Cancelled,
}

/// The frames a provider may show a model: demo frames from the demo file, execution frames
/// rendered at the edge (the engine has no GPU). Asynchronous, because a browser renders
/// and reads pixels back asynchronously.
pub trait FrameSource: MaybeSend + MaybeSync {
    /// The PNG of `frame`, if it can be had; execution frames are states of `execution`.
    fn png<'a>(
        &'a self,
        frame: FrameRef,
        execution: Option<&'a sim::Execution>,
    ) -> BoxFuture<'a, Option<Vec<u8>>>;
}

/// A frame source with no frames (text-only providers, tests).
pub struct NoFrames;

impl FrameSource for NoFrames {
    fn png<'a>(
        &'a self,
        _frame: FrameRef,
        _execution: Option<&'a sim::Execution>,
    ) -> BoxFuture<'a, Option<Vec<u8>>> {
        Box::pin(async { None })
    }
}

/// What a provider may look at besides the question: the frames (for VLMs) and the data
/// behind them (for the built-in provider, which answers from states instead of images).
#[derive(Clone, Copy)]
pub struct Context<'a> {
    /// Resolves frame references to PNGs.
    pub frames: &'a dyn FrameSource,
    /// The demonstration.
    pub demo: &'a demo::Demo,
    /// The scene, when the demo was recorded in a built-in one.
    pub scene: Option<&'a scene::SceneSpec>,
    /// The latest execution, once there is one.
    pub execution: Option<&'a sim::Execution>,
    /// The host's turn, for a provider that computes long before it answers (the built-in
    /// provider's recognition awaits it between steps).
    pub pause: &'a dyn crate::run::pause::Pause,
    /// Set when the run is cancelled; such a provider stops and answers
    /// [`ProviderError::Cancelled`].
    pub cancel: Option<&'a crate::run::cancel::CancelToken>,
}

impl<'a> Context<'a> {
    /// The context of a question asked outside a run: no host to pause for, nothing to
    /// cancel.
    pub fn without_host(
        frames: &'a dyn FrameSource,
        demo: &'a demo::Demo,
        scene: Option<&'a scene::SceneSpec>,
        execution: Option<&'a sim::Execution>,
    ) -> Context<'a> {
        Context { frames, demo, scene, execution, pause: &crate::run::pause::NoPause, cancel: None }
    }
}

/// Answers questions.
pub trait Provider: MaybeSend + MaybeSync {
    /// What the provider is, as every output labels it (`builtin`, `scripted test data`,
    /// `openai/gpt-4o via http://127.0.0.1:8080/v1`).
    fn label(&self) -> String;

    /// Answers `question`; `tools` are the proximity and temporal tools (predicate
    /// evaluation).
    fn ask<'a>(
        &'a self,
        question: &'a Question,
        tools: &'a mut dyn ToolSet,
        context: Context<'a>,
    ) -> BoxFuture<'a, Result<Reply, ProviderError>>;
}
