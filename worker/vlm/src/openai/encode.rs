//! Encoding a [`ChatRequest`] as an OpenAI Chat Completions request body.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use serde_json::{Map, Value, json};

use crate::{ChatRequest, Message, Part, Role};

/// The JSON body of `POST /chat/completions` for `req`.
///
/// The system text becomes the first `system` message. Images become `image_url` parts with
/// base64 data URLs; a message of exactly one text part is sent as a plain string. Tool calls
/// go in the assistant message's `tool_calls` (arguments as a JSON string, as OpenAI
/// requires; arguments kept as a raw string are sent unchanged); every tool result becomes a
/// `tool` message with its `tool_call_id`, its content as text (JSON text unless the content
/// is a string), prefixed `Error: ` when `is_error`. Tool results come before any other
/// content of the same message, which then follows as a `user` message when the role is
/// `Tool`. Chat Completions has no images in assistant messages: those are left out.
/// With `stream`, asks for SSE chunks and a final usage chunk.
pub fn encode_request(req: &ChatRequest, stream: bool) -> Value {
    let mut messages = Vec::new();
    if let Some(system) = &req.system {
        messages.push(json!({ "role": "system", "content": system }));
    }
    for message in &req.messages {
        encode_message(message, &mut messages);
    }
    let mut body = Map::new();
    body.insert("model".into(), Value::String(req.model.clone()));
    body.insert("messages".into(), Value::Array(messages));
    if !req.tools.is_empty() {
        let tools = req
            .tools
            .iter()
            .map(|tool| {
                json!({
                    "type": "function",
                    "function": {
                        "name": tool.name,
                        "description": tool.description,
                        "parameters": tool.parameters,
                    }
                })
            })
            .collect();
        body.insert("tools".into(), Value::Array(tools));
    }
    let s = &req.sampling;
    if let Some(t) = s.temperature {
        body.insert("temperature".into(), json!(t));
    }
    if let Some(p) = s.top_p {
        body.insert("top_p".into(), json!(p));
    }
    if let Some(n) = s.max_tokens {
        body.insert("max_tokens".into(), json!(n));
    }
    if let Some(seed) = s.seed {
        body.insert("seed".into(), json!(seed));
    }
    if let Some(stop) = &s.stop {
        body.insert("stop".into(), json!(stop));
    }
    if stream {
        body.insert("stream".into(), Value::Bool(true));
        body.insert("stream_options".into(), json!({ "include_usage": true }));
    }
    Value::Object(body)
}

/// Appends the OpenAI messages for `message` to `out`.
fn encode_message(message: &Message, out: &mut Vec<Value>) {
    for part in &message.parts {
        if let Part::ToolResult { call_id, content, is_error } = part {
            let text = match content {
                Value::String(text) => text.clone(),
                other => other.to_string(),
            };
            let text = if *is_error { format!("Error: {text}") } else { text };
            out.push(json!({ "role": "tool", "tool_call_id": call_id, "content": text }));
        }
    }
    let only_results = !message.parts.is_empty()
        && message.parts.iter().all(|p| matches!(p, Part::ToolResult { .. }));
    match message.role {
        Role::Assistant => out.push(encode_assistant(message)),
        _ if only_results => {}
        Role::Tool if message.parts.iter().all(|p| !is_content(p)) => {}
        role => {
            let role = if role == Role::System { "system" } else { "user" };
            out.push(json!({ "role": role, "content": encode_content(&message.parts) }));
        }
    }
}

/// Whether a part is content (text or image) rather than a tool call or result.
fn is_content(part: &Part) -> bool {
    matches!(part, Part::Text(_) | Part::Image { .. })
}

/// The assistant message: its text (or `null`) and its tool calls.
fn encode_assistant(message: &Message) -> Value {
    let text = message.text();
    let calls: Vec<Value> = message
        .tool_calls()
        .map(|(id, name, arguments)| {
            let arguments = match arguments {
                Value::String(raw) => raw.clone(),
                other => other.to_string(),
            };
            json!({
                "id": id,
                "type": "function",
                "function": { "name": name, "arguments": arguments },
            })
        })
        .collect();
    let mut out = Map::new();
    out.insert("role".into(), Value::String("assistant".into()));
    let content =
        if text.is_empty() && !calls.is_empty() { Value::Null } else { Value::String(text) };
    out.insert("content".into(), content);
    if !calls.is_empty() {
        out.insert("tool_calls".into(), Value::Array(calls));
    }
    Value::Object(out)
}

/// A user or system message's content: a string for one text part, else an array of parts.
fn encode_content(parts: &[Part]) -> Value {
    let content: Vec<&Part> = parts.iter().filter(|p| is_content(p)).collect();
    match content.as_slice() {
        [] => Value::String(String::new()),
        [Part::Text(text)] => Value::String(text.clone()),
        _ => Value::Array(
            content
                .iter()
                .filter_map(|part| match part {
                    Part::Text(text) => Some(json!({ "type": "text", "text": text })),
                    Part::Image { media_type, data } => Some(json!({
                        "type": "image_url",
                        "image_url": {
                            "url": format!("data:{};base64,{}", media_type.mime(), STANDARD.encode(data)),
                        },
                    })),
                    _ => None,
                })
                .collect(),
        ),
    }
}
