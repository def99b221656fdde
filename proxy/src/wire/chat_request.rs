//! `ChatRequest`: the OpenAI Chat Completions request, as the translating adapters read it.

use serde::Deserialize;
use serde_json::Value;

/// An OpenAI Chat Completions request (the fields the Anthropic and Gemini adapters
/// translate; unknown fields are ignored).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ChatRequest {
    /// `endpoint/model`.
    pub model: String,
    /// The conversation.
    pub messages: Vec<Message>,
    /// Function tools the model may call.
    #[serde(default)]
    pub tools: Option<Vec<Tool>>,
    /// `"auto"`, `"none"`, `"required"` or `{"type": "function", "function": {"name"}}`.
    #[serde(default)]
    pub tool_choice: Option<ToolChoice>,
    /// `false` asks for at most one tool call per turn.
    #[serde(default)]
    pub parallel_tool_calls: Option<bool>,
    /// The reply's token limit (legacy name).
    #[serde(default)]
    pub max_tokens: Option<u32>,
    /// The reply's token limit.
    #[serde(default)]
    pub max_completion_tokens: Option<u32>,
    /// Sampling temperature.
    #[serde(default)]
    pub temperature: Option<f64>,
    /// Nucleus sampling mass.
    #[serde(default)]
    pub top_p: Option<f64>,
    /// Stop sequences.
    #[serde(default)]
    pub stop: Option<Stop>,
    /// Stream the reply as server-sent events.
    #[serde(default)]
    pub stream: Option<bool>,
    /// Streaming options.
    #[serde(default)]
    pub stream_options: Option<StreamOptions>,
    /// Number of choices; only 1 is supported by the translating adapters.
    #[serde(default)]
    pub n: Option<u32>,
}

impl ChatRequest {
    /// Reads the typed request from a JSON value, with a short error message.
    pub fn deserialize_from(body: &Value) -> Result<ChatRequest, String> {
        ChatRequest::deserialize(body).map_err(|e| e.to_string().chars().take(300).collect())
    }

    /// The token limit, whichever field carries it.
    pub fn max_output_tokens(&self) -> Option<u32> {
        self.max_completion_tokens.or(self.max_tokens)
    }

    /// The stop sequences as a list.
    pub fn stop_sequences(&self) -> Vec<String> {
        match &self.stop {
            None => Vec::new(),
            Some(Stop::One(s)) => vec![s.clone()],
            Some(Stop::Many(v)) => v.clone(),
        }
    }
}

/// One message, by role.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "role", rename_all = "lowercase")]
pub enum Message {
    /// Instructions.
    System {
        /// The text.
        content: Content,
    },
    /// Instructions (OpenAI's newer name for system).
    Developer {
        /// The text.
        content: Content,
    },
    /// The user's turn: text and images.
    User {
        /// Text and image parts.
        content: Content,
    },
    /// A model turn: text and tool calls.
    Assistant {
        /// The text, if any.
        #[serde(default)]
        content: Option<Content>,
        /// The tool calls, if any.
        #[serde(default)]
        tool_calls: Option<Vec<ToolCall>>,
    },
    /// A tool's result.
    Tool {
        /// The call it answers.
        tool_call_id: String,
        /// The result text (often JSON).
        content: Content,
    },
}

/// Message content: a string or a list of parts.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Content {
    /// Plain text.
    Text(String),
    /// Text and image parts.
    Parts(Vec<Part>),
}

impl Content {
    /// The text of all text parts, joined by blank lines (images are left out).
    pub fn joined_text(&self) -> String {
        match self {
            Content::Text(text) => text.clone(),
            Content::Parts(parts) => parts
                .iter()
                .filter_map(|p| match p {
                    Part::Text { text } => Some(text.as_str()),
                    Part::ImageUrl { .. } => None,
                })
                .collect::<Vec<_>>()
                .join("\n\n"),
        }
    }

    /// The content as parts (a string is one text part).
    pub fn parts(&self) -> Vec<Part> {
        match self {
            Content::Text(text) => vec![Part::Text { text: text.clone() }],
            Content::Parts(parts) => parts.clone(),
        }
    }
}

/// One content part.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Part {
    /// Text.
    Text {
        /// The text.
        text: String,
    },
    /// An image, as a `data:` URL.
    ImageUrl {
        /// The image.
        image_url: ImageUrl,
    },
}

/// An image reference.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ImageUrl {
    /// `data:image/png;base64,...` (the translating adapters accept only data URLs).
    pub url: String,
}

/// A model's call of a tool.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ToolCall {
    /// The call's id, echoed by the tool result.
    pub id: String,
    /// The function and its arguments.
    pub function: FunctionCall,
}

/// The function part of a tool call.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct FunctionCall {
    /// The tool's name.
    pub name: String,
    /// The arguments as JSON text.
    #[serde(default)]
    pub arguments: String,
}

/// A function tool definition.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct Tool {
    /// The function.
    pub function: FunctionDef,
}

/// A function's name, description and JSON Schema parameters.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct FunctionDef {
    /// The name.
    pub name: String,
    /// What it does.
    #[serde(default)]
    pub description: Option<String>,
    /// JSON Schema of the arguments object.
    #[serde(default)]
    pub parameters: Option<Value>,
}

/// Tool choice: a mode or one named function.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum ToolChoice {
    /// `"auto"`, `"none"` or `"required"`.
    Mode(String),
    /// `{"type": "function", "function": {"name": ...}}`.
    Named {
        /// The function to call.
        function: NamedFunction,
    },
}

/// The function named by a tool choice.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct NamedFunction {
    /// Its name.
    pub name: String,
}

/// Stop sequences: one or several.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Stop {
    /// One sequence.
    One(String),
    /// Several.
    Many(Vec<String>),
}

/// Streaming options.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
pub struct StreamOptions {
    /// Send a last chunk with token usage (and empty `choices`).
    #[serde(default)]
    pub include_usage: bool,
}

/// A decoded `data:` URL: media type and base64 payload (not decoded).
#[derive(Clone, Debug, PartialEq)]
pub struct DataUrl<'a> {
    /// `image/png`, `image/jpeg`, `image/gif` or `image/webp`.
    pub media_type: &'a str,
    /// The base64 text.
    pub base64: &'a str,
}

impl<'a> DataUrl<'a> {
    /// Parses `data:image/png;base64,...`; other URLs are refused (the proxy never fetches
    /// URLs, and the translated providers take images inline).
    pub fn parse(url: &'a str) -> Result<DataUrl<'a>, String> {
        let rest = url
            .strip_prefix("data:")
            .ok_or("images must be data: URLs (data:image/png;base64,...)")?;
        let (meta, base64) = rest.split_once(',').ok_or("a data: URL needs a comma")?;
        let media_type = meta
            .strip_suffix(";base64")
            .ok_or("image data URLs must be base64 (data:image/png;base64,...)")?;
        if !matches!(media_type, "image/png" | "image/jpeg" | "image/gif" | "image/webp") {
            return Err(format!(
                "image type `{}` is not supported (png, jpeg, gif, webp)",
                media_type.chars().take(40).collect::<String>()
            ));
        }
        Ok(DataUrl { media_type, base64 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn reads_every_message_kind() {
        let request: ChatRequest = serde_json::from_value(json!({
            "model": "anthropic/claude",
            "messages": [
                {"role": "system", "content": "be brief"},
                {"role": "user", "content": [
                    {"type": "text", "text": "what is here?"},
                    {"type": "image_url", "image_url": {"url": "data:image/png;base64,AAAA", "detail": "low"}}
                ]},
                {"role": "assistant", "content": null, "tool_calls": [
                    {"id": "c1", "type": "function", "function": {"name": "near", "arguments": "{\"a\":1}"}}
                ]},
                {"role": "tool", "tool_call_id": "c1", "content": "{\"near\":true}"}
            ],
            "tools": [{"type": "function", "function": {"name": "near", "parameters": {"type": "object"}}}],
            "tool_choice": {"type": "function", "function": {"name": "near"}},
            "stop": "END",
            "max_tokens": 100,
            "stream": true,
            "stream_options": {"include_usage": true},
            "seed": 7
        }))
        .unwrap();
        assert_eq!(request.messages.len(), 4);
        assert_eq!(request.stop_sequences(), ["END"]);
        assert_eq!(request.max_output_tokens(), Some(100));
        assert_eq!(
            request.tool_choice,
            Some(ToolChoice::Named { function: NamedFunction { name: "near".into() } })
        );
    }

    #[test]
    fn data_urls() {
        assert_eq!(
            DataUrl::parse("data:image/jpeg;base64,/9j/"),
            Ok(DataUrl { media_type: "image/jpeg", base64: "/9j/" })
        );
        assert!(DataUrl::parse("https://example.com/a.png").is_err());
        assert!(DataUrl::parse("data:image/png,raw").is_err());
        assert!(DataUrl::parse("data:text/html;base64,AAAA").is_err());
    }
}
