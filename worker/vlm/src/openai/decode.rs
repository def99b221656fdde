//! Decoding OpenAI Chat Completions replies and error bodies.

use serde_json::Value;

use super::{DEFAULT_PROVIDER, clip, error_message, parse_arguments, stop_reason};
use crate::{ChatResponse, Message, Part, Role, StopReason, Usage, VlmError};

/// The response in a (non-streamed) Chat Completions reply body.
///
/// Tolerant: unknown fields are ignored, `content` may be a string, an array of text parts
/// or `null`, missing usage counts as zero, tool-call `arguments` are parsed from their JSON
/// string (kept as the string when not valid JSON). Only the first choice is read.
/// `latency_ms` is 0: the transport measures it.
pub fn decode_response(body: &[u8]) -> Result<ChatResponse, VlmError> {
    let value: Value = serde_json::from_slice(body).map_err(|e| VlmError::MalformedReply {
        detail: format!("not JSON ({e}): {}", preview(body)),
    })?;
    if !value.is_object() {
        return Err(malformed("the reply is not a JSON object"));
    }
    if value.get("error").is_some_and(|e| !e.is_null()) {
        let message = error_message(&value).unwrap_or_else(|| "no message".into());
        return Err(malformed(&format!("the reply is an error: {message}")));
    }
    let choice = value
        .get("choices")
        .and_then(Value::as_array)
        .and_then(|choices| choices.first())
        .ok_or_else(|| malformed("no `choices`"))?;
    let message = choice.get("message").ok_or_else(|| malformed("the choice has no `message`"))?;
    let mut parts = Vec::new();
    match message.get("content") {
        Some(Value::String(text)) if !text.is_empty() => parts.push(Part::Text(text.clone())),
        Some(Value::Array(items)) => {
            for item in items {
                let text = item.get("text").and_then(Value::as_str).or_else(|| item.as_str());
                if let Some(text) = text.filter(|t| !t.is_empty()) {
                    parts.push(Part::Text(text.to_owned()));
                }
            }
        }
        Some(Value::String(_) | Value::Null) | None => {}
        Some(_) => return Err(malformed("`content` is neither text, parts nor null")),
    }
    let refusal = message.get("refusal").and_then(Value::as_str).filter(|r| !r.is_empty());
    if let (true, Some(refusal)) = (parts.is_empty(), refusal) {
        parts.push(Part::Text(refusal.to_owned()));
    }
    match message.get("tool_calls") {
        Some(Value::Array(calls)) => {
            for (call_idx, call) in calls.iter().enumerate() {
                parts.push(decode_tool_call(call, call_idx)?);
            }
        }
        Some(Value::Null) | None => {}
        Some(_) => return Err(malformed("`tool_calls` is not an array")),
    }
    let has_calls = parts.iter().any(|p| matches!(p, Part::ToolCall { .. }));
    if let (false, Some(call)) = (has_calls, message.get("function_call").filter(|c| c.is_object()))
    {
        parts.push(decode_tool_call(&serde_json::json!({ "function": call }), 0)?);
    }
    let has_tool_calls = parts.iter().any(|p| matches!(p, Part::ToolCall { .. }));
    let finish_reason = choice.get("finish_reason").and_then(Value::as_str);
    let mut stop = stop_reason(finish_reason, has_tool_calls);
    if refusal.is_some() && stop == StopReason::EndTurn {
        stop = StopReason::ContentFilter;
    }
    Ok(ChatResponse {
        message: Message::new(Role::Assistant, parts),
        stop_reason: stop,
        usage: decode_usage(value.get("usage")),
        provider: value
            .get("provider")
            .and_then(Value::as_str)
            .unwrap_or(DEFAULT_PROVIDER)
            .to_owned(),
        model: value.get("model").and_then(Value::as_str).unwrap_or("").to_owned(),
        latency_ms: 0.0,
    })
}

/// The error for a non-2xx reply: 429 is [`VlmError::RateLimited`] (with the `Retry-After`
/// the transport read), anything else [`VlmError::Http`] with the provider's message
/// (OpenAI's `{"error": {"message": ...}}`, else the body's text, else the status).
pub fn decode_error(status: u16, body: &[u8], retry_after_secs: Option<f64>) -> VlmError {
    if status == 429 {
        return VlmError::RateLimited { retry_after_secs };
    }
    let message = serde_json::from_slice::<Value>(body)
        .ok()
        .and_then(|v| error_message(&v))
        .or_else(|| {
            let text = String::from_utf8_lossy(body);
            let text = text.trim();
            (!text.is_empty()).then(|| clip(text))
        })
        .unwrap_or_else(|| format!("HTTP status {status} with an empty body"));
    VlmError::Http { status, message }
}

/// A tool call from `{"id", "type", "function": {"name", "arguments"}}`.
fn decode_tool_call(call: &Value, call_idx: usize) -> Result<Part, VlmError> {
    let function =
        call.get("function").ok_or_else(|| malformed("a tool call has no `function`"))?;
    let id = match call.get("id").and_then(Value::as_str) {
        Some(id) if !id.is_empty() => id.to_owned(),
        _ => format!("call_{call_idx}"),
    };
    let name = function.get("name").and_then(Value::as_str).unwrap_or("").to_owned();
    let arguments = parse_arguments(function.get("arguments").unwrap_or(&Value::Null));
    Ok(Part::ToolCall { id, name, arguments })
}

/// Token usage from `{"prompt_tokens", "completion_tokens"}` (zero when absent).
pub(super) fn decode_usage(usage: Option<&Value>) -> Usage {
    let count = |key: &str| usage.and_then(|u| u.get(key)).and_then(Value::as_u64).unwrap_or(0);
    Usage { input_tokens: count("prompt_tokens"), output_tokens: count("completion_tokens") }
}

fn malformed(detail: &str) -> VlmError {
    VlmError::MalformedReply { detail: detail.to_owned() }
}

/// The start of a body, for error messages.
fn preview(body: &[u8]) -> String {
    let text = String::from_utf8_lossy(&body[..body.len().min(200)]).into_owned();
    if body.len() > 200 { format!("{text}…") } else { text }
}
