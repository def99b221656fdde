//! OpenAI Chat Completions, the wire format of the proxy and of OpenAI-compatible servers
//! (Ollama, vLLM, llama.cpp), as pure functions: request encoding, reply decoding, error
//! decoding, and an accumulator for streamed (SSE) replies.
//!
//! Conventions beyond OpenAI's documented shape: a top-level `provider` string in a reply
//! (or chunk) names who served it (the pddl-art proxy may add it); a stream may end with an
//! error event, `data: {"error": {"message": ..., "type": ..., "code": ...}}` (optionally
//! after `event: error`), whose `type` or `code` maps to the matching
//! [`VlmError`](crate::VlmError): `truncated_stream` or the proxy's
//! `upstream_stream_truncated` to `TruncatedStream`, `timeout` to `Timeout`, `rate_limit*`
//! to `RateLimited`, the proxy's `upstream_malformed` to `MalformedReply`; any other is
//! `Http` with the event's message (status 504 for the proxy's `upstream_timeout`, else
//! the event's `status` or 502).

mod decode;
mod encode;
mod stream_accumulator;

pub use decode::{decode_error, decode_response};
pub use encode::encode_request;
pub use stream_accumulator::StreamAccumulator;

use serde_json::Value;

use crate::{StopReason, VlmError};

/// The provider named when a reply does not say.
pub const DEFAULT_PROVIDER: &str = "openai-compatible";

/// The longest provider message kept in an error, in characters.
const MAX_MESSAGE_CHARS: usize = 2000;

/// The stop reason for an OpenAI `finish_reason`.
fn stop_reason(finish_reason: Option<&str>, has_tool_calls: bool) -> StopReason {
    match finish_reason {
        Some("stop") => StopReason::EndTurn,
        Some("tool_calls" | "function_call") => StopReason::ToolUse,
        Some("length") => StopReason::MaxTokens,
        Some("content_filter") => StopReason::ContentFilter,
        Some(other) => StopReason::Other(other.to_owned()),
        None if has_tool_calls => StopReason::ToolUse,
        None => StopReason::EndTurn,
    }
}

/// Tool-call arguments as a value: the JSON a string holds, `{}` for an empty string, or the
/// string itself when it is not valid JSON (the tool loop reports it to the model).
fn parse_arguments(raw: &Value) -> Value {
    match raw {
        Value::String(text) if text.trim().is_empty() => Value::Object(serde_json::Map::new()),
        Value::String(text) => {
            serde_json::from_str(text).unwrap_or_else(|_| Value::String(text.clone()))
        }
        Value::Null => Value::Object(serde_json::Map::new()),
        other => other.clone(),
    }
}

/// The text of an error value: `{"error": {"message": ...}}`, `{"error": "..."}` or
/// `{"message": ...}`.
fn error_message(value: &Value) -> Option<String> {
    let error = value.get("error").unwrap_or(value);
    let message = match error {
        Value::String(text) => Some(text.as_str()),
        Value::Object(map) => map.get("message").and_then(Value::as_str),
        _ => None,
    }?;
    Some(clip(message))
}

/// The error an error event of a stream stands for.
fn error_from_event(value: &Value) -> VlmError {
    let error = value.get("error").unwrap_or(value);
    let kinds = ["type", "code"].map(|key| error.get(key).and_then(Value::as_str).unwrap_or(""));
    let message = error_message(value).unwrap_or_else(|| clip(&value.to_string()));
    if kinds.iter().any(|k| matches!(*k, "truncated_stream" | "upstream_stream_truncated")) {
        return VlmError::TruncatedStream;
    }
    if kinds.contains(&"timeout") {
        return VlmError::Timeout;
    }
    if kinds.iter().any(|k| k.starts_with("rate_limit")) {
        let retry_after_secs = error.get("retry_after_secs").and_then(Value::as_f64);
        return VlmError::RateLimited { retry_after_secs };
    }
    if kinds.contains(&"upstream_malformed") {
        return VlmError::MalformedReply { detail: message };
    }
    let status = error
        .get("status")
        .and_then(Value::as_u64)
        .or_else(|| error.get("code").and_then(Value::as_u64))
        .and_then(|s| u16::try_from(s).ok())
        .unwrap_or(if kinds.contains(&"upstream_timeout") { 504 } else { 502 });
    VlmError::Http { status, message }
}

/// `text` cut to [`MAX_MESSAGE_CHARS`] characters (with an ellipsis when cut).
fn clip(text: &str) -> String {
    let text = text.trim();
    match text.char_indices().nth(MAX_MESSAGE_CHARS) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finish_reasons_map_to_stop_reasons() {
        assert_eq!(stop_reason(Some("stop"), false), StopReason::EndTurn);
        assert_eq!(stop_reason(Some("function_call"), true), StopReason::ToolUse);
        assert_eq!(stop_reason(None, true), StopReason::ToolUse);
        assert_eq!(stop_reason(None, false), StopReason::EndTurn);
        assert_eq!(stop_reason(Some("content_filter"), false), StopReason::ContentFilter);
    }

    #[test]
    fn arguments_parse_or_stay_strings() {
        assert_eq!(parse_arguments(&Value::String(" ".into())), serde_json::json!({}));
        assert_eq!(parse_arguments(&Value::String("[1]".into())), serde_json::json!([1]));
        assert_eq!(parse_arguments(&Value::String("{".into())), Value::String("{".into()));
    }

    #[test]
    fn messages_are_clipped_by_characters() {
        let long = "é".repeat(MAX_MESSAGE_CHARS + 5);
        assert_eq!(clip(&long).chars().count(), MAX_MESSAGE_CHARS + 1);
        assert_eq!(clip("  short \n"), "short");
    }
}
