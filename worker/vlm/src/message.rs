//! A chat message: its role and its parts (text, images, tool calls, tool results).

use serde::{Deserialize, Serialize};

/// Who speaks a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Instructions for the model (the request's `system` text is usually enough).
    System,
    /// The user: text and images.
    User,
    /// The model: text and tool calls.
    Assistant,
    /// Results of tool calls, sent back to the model.
    Tool,
}

/// The encoding of an image's bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImageType {
    /// `image/png`.
    Png,
    /// `image/jpeg`.
    Jpeg,
}

impl ImageType {
    /// The MIME type, as used in data URLs.
    pub fn mime(self) -> &'static str {
        match self {
            ImageType::Png => "image/png",
            ImageType::Jpeg => "image/jpeg",
        }
    }

    /// The type named by a MIME type (`image/png`, `image/jpeg`, `image/jpg`), if supported.
    pub fn from_mime(mime: &str) -> Option<ImageType> {
        match mime.trim().to_ascii_lowercase().as_str() {
            "image/png" => Some(ImageType::Png),
            "image/jpeg" | "image/jpg" => Some(ImageType::Jpeg),
            _ => None,
        }
    }

    /// The type of encoded image bytes, recognised by their signature, if PNG or JPEG.
    pub fn sniff(data: &[u8]) -> Option<ImageType> {
        if data.starts_with(b"\x89PNG\r\n\x1a\n") {
            Some(ImageType::Png)
        } else if data.starts_with(&[0xFF, 0xD8, 0xFF]) {
            Some(ImageType::Jpeg)
        } else {
            None
        }
    }
}

/// One piece of a message.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// Plain text.
    Text(String),
    /// An encoded image (serialised as base64).
    Image {
        /// How the bytes are encoded.
        media_type: ImageType,
        /// The encoded image file (PNG or JPEG bytes).
        #[serde(with = "base64_bytes")]
        data: Vec<u8>,
    },
    /// A call of a tool by the model.
    ToolCall {
        /// The call's id, quoted by its result.
        id: String,
        /// The tool's name.
        name: String,
        /// The arguments: normally a JSON object; a string holds arguments that were not
        /// valid JSON, kept so the tool loop can tell the model.
        arguments: serde_json::Value,
    },
    /// The result of a tool call, sent back to the model.
    ToolResult {
        /// The id of the call this answers.
        call_id: String,
        /// The result (or the error message when `is_error`).
        content: serde_json::Value,
        /// Whether the call failed (unknown tool, malformed arguments, tool error).
        is_error: bool,
    },
}

impl Part {
    /// A text part.
    pub fn text(text: impl Into<String>) -> Part {
        Part::Text(text.into())
    }

    /// An image part.
    pub fn image(media_type: ImageType, data: impl Into<Vec<u8>>) -> Part {
        Part::Image { media_type, data: data.into() }
    }
}

/// A message of a conversation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Message {
    /// Who speaks.
    pub role: Role,
    /// What is said, in order.
    pub parts: Vec<Part>,
}

impl Message {
    /// A message with the given parts.
    pub fn new(role: Role, parts: Vec<Part>) -> Message {
        Message { role, parts }
    }

    /// A user message of one text part.
    pub fn user_text(text: impl Into<String>) -> Message {
        Message::new(Role::User, vec![Part::text(text)])
    }

    /// An assistant message of one text part.
    pub fn assistant_text(text: impl Into<String>) -> Message {
        Message::new(Role::Assistant, vec![Part::text(text)])
    }

    /// The text parts joined (no separator: streamed and split texts concatenate).
    pub fn text(&self) -> String {
        let mut out = String::new();
        for part in &self.parts {
            if let Part::Text(text) = part {
                out.push_str(text);
            }
        }
        out
    }

    /// The tool calls, in order, as (id, name, arguments).
    pub fn tool_calls(&self) -> impl Iterator<Item = (&str, &str, &serde_json::Value)> {
        self.parts.iter().filter_map(|part| match part {
            Part::ToolCall { id, name, arguments } => Some((id.as_str(), name.as_str(), arguments)),
            _ => None,
        })
    }

    /// Whether the message calls at least one tool.
    pub fn has_tool_calls(&self) -> bool {
        self.tool_calls().next().is_some()
    }
}

/// Serde for image bytes as standard base64 text.
mod base64_bytes {
    use base64::Engine;
    use base64::engine::general_purpose::STANDARD;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(data: &[u8], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&STANDARD.encode(data))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
        let text = String::deserialize(d)?;
        STANDARD.decode(text.as_bytes()).map_err(serde::de::Error::custom)
    }
}
