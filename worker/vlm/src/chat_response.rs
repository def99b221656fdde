//! A chat response: the model's message, why it stopped, token usage, provider, model, latency.

use serde::{Deserialize, Serialize};

use crate::Message;

/// Why the model stopped.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// It finished its turn.
    EndTurn,
    /// It wants tool results.
    ToolUse,
    /// It hit the token limit.
    MaxTokens,
    /// It produced a stop sequence (OpenAI's format reports this as `EndTurn`).
    StopSequence,
    /// The provider filtered the content.
    ContentFilter,
    /// Another reason, as the provider named it.
    Other(String),
}

/// Tokens used by one exchange.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Usage {
    /// Prompt tokens.
    pub input_tokens: u64,
    /// Reply tokens.
    pub output_tokens: u64,
}

impl std::ops::Add for Usage {
    type Output = Usage;

    /// The sum of two usages (saturating).
    fn add(self, other: Usage) -> Usage {
        Usage {
            input_tokens: self.input_tokens.saturating_add(other.input_tokens),
            output_tokens: self.output_tokens.saturating_add(other.output_tokens),
        }
    }
}

/// A model's reply.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChatResponse {
    /// The reply (role `Assistant`): text and tool calls.
    pub message: Message,
    /// Why the model stopped.
    pub stop_reason: StopReason,
    /// Tokens used.
    pub usage: Usage,
    /// Who served it (the proxy's `provider` field, or a client's label).
    pub provider: String,
    /// The model that answered, as the server names it.
    pub model: String,
    /// Wall time from sending the request to the whole reply, in milliseconds (0 when the
    /// reply was not timed, as in decoding alone).
    pub latency_ms: f64,
}
