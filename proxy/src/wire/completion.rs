//! `Completion`: a translated reply, written out as an OpenAI `chat.completion`.

use serde_json::{Value, json};

/// Token counts, OpenAI-style.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Usage {
    /// Input tokens (including cached ones).
    pub prompt_tokens: u64,
    /// Output tokens (including reasoning ones).
    pub completion_tokens: u64,
}

impl Usage {
    /// `{"prompt_tokens", "completion_tokens", "total_tokens"}`.
    pub fn to_json(self) -> Value {
        json!({
            "prompt_tokens": self.prompt_tokens,
            "completion_tokens": self.completion_tokens,
            "total_tokens": self.prompt_tokens + self.completion_tokens,
        })
    }
}

/// One tool call of a reply.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ToolCallOut {
    /// The call id.
    pub id: String,
    /// The tool name.
    pub name: String,
    /// The arguments as JSON text.
    pub arguments: String,
}

impl ToolCallOut {
    /// The OpenAI tool-call object.
    pub fn to_json(&self) -> Value {
        json!({
            "id": self.id,
            "type": "function",
            "function": { "name": self.name, "arguments": self.arguments },
        })
    }
}

/// A finished, translated reply.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Completion {
    /// The reply id.
    pub id: String,
    /// The model as the client sees it (`anthropic/claude-...`).
    pub model: String,
    /// Unix seconds.
    pub created: u64,
    /// The text, `None` when there is none.
    pub text: Option<String>,
    /// Tool calls.
    pub tool_calls: Vec<ToolCallOut>,
    /// `stop`, `length`, `tool_calls` or `content_filter`.
    pub finish_reason: &'static str,
    /// Token counts, when the upstream reported them.
    pub usage: Option<Usage>,
}

impl Completion {
    /// The `chat.completion` object.
    pub fn to_json(&self) -> Value {
        let mut message = json!({ "role": "assistant", "content": self.text });
        if !self.tool_calls.is_empty() {
            message["tool_calls"] = self.tool_calls.iter().map(ToolCallOut::to_json).collect();
        }
        let mut out = json!({
            "id": self.id,
            "object": "chat.completion",
            "created": self.created,
            "model": self.model,
            "choices": [{ "index": 0, "message": message, "finish_reason": self.finish_reason }],
        });
        if let Some(usage) = self.usage {
            out["usage"] = usage.to_json();
        }
        out
    }
}

/// Writes `chat.completion.chunk` objects that share an id, model and time.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ChunkBuilder {
    /// The reply id.
    pub id: String,
    /// The model as the client sees it.
    pub model: String,
    /// Unix seconds.
    pub created: u64,
}

impl ChunkBuilder {
    /// A chunk with one choice.
    pub fn chunk(&self, delta: Value, finish_reason: Option<&str>) -> Value {
        json!({
            "id": self.id,
            "object": "chat.completion.chunk",
            "created": self.created,
            "model": self.model,
            "choices": [{ "index": 0, "delta": delta, "finish_reason": finish_reason }],
        })
    }

    /// The usage chunk (empty `choices`), sent last when `stream_options.include_usage`.
    pub fn usage_chunk(&self, usage: Usage) -> Value {
        json!({
            "id": self.id,
            "object": "chat.completion.chunk",
            "created": self.created,
            "model": self.model,
            "choices": [],
            "usage": usage.to_json(),
        })
    }
}
