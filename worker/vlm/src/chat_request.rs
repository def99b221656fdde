//! A chat request: model, system text, messages, tools and sampling options.

use serde::{Deserialize, Serialize};

use crate::{Message, ToolSpec};

/// Sampling options; `None` leaves the provider's default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sampling {
    /// Sampling temperature (0 is the most deterministic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<f64>,
    /// Nucleus sampling mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_p: Option<f64>,
    /// The most tokens the reply may have.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_tokens: Option<u32>,
    /// A seed, for providers that sample reproducibly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Sequences that end the reply.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<Vec<String>>,
}

/// A request to a chat model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChatRequest {
    /// The model: through the pddl-art proxy `openai/<name>`, `anthropic/<name>`,
    /// `gemini/<name>` or a configured local name; directly, the server's own name.
    pub model: String,
    /// System instructions, sent before the messages.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub system: Option<String>,
    /// The conversation so far.
    pub messages: Vec<Message>,
    /// The tools the model may call.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tools: Vec<ToolSpec>,
    /// Sampling options.
    #[serde(default)]
    pub sampling: Sampling,
}

impl ChatRequest {
    /// A request for `model` with no system text, messages or tools.
    pub fn new(model: impl Into<String>) -> ChatRequest {
        ChatRequest {
            model: model.into(),
            system: None,
            messages: Vec::new(),
            tools: Vec::new(),
            sampling: Sampling::default(),
        }
    }

    /// The request with this system text.
    pub fn with_system(mut self, system: impl Into<String>) -> ChatRequest {
        self.system = Some(system.into());
        self
    }

    /// The request with one more message.
    pub fn with_message(mut self, message: Message) -> ChatRequest {
        self.messages.push(message);
        self
    }

    /// The request with these tools.
    pub fn with_tools(mut self, tools: Vec<ToolSpec>) -> ChatRequest {
        self.tools = tools;
        self
    }

    /// The request with these sampling options.
    pub fn with_sampling(mut self, sampling: Sampling) -> ChatRequest {
        self.sampling = sampling;
        self
    }
}
