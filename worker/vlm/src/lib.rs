//! Vision-language model access for the engine: types, client trait, tool loop, transcripts; no I/O.
//!
//! The engine speaks to models through [`VlmClient`]; transports live outside it
//! (`vlm-http`: HTTP natively and in the browser). [`openai`] holds the Chat Completions wire
//! format as pure functions, [`run_tools`] the tool-call loop, [`RecordingClient`] and
//! [`ReplayClient`] record and replay a run's exchanges, and [`ScriptedClient`] serves test
//! data. Nothing here reads a clock (time comes from a [`Clock`]), a file or the network.

mod chat_request;
mod chat_response;
mod clock;
mod message;
pub mod openai;
mod recording_client;
mod replay_client;
mod scripted_client;
pub mod sse;
mod tool_loop;
mod tool_set;
mod tool_spec;
mod transcript;
mod vlm_client;
mod vlm_error;

pub use chat_request::{ChatRequest, Sampling};
pub use chat_response::{ChatResponse, StopReason, Usage};
pub use clock::{Clock, StepClock};
pub use message::{ImageType, Message, Part, Role};
pub use recording_client::RecordingClient;
pub use replay_client::ReplayClient;
pub use scripted_client::{SCRIPTED_PROVIDER, ScriptedClient};
pub use tool_loop::{Conversation, Outcome, run_tools};
pub use tool_set::{FnToolSet, ToolFn, ToolSet};
pub use tool_spec::ToolSpec;
pub use transcript::{Exchange, Transcript, TranscriptHandle};
pub use vlm_client::{BoxFuture, MaybeSend, MaybeSync, VlmClient};
pub use vlm_error::VlmError;
