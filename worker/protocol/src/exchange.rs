//! A model exchange as the page shows it: the system text, the messages sent (their text,
//! the images, the tool calls and results) and the reply. Posted live while a model run
//! goes; a run record keeps the questions and replies, not these (records stay small).

use serde::{Deserialize, Serialize};

/// One request to a model and its reply.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exchange {
    /// The system text, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub system: Option<String>,
    /// The messages sent, in order.
    pub messages: Vec<ShownMessage>,
    /// The model's message, or why there was none.
    pub reply: Result<ShownMessage, String>,
}

/// One message.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShownMessage {
    /// Who speaks: `user`, `assistant`, `tool`, `system`.
    pub role: String,
    /// What is said, in order.
    pub parts: Vec<ShownPart>,
}

/// One piece of a message.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ShownPart {
    /// Text.
    Text {
        /// The text.
        text: String,
    },
    /// An image, as sent.
    Image {
        /// Its MIME type (`image/png`).
        media_type: String,
        /// Its bytes.
        #[serde(with = "crate::to_worker::base64_bytes")]
        bytes: Vec<u8>,
    },
    /// A tool call by the model.
    ToolCall {
        /// The tool.
        name: String,
        /// Its arguments, as JSON text.
        arguments: String,
    },
    /// A tool's result, sent back.
    ToolResult {
        /// The result (or the error), as JSON text.
        content: String,
        /// Whether the call failed.
        is_error: bool,
    },
}

impl ShownPart {
    /// An image's `data:` URL (none for other parts).
    pub fn data_url(&self) -> Option<String> {
        use base64::Engine;
        match self {
            ShownPart::Image { media_type, bytes } => Some(format!(
                "data:{media_type};base64,{}",
                base64::engine::general_purpose::STANDARD.encode(bytes)
            )),
            _ => None,
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // Tests fail by panicking.
mod tests {
    use super::*;

    #[test]
    fn an_exchange_round_trips_and_images_become_data_urls() {
        let image = ShownPart::Image { media_type: "image/png".into(), bytes: vec![137, 80, 78] };
        assert_eq!(image.data_url().as_deref(), Some("data:image/png;base64,iVBO"));
        let exchange = Exchange {
            system: Some("You write PDDL.".into()),
            messages: vec![ShownMessage {
                role: "user".into(),
                parts: vec![ShownPart::Text { text: "Draft it.".into() }, image],
            }],
            reply: Err("timeout".into()),
        };
        let text = serde_json::to_string(&exchange).unwrap();
        assert!(
            text.contains(r#""kind":"image","media_type":"image/png","bytes":"iVBO""#),
            "{text}"
        );
        assert_eq!(serde_json::from_str::<Exchange>(&text).unwrap(), exchange);
        assert_eq!(ShownPart::Text { text: "x".into() }.data_url(), None);
    }
}
