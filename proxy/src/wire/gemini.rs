//! Gemini generateContent: OpenAI requests translated to `contents`/`parts` and replies back.

use std::collections::HashMap;

use serde_json::{Map, Value, json};

use crate::wire::anthropic::arguments_object;
use crate::wire::chat_request::{ChatRequest, DataUrl, Message, Part, ToolChoice};
use crate::wire::completion::{Completion, ToolCallOut, Usage};
use crate::wire::turns::Turns;

/// Separates a tool-call id from the Gemini thought signature carried inside it.
///
/// Gemini wants each `functionCall` part's `thoughtSignature` back in the next request;
/// OpenAI clients echo only the call id, so the proxy stays stateless by putting the
/// signature into the id (`call_<seed>_<k>~ts~<signature>`). `~` is in no base64 alphabet.
pub const SIGNATURE_SEPARATOR: &str = "~ts~";

/// Schema keys Gemini's `Schema` (an OpenAPI subset) accepts; others are dropped.
const SCHEMA_KEYS: &[&str] = &[
    "type",
    "format",
    "title",
    "description",
    "nullable",
    "enum",
    "maxItems",
    "minItems",
    "properties",
    "required",
    "minProperties",
    "maxProperties",
    "minLength",
    "maxLength",
    "pattern",
    "example",
    "anyOf",
    "propertyOrdering",
    "default",
    "items",
    "minimum",
    "maximum",
];

/// The generateContent request for an OpenAI chat request (the model goes in the URL).
///
/// System messages become `systemInstruction`; images become `inline_data` parts; assistant
/// tool calls become `functionCall` parts (with their thought signature, see
/// [`SIGNATURE_SEPARATOR`]); tool messages become `functionResponse` parts named after the
/// call they answer; consecutive turns of one role are merged.
pub fn request_body(request: &ChatRequest) -> Result<Value, String> {
    if request.n.is_some_and(|n| n > 1) {
        return Err("n > 1 is not supported by Gemini".to_owned());
    }
    let mut turns = Turns::new();
    let mut name_of_call: HashMap<&str, &str> = HashMap::new();
    for message in &request.messages {
        let (role, parts) = match message {
            Message::System { content } | Message::Developer { content } => {
                turns.system(content.joined_text());
                continue;
            }
            Message::User { content } => {
                let mut parts = Vec::new();
                for part in content.parts() {
                    match part {
                        Part::Text { text } if text.is_empty() => {}
                        Part::Text { text } => parts.push(json!({ "text": text })),
                        Part::ImageUrl { image_url } => {
                            let image = DataUrl::parse(&image_url.url)?;
                            parts.push(json!({
                                "inline_data": { "mime_type": image.media_type, "data": image.base64 }
                            }));
                        }
                    }
                }
                ("user", parts)
            }
            Message::Assistant { content, tool_calls } => {
                let mut parts = Vec::new();
                let text = content.as_ref().map(|c| c.joined_text()).unwrap_or_default();
                if !text.is_empty() {
                    parts.push(json!({ "text": text }));
                }
                for call in tool_calls.iter().flatten() {
                    name_of_call.insert(call.id.as_str(), call.function.name.as_str());
                    let mut part = json!({ "functionCall": {
                        "name": call.function.name,
                        "args": arguments_object(&call.function.arguments),
                    }});
                    if let Some((_, signature)) = call.id.split_once(SIGNATURE_SEPARATOR) {
                        part["thoughtSignature"] = signature.into();
                    }
                    parts.push(part);
                }
                ("model", parts)
            }
            Message::Tool { tool_call_id, content } => {
                let name = name_of_call.get(tool_call_id.as_str()).ok_or_else(|| {
                    format!(
                        "tool message `{}` answers no earlier tool call",
                        tool_call_id.chars().take(60).collect::<String>()
                    )
                })?;
                let text = content.joined_text();
                let response = match serde_json::from_str::<Value>(&text) {
                    Ok(value @ Value::Object(_)) => value,
                    Ok(value) => json!({ "output": value }),
                    Err(_) => json!({ "output": text }),
                };
                (
                    "user",
                    vec![json!({ "functionResponse": { "name": name, "response": response } })],
                )
            }
        };
        turns.push(role, parts);
    }

    let mut body = Map::new();
    let system = turns.system_text();
    body.insert("contents".into(), turns.into_json("parts").into());
    if let Some(system) = system {
        body.insert("systemInstruction".into(), json!({ "parts": [{ "text": system }] }));
    }
    if let Some(tools) = request.tools.as_ref().filter(|t| !t.is_empty()) {
        let declarations: Vec<Value> = tools
            .iter()
            .map(|tool| {
                let mut declaration = json!({ "name": tool.function.name });
                if let Some(description) = &tool.function.description {
                    declaration["description"] = description.as_str().into();
                }
                if let Some(parameters) = tool.function.parameters.as_ref().map(schema) {
                    let empty_object = parameters
                        .get("properties")
                        .is_none_or(|p| p.as_object().is_some_and(Map::is_empty));
                    if !empty_object {
                        declaration["parameters"] = parameters;
                    }
                }
                declaration
            })
            .collect();
        body.insert("tools".into(), json!([{ "functionDeclarations": declarations }]));
    }
    if let Some(choice) = &request.tool_choice {
        let config = match choice {
            ToolChoice::Mode(mode) => match mode.as_str() {
                "auto" => json!({ "mode": "AUTO" }),
                "none" => json!({ "mode": "NONE" }),
                "required" => json!({ "mode": "ANY" }),
                other => {
                    return Err(format!(
                        "tool_choice `{}` is not known",
                        other.chars().take(40).collect::<String>()
                    ));
                }
            },
            ToolChoice::Named { function } => {
                json!({ "mode": "ANY", "allowedFunctionNames": [function.name] })
            }
        };
        body.insert("toolConfig".into(), json!({ "functionCallingConfig": config }));
    }
    let mut generation = Map::new();
    if let Some(t) = request.temperature {
        generation.insert("temperature".into(), t.into());
    }
    if let Some(p) = request.top_p {
        generation.insert("topP".into(), p.into());
    }
    if let Some(n) = request.max_output_tokens() {
        generation.insert("maxOutputTokens".into(), n.into());
    }
    let stop = request.stop_sequences();
    if !stop.is_empty() {
        generation.insert("stopSequences".into(), stop.into());
    }
    if !generation.is_empty() {
        body.insert("generationConfig".into(), Value::Object(generation));
    }
    Ok(Value::Object(body))
}

/// A JSON Schema reduced to what Gemini's `Schema` accepts: unknown keys (`$schema`,
/// `additionalProperties`, ...) dropped, `"type": ["string", "null"]` turned into
/// `"type": "string", "nullable": true`.
pub fn schema(value: &Value) -> Value {
    let Value::Object(map) = value else { return value.clone() };
    let mut out = Map::new();
    for (key, item) in map {
        if !SCHEMA_KEYS.contains(&key.as_str()) {
            continue;
        }
        let item = match key.as_str() {
            "properties" => match item {
                Value::Object(props) => {
                    Value::Object(props.iter().map(|(k, v)| (k.clone(), schema(v))).collect())
                }
                other => other.clone(),
            },
            "items" => schema(item),
            "anyOf" => match item {
                Value::Array(options) => options.iter().map(schema).collect(),
                other => other.clone(),
            },
            "type" => match item {
                Value::Array(types) => {
                    if types.iter().any(|t| t == "null") {
                        out.insert("nullable".into(), true.into());
                    }
                    types.iter().find(|t| *t != "null").cloned().unwrap_or_else(|| "string".into())
                }
                other => other.clone(),
            },
            _ => item.clone(),
        };
        out.insert(key.clone(), item);
    }
    Value::Object(out)
}

/// The tool-call id for the `k`-th call of a reply, carrying its thought signature.
pub fn call_id(seed: &str, k: usize, signature: Option<&str>) -> String {
    match signature {
        Some(signature) => format!("call_{seed}_{k}{SIGNATURE_SEPARATOR}{signature}"),
        None => format!("call_{seed}_{k}"),
    }
}

/// The OpenAI finish reason for a Gemini `finishReason`.
pub fn finish_reason(reason: &str, has_tool_calls: bool) -> &'static str {
    match reason {
        "MAX_TOKENS" => "length",
        "SAFETY" | "RECITATION" | "BLOCKLIST" | "PROHIBITED_CONTENT" | "SPII" | "IMAGE_SAFETY" => {
            "content_filter"
        }
        _ if has_tool_calls => "tool_calls",
        _ => "stop",
    }
}

/// OpenAI usage from `usageMetadata` (thinking tokens count as completion tokens).
pub fn usage(metadata: &Value) -> Usage {
    let n = |key: &str| metadata.get(key).and_then(Value::as_u64).unwrap_or(0);
    Usage {
        prompt_tokens: n("promptTokenCount"),
        completion_tokens: n("candidatesTokenCount") + n("thoughtsTokenCount"),
    }
}

/// Text and tool calls of one response's first candidate; `n_tools` numbers the calls.
pub fn candidate_parts(
    body: &Value,
    seed: &str,
    n_tools: &mut usize,
) -> (String, Vec<ToolCallOut>) {
    let mut text = String::new();
    let mut calls = Vec::new();
    let parts = body.pointer("/candidates/0/content/parts").and_then(Value::as_array);
    for part in parts.into_iter().flatten() {
        if let Some(call) = part.get("functionCall") {
            let signature = part.get("thoughtSignature").and_then(Value::as_str);
            calls.push(ToolCallOut {
                id: call_id(seed, *n_tools, signature),
                name: call.get("name").and_then(Value::as_str).unwrap_or("").to_owned(),
                arguments: call
                    .get("args")
                    .map(Value::to_string)
                    .unwrap_or_else(|| "{}".to_owned()),
            });
            *n_tools += 1;
        } else if part.get("thought").and_then(Value::as_bool) != Some(true) {
            text.push_str(part.get("text").and_then(Value::as_str).unwrap_or(""));
        }
    }
    (text, calls)
}

/// The completion for a generateContent reply. `fallback_seed` names the tool calls when
/// the reply has no `responseId`.
pub fn completion(
    body: &Value,
    client_model: impl Fn(Option<&str>) -> String,
    created: u64,
    fallback_seed: &str,
) -> Result<Completion, String> {
    let seed = body.get("responseId").and_then(Value::as_str).unwrap_or(fallback_seed);
    let candidate = body.pointer("/candidates/0");
    let blocked = body.pointer("/promptFeedback/blockReason").is_some();
    if candidate.is_none() && !blocked {
        return Err("the reply has no candidates".to_owned());
    }
    let mut n_tools = 0;
    let (text, tool_calls) = candidate_parts(body, seed, &mut n_tools);
    let reason = candidate.and_then(|c| c.get("finishReason")).and_then(Value::as_str);
    let finish = match reason {
        _ if candidate.is_none() => "content_filter",
        Some(reason) => finish_reason(reason, !tool_calls.is_empty()),
        None => finish_reason("STOP", !tool_calls.is_empty()),
    };
    Ok(Completion {
        id: format!("chatcmpl-{seed}"),
        model: client_model(body.get("modelVersion").and_then(Value::as_str)),
        created,
        text: (!text.is_empty()).then_some(text),
        tool_calls,
        finish_reason: finish,
        usage: body.get("usageMetadata").map(usage),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn translates_system_images_tools_and_results() {
        let request: ChatRequest = serde_json::from_value(json!({
            "model": "gemini/gemini-x",
            "messages": [
                {"role": "system", "content": "You check PDDL."},
                {"role": "user", "content": [
                    {"type": "text", "text": "Frame 1:"},
                    {"type": "image_url", "image_url": {"url": "data:image/jpeg;base64,/9j/4AAQ"}}
                ]},
                {"role": "assistant", "tool_calls": [
                    {"id": "call_r_0~ts~c2lnbmF0dXJl", "type": "function", "function": {"name": "near", "arguments": "{\"a\":\"cube\"}"}}
                ]},
                {"role": "tool", "tool_call_id": "call_r_0~ts~c2lnbmF0dXJl", "content": "{\"near\":true}"},
                {"role": "user", "content": "So?"}
            ],
            "tools": [{"type": "function", "function": {
                "name": "near", "description": "Proximity.",
                "parameters": {"$schema": "x", "type": "object", "additionalProperties": false,
                    "properties": {"a": {"type": ["string", "null"], "description": "object"}}, "required": ["a"]}
            }}, {"type": "function", "function": {"name": "now", "parameters": {"type": "object", "properties": {}}}}],
            "tool_choice": {"type": "function", "function": {"name": "near"}},
            "temperature": 0.0,
            "max_tokens": 256,
            "stop": ["END"]
        }))
        .unwrap();
        assert_eq!(
            request_body(&request).unwrap(),
            json!({
                "contents": [
                    {"role": "user", "parts": [
                        {"text": "Frame 1:"},
                        {"inline_data": {"mime_type": "image/jpeg", "data": "/9j/4AAQ"}}
                    ]},
                    {"role": "model", "parts": [
                        {"functionCall": {"name": "near", "args": {"a": "cube"}}, "thoughtSignature": "c2lnbmF0dXJl"}
                    ]},
                    {"role": "user", "parts": [
                        {"functionResponse": {"name": "near", "response": {"near": true}}},
                        {"text": "So?"}
                    ]}
                ],
                "systemInstruction": {"parts": [{"text": "You check PDDL."}]},
                "tools": [{"functionDeclarations": [
                    {"name": "near", "description": "Proximity.", "parameters": {
                        "type": "object", "required": ["a"],
                        "properties": {"a": {"type": "string", "nullable": true, "description": "object"}}}},
                    {"name": "now"}
                ]}],
                "toolConfig": {"functionCallingConfig": {"mode": "ANY", "allowedFunctionNames": ["near"]}},
                "generationConfig": {"temperature": 0.0, "maxOutputTokens": 256, "stopSequences": ["END"]}
            })
        );
    }

    #[test]
    fn tool_results_must_answer_a_call() {
        let request: ChatRequest = serde_json::from_value(json!({"model": "g/x", "messages": [
            {"role": "tool", "tool_call_id": "nope", "content": "1"}]}))
        .unwrap();
        assert!(request_body(&request).is_err());
    }

    #[test]
    fn translates_replies() {
        let body = json!({
            "candidates": [{"content": {"role": "model", "parts": [
                {"text": "thinking...", "thought": true},
                {"text": "Checking."},
                {"functionCall": {"name": "near", "args": {"a": "cube"}}, "thoughtSignature": "U0lH"}
            ]}, "finishReason": "STOP"}],
            "usageMetadata": {"promptTokenCount": 20, "candidatesTokenCount": 5, "thoughtsTokenCount": 3, "totalTokenCount": 28},
            "modelVersion": "gemini-x-001",
            "responseId": "r1"
        });
        let completion =
            completion(&body, |m| format!("gemini/{}", m.unwrap_or("")), 9, "seed").unwrap();
        assert_eq!(
            completion.to_json(),
            json!({
                "id": "chatcmpl-r1", "object": "chat.completion", "created": 9, "model": "gemini/gemini-x-001",
                "choices": [{"index": 0, "finish_reason": "tool_calls", "message": {
                    "role": "assistant", "content": "Checking.",
                    "tool_calls": [{"id": "call_r1_0~ts~U0lH", "type": "function",
                        "function": {"name": "near", "arguments": "{\"a\":\"cube\"}"}}]
                }}],
                "usage": {"prompt_tokens": 20, "completion_tokens": 8, "total_tokens": 28}
            })
        );
        let blocked = json!({"promptFeedback": {"blockReason": "SAFETY"}});
        assert_eq!(
            super::completion(&blocked, |_| String::new(), 0, "s").unwrap().finish_reason,
            "content_filter"
        );
        assert!(super::completion(&json!({}), |_| String::new(), 0, "s").is_err());
    }
}
