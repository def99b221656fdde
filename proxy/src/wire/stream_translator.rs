//! `StreamTranslator`: turns one provider's stream events into OpenAI chunks.

use serde_json::Value;

use vlm::sse::SseEvent;

/// Names the model for the client from the upstream-reported name
/// (`endpoint/reported-or-requested-name`).
pub type ModelNamer = Box<dyn Fn(Option<&str>) -> String + Send>;

/// Why a translated stream ended early.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum StreamError {
    /// The upstream stream stopped before its final event.
    #[error("the upstream stream ended before the reply was complete")]
    Truncated,
    /// An event could not be understood.
    #[error("the upstream stream had a malformed event: {0}")]
    Malformed(String),
    /// The upstream reported an error inside the stream (its message).
    #[error("the upstream reported an error mid-stream: {0}")]
    Upstream(String),
}

/// Translates a provider's SSE events into OpenAI `chat.completion.chunk` objects.
pub trait StreamTranslator: Send {
    /// Handles one event, pushing the chunks to send onto `out`.
    fn on_event(&mut self, event: &SseEvent, out: &mut Vec<Value>) -> Result<(), StreamError>;

    /// Whether the reply is known to be complete already (the proxy then ends the client
    /// stream without waiting for the upstream to close).
    fn is_complete(&self) -> bool {
        false
    }

    /// The upstream stream ended; pushes any last chunks, or fails when the reply was not
    /// complete ([`StreamError::Truncated`]).
    fn on_end(&mut self, out: &mut Vec<Value>) -> Result<(), StreamError>;
}

/// Parses an event's data as JSON.
pub fn event_json(event: &SseEvent) -> Result<Value, StreamError> {
    serde_json::from_str(&event.data).map_err(|_| {
        StreamError::Malformed(format!("event `{}` is not JSON", short(&event.event, 40)))
    })
}

/// The first `max_chars` characters of `text`.
pub fn short(text: &str, max_chars: usize) -> String {
    text.chars().take(max_chars).collect()
}
