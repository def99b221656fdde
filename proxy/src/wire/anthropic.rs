//! Anthropic Messages: OpenAI requests translated to `/v1/messages` and replies translated back.

use serde_json::{Map, Value, json};

use crate::wire::chat_request::{ChatRequest, Content, DataUrl, Message, Part, ToolChoice};
use crate::wire::completion::{Completion, ToolCallOut, Usage};
use crate::wire::turns::Turns;

/// The `anthropic-version` header value.
pub const ANTHROPIC_VERSION: &str = "2023-06-01";

/// `max_tokens` when the client gave none (Anthropic requires one; every current model
/// allows at least this many).
pub const DEFAULT_MAX_TOKENS: u32 = 4096;

/// The Messages request for an OpenAI chat request.
///
/// System and developer messages become `system`; images become base64 `image` blocks;
/// assistant tool calls become `tool_use` blocks and tool messages `tool_result` blocks in a
/// user turn; consecutive turns of one role are merged (Anthropic wants all results of one
/// tool-use turn in the next user message).
pub fn request_body(
    request: &ChatRequest,
    upstream_model: &str,
    stream: bool,
) -> Result<Value, String> {
    if request.n.is_some_and(|n| n > 1) {
        return Err("n > 1 is not supported by Anthropic".to_owned());
    }
    let mut turns = Turns::new();
    for message in &request.messages {
        let (role, blocks) = match message {
            Message::System { content } | Message::Developer { content } => {
                turns.system(content.joined_text());
                continue;
            }
            Message::User { content } => ("user", user_blocks(content)?),
            Message::Assistant { content, tool_calls } => {
                let mut blocks = Vec::new();
                if let Some(content) = content {
                    push_text(&mut blocks, content.joined_text());
                }
                for call in tool_calls.iter().flatten() {
                    blocks.push(json!({
                        "type": "tool_use",
                        "id": call.id,
                        "name": call.function.name,
                        "input": arguments_object(&call.function.arguments),
                    }));
                }
                ("assistant", blocks)
            }
            Message::Tool { tool_call_id, content } => (
                "user",
                vec![json!({
                    "type": "tool_result",
                    "tool_use_id": tool_call_id,
                    "content": content.joined_text(),
                })],
            ),
        };
        turns.push(role, blocks);
    }

    let mut body = Map::new();
    body.insert("model".into(), upstream_model.into());
    body.insert(
        "max_tokens".into(),
        request.max_output_tokens().unwrap_or(DEFAULT_MAX_TOKENS).into(),
    );
    if let Some(system) = turns.system_text() {
        body.insert("system".into(), system.into());
    }
    body.insert("messages".into(), turns.into_json("content").into());
    if let Some(tools) = request.tools.as_ref().filter(|t| !t.is_empty()) {
        let tools: Vec<Value> = tools
            .iter()
            .map(|tool| {
                let mut out = json!({
                    "name": tool.function.name,
                    "input_schema": tool.function.parameters.clone()
                        .unwrap_or_else(|| json!({ "type": "object", "properties": {} })),
                });
                if let Some(description) = &tool.function.description {
                    out["description"] = description.as_str().into();
                }
                out
            })
            .collect();
        body.insert("tools".into(), tools.into());
    }
    let parallel_off = request.parallel_tool_calls == Some(false);
    let choice = match &request.tool_choice {
        None if parallel_off => Some(json!({ "type": "auto" })),
        None => None,
        Some(ToolChoice::Mode(mode)) => Some(match mode.as_str() {
            "auto" => json!({ "type": "auto" }),
            "none" => json!({ "type": "none" }),
            "required" => json!({ "type": "any" }),
            other => {
                return Err(format!(
                    "tool_choice `{}` is not known",
                    other.chars().take(40).collect::<String>()
                ));
            }
        }),
        Some(ToolChoice::Named { function }) => {
            Some(json!({ "type": "tool", "name": function.name }))
        }
    };
    if let Some(mut choice) = choice {
        if parallel_off && choice["type"] != "none" {
            choice["disable_parallel_tool_use"] = true.into();
        }
        body.insert("tool_choice".into(), choice);
    }
    if let Some(t) = request.temperature {
        body.insert("temperature".into(), t.into());
    }
    if let Some(p) = request.top_p {
        body.insert("top_p".into(), p.into());
    }
    let stop = request.stop_sequences();
    if !stop.is_empty() {
        body.insert("stop_sequences".into(), stop.into());
    }
    if stream {
        body.insert("stream".into(), true.into());
    }
    Ok(Value::Object(body))
}

fn push_text(blocks: &mut Vec<Value>, text: String) {
    if !text.is_empty() {
        blocks.push(json!({ "type": "text", "text": text }));
    }
}

fn user_blocks(content: &Content) -> Result<Vec<Value>, String> {
    let mut blocks = Vec::new();
    for part in content.parts() {
        match part {
            Part::Text { text } => push_text(&mut blocks, text),
            Part::ImageUrl { image_url } => {
                let image = DataUrl::parse(&image_url.url)?;
                blocks.push(json!({
                    "type": "image",
                    "source": { "type": "base64", "media_type": image.media_type, "data": image.base64 },
                }));
            }
        }
    }
    Ok(blocks)
}

/// Tool-call arguments as the JSON object Anthropic and Gemini want: the parsed arguments
/// when they are an object, `{}` when empty, `{"raw_arguments": text}` when the model wrote
/// something that is not an object (the conversation goes on; the tool already got an error).
pub fn arguments_object(arguments: &str) -> Value {
    if arguments.trim().is_empty() {
        return json!({});
    }
    match serde_json::from_str::<Value>(arguments) {
        Ok(value @ Value::Object(_)) => value,
        _ => json!({ "raw_arguments": arguments }),
    }
}

/// The OpenAI finish reason for an Anthropic stop reason.
pub fn finish_reason(stop_reason: Option<&str>) -> &'static str {
    match stop_reason {
        Some("max_tokens" | "model_context_window_exceeded") => "length",
        Some("tool_use") => "tool_calls",
        Some("refusal") => "content_filter",
        _ => "stop",
    }
}

/// OpenAI usage from Anthropic usage (cache reads and writes count as prompt tokens).
pub fn usage(usage: &Value) -> Usage {
    let n = |key: &str| usage.get(key).and_then(Value::as_u64).unwrap_or(0);
    Usage {
        prompt_tokens: n("input_tokens")
            + n("cache_creation_input_tokens")
            + n("cache_read_input_tokens"),
        completion_tokens: n("output_tokens"),
    }
}

/// The completion for a Messages reply; `client_model` names the model for the client.
pub fn completion(
    body: &Value,
    client_model: impl Fn(Option<&str>) -> String,
    created: u64,
) -> Result<Completion, String> {
    if body.get("type").and_then(Value::as_str) != Some("message") {
        return Err("the reply is not a message".to_owned());
    }
    let blocks =
        body.get("content").and_then(Value::as_array).ok_or("the reply has no content list")?;
    let mut text = String::new();
    let mut tool_calls = Vec::new();
    for block in blocks {
        match block.get("type").and_then(Value::as_str) {
            Some("text") => text.push_str(block.get("text").and_then(Value::as_str).unwrap_or("")),
            Some("tool_use") => tool_calls.push(ToolCallOut {
                id: block.get("id").and_then(Value::as_str).unwrap_or("").to_owned(),
                name: block.get("name").and_then(Value::as_str).unwrap_or("").to_owned(),
                arguments: block
                    .get("input")
                    .map(Value::to_string)
                    .unwrap_or_else(|| "{}".to_owned()),
            }),
            // Thinking and other blocks are not part of the OpenAI message.
            _ => {}
        }
    }
    Ok(Completion {
        id: body.get("id").and_then(Value::as_str).unwrap_or("msg").to_owned(),
        model: client_model(body.get("model").and_then(Value::as_str)),
        created,
        text: (!text.is_empty()).then_some(text),
        tool_calls,
        finish_reason: finish_reason(body.get("stop_reason").and_then(Value::as_str)),
        usage: body.get("usage").map(usage),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(value: Value) -> ChatRequest {
        serde_json::from_value(value).unwrap()
    }

    #[test]
    fn translates_system_images_tools_and_results() {
        let request = request(json!({
            "model": "anthropic/claude-x",
            "messages": [
                {"role": "system", "content": "You check PDDL."},
                {"role": "user", "content": [
                    {"type": "text", "text": "Frame 1:"},
                    {"type": "image_url", "image_url": {"url": "data:image/png;base64,iVBORw0K"}}
                ]},
                {"role": "assistant", "content": "Let me look.", "tool_calls": [
                    {"id": "toolu_1", "type": "function", "function": {"name": "near", "arguments": "{\"a\":\"cube\"}"}},
                    {"id": "toolu_2", "type": "function", "function": {"name": "near", "arguments": "oops"}}
                ]},
                {"role": "tool", "tool_call_id": "toolu_1", "content": "{\"near\":true}"},
                {"role": "tool", "tool_call_id": "toolu_2", "content": "error: bad arguments"},
                {"role": "user", "content": "So?"}
            ],
            "tools": [{"type": "function", "function": {
                "name": "near", "description": "Proximity.",
                "parameters": {"type": "object", "properties": {"a": {"type": "string"}}, "required": ["a"]}
            }}],
            "tool_choice": "required",
            "parallel_tool_calls": false,
            "temperature": 0.2,
            "stop": ["END"],
            "max_completion_tokens": 512
        }));
        let body = request_body(&request, "claude-x", true).unwrap();
        assert_eq!(
            body,
            json!({
                "model": "claude-x",
                "max_tokens": 512,
                "system": "You check PDDL.",
                "messages": [
                    {"role": "user", "content": [
                        {"type": "text", "text": "Frame 1:"},
                        {"type": "image", "source": {"type": "base64", "media_type": "image/png", "data": "iVBORw0K"}}
                    ]},
                    {"role": "assistant", "content": [
                        {"type": "text", "text": "Let me look."},
                        {"type": "tool_use", "id": "toolu_1", "name": "near", "input": {"a": "cube"}},
                        {"type": "tool_use", "id": "toolu_2", "name": "near", "input": {"raw_arguments": "oops"}}
                    ]},
                    {"role": "user", "content": [
                        {"type": "tool_result", "tool_use_id": "toolu_1", "content": "{\"near\":true}"},
                        {"type": "tool_result", "tool_use_id": "toolu_2", "content": "error: bad arguments"},
                        {"type": "text", "text": "So?"}
                    ]}
                ],
                "tools": [{"name": "near", "description": "Proximity.",
                    "input_schema": {"type": "object", "properties": {"a": {"type": "string"}}, "required": ["a"]}}],
                "tool_choice": {"type": "any", "disable_parallel_tool_use": true},
                "temperature": 0.2,
                "stop_sequences": ["END"],
                "stream": true
            })
        );
    }

    #[test]
    fn refuses_remote_images_and_many_choices() {
        let remote = request(json!({"model": "a/b", "messages": [{"role": "user", "content": [
            {"type": "image_url", "image_url": {"url": "http://169.254.169.254/x.png"}}]}]}));
        assert!(request_body(&remote, "b", false).is_err());
        let many = request(json!({"model": "a/b", "n": 2, "messages": []}));
        assert!(request_body(&many, "b", false).is_err());
    }

    #[test]
    fn translates_replies() {
        let body = json!({
            "id": "msg_1", "type": "message", "role": "assistant", "model": "claude-x-2025",
            "content": [
                {"type": "thinking", "thinking": "hmm", "signature": "s"},
                {"type": "text", "text": "Checking."},
                {"type": "tool_use", "id": "toolu_9", "name": "near", "input": {"a": "cube"}}
            ],
            "stop_reason": "tool_use",
            "usage": {"input_tokens": 10, "cache_read_input_tokens": 5, "output_tokens": 7}
        });
        let completion =
            completion(&body, |m| format!("anthropic/{}", m.unwrap_or("")), 42).unwrap();
        assert_eq!(
            completion.to_json(),
            json!({
                "id": "msg_1", "object": "chat.completion", "created": 42, "model": "anthropic/claude-x-2025",
                "choices": [{"index": 0, "finish_reason": "tool_calls", "message": {
                    "role": "assistant", "content": "Checking.",
                    "tool_calls": [{"id": "toolu_9", "type": "function",
                        "function": {"name": "near", "arguments": "{\"a\":\"cube\"}"}}]
                }}],
                "usage": {"prompt_tokens": 15, "completion_tokens": 7, "total_tokens": 22}
            })
        );
        assert!(super::completion(&json!({"type": "error"}), |_| String::new(), 0).is_err());
    }
}
