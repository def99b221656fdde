//! A fake provider that answers from what it is asked, in the wire format of the path it is
//! called on (OpenAI Chat Completions, Anthropic Messages or Gemini generateContent, plain
//! or streamed), so that a whole conversation can run against it in any order.
//!
//! The answer depends only on the request:
//! - with tools and no earlier tool-call turn: text and one call `locate {"object": "cube"}`;
//! - with tools after one tool-call turn: two calls, `near {"a": "cube", "b": "bowl"}` and
//!   `locate {"object": "bowl"}`;
//! - with tools after two or more: `done after N rounds: <the tool results, joined by " | ">`;
//! - else, with images: `saw N image(s): <media type> <base64>, ...` (what arrived, exactly);
//! - else: `echo: <the last user text>`.
//!
//! A last user text containing `scenario:truncate` gets a reply cut off before its end
//! (the stream closes early; a plain body breaks off), `scenario:stall` one that pauses
//! [`STALL`] between stream events (a plain reply waits that long first), and
//! `scenario:fail` a 400 with the provider's error body whose message is [`FAIL_MESSAGE`].
//!
//! It also answers the model lists (`GET /v1/models` in OpenAI's shape, or Anthropic's when
//! the request has an `anthropic-version` header; `GET /v1beta/models` in Gemini's) with
//! [`LISTED`]'s name for the format (Gemini's list adds an embedding model, which cannot
//! chat).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)] // Test code fails by panicking.

use std::time::Duration;

use serde_json::{Value, json};

use super::{Recorded, Reply};

/// The provider message of a `scenario:fail` reply.
pub const FAIL_MESSAGE: &str = "the fake provider refuses this request (scenario:fail)";

/// The pause of a `scenario:stall` reply.
pub const STALL: Duration = Duration::from_secs(3);

/// Token counts every scenario reply reports.
pub const PROMPT_TOKENS: u64 = 21;
/// Token counts every scenario reply reports.
pub const COMPLETION_TOKENS: u64 = 8;

/// The model each format's list names (`scn-gpt`, `scn-claude`, `scn-gemini`).
pub const LISTED: [(Format, &str); 3] = [
    (Format::OpenAi, "scn-gpt"),
    (Format::Anthropic, "scn-claude"),
    (Format::Gemini, "scn-gemini"),
];

/// The model list a `GET` for one asks, in its format.
pub fn model_list(recorded: &Recorded) -> Option<Reply> {
    if recorded.method != "GET" {
        return None;
    }
    let path = recorded.path_and_query.split('?').next().unwrap_or_default();
    if path.ends_with("/v1beta/models") {
        return Some(Reply::ok(json!({"models": [
            {"name": "models/scn-gemini", "displayName": "Scenario Gemini",
             "supportedGenerationMethods": ["generateContent", "countTokens"]},
            {"name": "models/scn-embedding", "supportedGenerationMethods": ["embedContent"]}]})));
    }
    if !path.ends_with("/v1/models") {
        return None;
    }
    Some(if recorded.header("anthropic-version").is_some() {
        Reply::ok(json!({"data": [{"type": "model", "id": "scn-claude",
            "display_name": "Scenario Claude", "created_at": "2025-01-01T00:00:00Z"}],
            "has_more": false}))
    } else {
        Reply::ok(json!({"object": "list", "data": [
            {"id": "scn-gpt", "object": "model", "created": 1700000000, "owned_by": "fake"}]}))
    })
}

/// The wire format of a request, from its path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `POST .../chat/completions`.
    OpenAi,
    /// `POST .../v1/messages`.
    Anthropic,
    /// `POST .../models/{model}:generateContent` or `:streamGenerateContent?alt=sse`.
    Gemini,
}

/// What a request asked, read from any of the three formats.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Asked {
    /// The upstream model name.
    pub model: String,
    /// Whether an event stream was asked for.
    pub stream: bool,
    /// OpenAI's `stream_options.include_usage`.
    pub include_usage: bool,
    /// Whether tools were offered.
    pub has_tools: bool,
    /// Earlier assistant turns that called tools.
    pub tool_rounds: usize,
    /// The tool results sent back, in order, as text.
    pub tool_results: Vec<String>,
    /// The images, as (media type, base64).
    pub images: Vec<(String, String)>,
    /// The last text of a user turn.
    pub last_text: String,
}

/// The format a path speaks, if any.
pub fn format_of(path: &str) -> Option<Format> {
    if path.ends_with("/chat/completions") {
        Some(Format::OpenAi)
    } else if path.ends_with("/v1/messages") {
        Some(Format::Anthropic)
    } else if path.contains(":generateContent") || path.contains(":streamGenerateContent") {
        Some(Format::Gemini)
    } else {
        None
    }
}

fn text_of(content: &Value) -> String {
    match content {
        Value::String(text) => text.clone(),
        Value::Array(blocks) => blocks
            .iter()
            .filter_map(|b| b.get("text").and_then(Value::as_str))
            .collect::<Vec<_>>()
            .join(""),
        other => other.to_string(),
    }
}

/// Reads a request of `format` (path and JSON body).
pub fn read(format: Format, path: &str, body: &Value) -> Asked {
    let mut asked = Asked::default();
    let list = |v: Option<&Value>| v.and_then(Value::as_array).cloned().unwrap_or_default();
    match format {
        Format::OpenAi => {
            asked.model = body["model"].as_str().unwrap_or("").to_owned();
            asked.stream = body["stream"] == true;
            asked.include_usage =
                body.pointer("/stream_options/include_usage") == Some(&json!(true));
            asked.has_tools = !list(body.get("tools")).is_empty();
            for message in list(body.get("messages")) {
                match message["role"].as_str() {
                    Some("user") => match &message["content"] {
                        Value::String(text) => asked.last_text = text.clone(),
                        Value::Array(parts) => {
                            for part in parts {
                                match part["type"].as_str() {
                                    Some("text") => {
                                        asked.last_text = part["text"].as_str().unwrap().to_owned();
                                    }
                                    Some("image_url") => {
                                        let url = part["image_url"]["url"].as_str().unwrap();
                                        let (meta, data) = url.split_once(',').unwrap();
                                        let media = meta
                                            .strip_prefix("data:")
                                            .and_then(|m| m.strip_suffix(";base64"))
                                            .unwrap();
                                        asked.images.push((media.to_owned(), data.to_owned()));
                                    }
                                    _ => {}
                                }
                            }
                        }
                        _ => {}
                    },
                    Some("assistant") if !list(message.get("tool_calls")).is_empty() => {
                        asked.tool_rounds += 1;
                    }
                    Some("tool") => asked.tool_results.push(text_of(&message["content"])),
                    _ => {}
                }
            }
        }
        Format::Anthropic => {
            asked.model = body["model"].as_str().unwrap_or("").to_owned();
            asked.stream = body["stream"] == true;
            asked.has_tools = !list(body.get("tools")).is_empty();
            for message in list(body.get("messages")) {
                let blocks = match &message["content"] {
                    Value::String(text) => vec![json!({"type": "text", "text": text})],
                    other => list(Some(other)),
                };
                match message["role"].as_str() {
                    Some("user") => {
                        for block in blocks {
                            match block["type"].as_str() {
                                Some("text") => {
                                    asked.last_text = block["text"].as_str().unwrap().to_owned();
                                }
                                Some("image") => asked.images.push((
                                    block["source"]["media_type"].as_str().unwrap().to_owned(),
                                    block["source"]["data"].as_str().unwrap().to_owned(),
                                )),
                                Some("tool_result") => {
                                    asked.tool_results.push(text_of(&block["content"]));
                                }
                                _ => {}
                            }
                        }
                    }
                    Some("assistant") if blocks.iter().any(|b| b["type"] == "tool_use") => {
                        asked.tool_rounds += 1;
                    }
                    _ => {}
                }
            }
        }
        Format::Gemini => {
            let after = path.split_once("/models/").map_or("", |(_, rest)| rest);
            asked.model = after.split(':').next().unwrap_or("").to_owned();
            asked.stream = path.contains(":streamGenerateContent");
            asked.has_tools = body
                .pointer("/tools/0/functionDeclarations")
                .and_then(Value::as_array)
                .is_some_and(|d| !d.is_empty());
            for content in list(body.get("contents")) {
                let parts = list(content.get("parts"));
                match content["role"].as_str() {
                    Some("user") => {
                        for part in parts {
                            if let Some(text) = part["text"].as_str() {
                                asked.last_text = text.to_owned();
                            } else if let Some(image) = part.get("inline_data") {
                                asked.images.push((
                                    image["mime_type"].as_str().unwrap().to_owned(),
                                    image["data"].as_str().unwrap().to_owned(),
                                ));
                            } else if let Some(response) = part.get("functionResponse") {
                                asked.tool_results.push(response["response"].to_string());
                            }
                        }
                    }
                    Some("model") if parts.iter().any(|p| p.get("functionCall").is_some()) => {
                        asked.tool_rounds += 1;
                    }
                    _ => {}
                }
            }
        }
    }
    asked
}

/// What the fake model says: text, tool calls (name, arguments), and whether it was cut.
#[derive(Clone, Debug, PartialEq)]
pub struct Said {
    /// The text, if any.
    pub text: Option<String>,
    /// The tool calls.
    pub calls: Vec<(&'static str, Value)>,
}

/// The model's answer to `asked` (see the module doc).
pub fn answer(asked: &Asked) -> Said {
    if asked.has_tools {
        return match asked.tool_rounds {
            0 => Said {
                text: Some("Looking for the cube.".to_owned()),
                calls: vec![("locate", json!({"object": "cube"}))],
            },
            1 => Said {
                text: None,
                calls: vec![
                    ("near", json!({"a": "cube", "b": "bowl"})),
                    ("locate", json!({"object": "bowl"})),
                ],
            },
            n => Said {
                text: Some(format!("done after {n} rounds: {}", asked.tool_results.join(" | "))),
                calls: vec![],
            },
        };
    }
    let text = if asked.images.is_empty() {
        format!("echo: {}", asked.last_text)
    } else {
        let seen: Vec<String> = asked.images.iter().map(|(m, d)| format!("{m} {d}")).collect();
        format!("saw {} image(s): {}", asked.images.len(), seen.join(", "))
    };
    Said { text: Some(text), calls: vec![] }
}

/// The reply to a recorded request.
pub fn reply(recorded: &Recorded) -> Reply {
    if let Some(list) = model_list(recorded) {
        return list;
    }
    let path = recorded.path_and_query.as_str();
    let Some(format) = format_of(path) else {
        return Reply::status(404, json!({"error": {"message": "no such endpoint"}}));
    };
    let body: Value = serde_json::from_slice(&recorded.body).unwrap_or(Value::Null);
    let asked = read(format, path, &body);
    if asked.last_text.contains("scenario:fail") {
        let error = match format {
            Format::OpenAi => {
                json!({"error": {"message": FAIL_MESSAGE, "type": "invalid_request_error", "code": null}})
            }
            Format::Anthropic => {
                json!({"type": "error", "error": {"type": "invalid_request_error", "message": FAIL_MESSAGE}})
            }
            Format::Gemini => {
                json!({"error": {"code": 400, "message": FAIL_MESSAGE, "status": "INVALID_ARGUMENT"}})
            }
        };
        return Reply::status(400, error);
    }
    let truncate = asked.last_text.contains("scenario:truncate");
    let said = answer(&asked);
    let reply = formatted(format, &asked, &said, truncate);
    if !asked.last_text.contains("scenario:stall") {
        return reply;
    }
    match reply {
        Reply::Sse { pieces, .. } => Reply::Sse { pieces, delay: STALL },
        other => Reply::Slow { delay: STALL, then: Box::new(other) },
    }
}

/// `said` in the wire format of `format`, plain or streamed as `asked` wants.
fn formatted(format: Format, asked: &Asked, said: &Said, truncate: bool) -> Reply {
    let round = asked.tool_rounds;
    match (format, asked.stream) {
        (Format::OpenAi, false) => openai_plain(asked, said, round, truncate),
        (Format::OpenAi, true) => openai_stream(asked, said, round, truncate),
        (Format::Anthropic, false) => anthropic_plain(asked, said, round, truncate),
        (Format::Anthropic, true) => anthropic_stream(asked, said, round, truncate),
        (Format::Gemini, false) => gemini_plain(asked, said, round, truncate),
        (Format::Gemini, true) => gemini_stream(asked, said, round, truncate),
    }
}

/// A fake model of the pipeline's questions: per prompt stage, the texts to answer with, in
/// order (the last one repeats). Concurrent questions of one stage get its texts in arrival
/// order, so a stage's texts should be interchangeable when questions may overlap.
#[derive(Clone, Debug, Default)]
pub struct StageReplies {
    texts: std::sync::Arc<
        std::sync::Mutex<std::collections::BTreeMap<String, std::collections::VecDeque<String>>>,
    >,
    /// Requests answered per stage, and the images they carried.
    pub seen: std::sync::Arc<std::sync::Mutex<std::collections::BTreeMap<String, (usize, usize)>>>,
}

impl StageReplies {
    /// The model's replies of a pddl-art run record (`run.json`): each `asked` event's stage
    /// and reply text.
    pub fn from_record(record: &Value) -> StageReplies {
        let mut texts: std::collections::BTreeMap<String, std::collections::VecDeque<String>> =
            Default::default();
        for event in record["events"].as_array().into_iter().flatten() {
            if event["event"] == "asked"
                && let (Some(stage), Some(text)) = (
                    event.pointer("/question/stage").and_then(Value::as_str),
                    event.pointer("/reply/Ok/text").and_then(Value::as_str),
                )
            {
                // NL2PLAN's questions share one tag; their prompts are per stage and step.
                let stage =
                    match (stage, event.pointer("/question/step/kind").and_then(Value::as_str)) {
                        ("nl2plan", Some("feedback")) => "nl2plan_feedback".to_owned(),
                        ("nl2plan", _) => format!(
                            "nl2plan_{}",
                            event
                                .pointer("/question/nl2plan/kind")
                                .and_then(Value::as_str)
                                .unwrap_or("")
                        ),
                        (other, _) => other.to_owned(),
                    };
                texts.entry(stage).or_default().push_back(text.to_owned());
            }
        }
        StageReplies {
            texts: std::sync::Arc::new(std::sync::Mutex::new(texts)),
            seen: Default::default(),
        }
    }

    /// Stages with texts.
    pub fn stages(&self) -> Vec<String> {
        self.texts.lock().unwrap().keys().cloned().collect()
    }

    /// The reply to a request.
    pub fn reply(&self, recorded: &Recorded) -> Reply {
        let path = recorded.path_and_query.as_str();
        let Some(format) = format_of(path) else {
            return Reply::status(404, json!({"error": {"message": "no such endpoint"}}));
        };
        let body: Value = serde_json::from_slice(&recorded.body).unwrap_or(Value::Null);
        let asked = read(format, path, &body);
        let raw = String::from_utf8_lossy(&recorded.body);
        // The question's prompt, not the system prompt (which may come first).
        let stage = raw
            .split("pddl-art prompt: ")
            .skip(1)
            .filter_map(|rest| rest.split([',', ' ']).next())
            .find(|stage| *stage != "system")
            .unwrap_or("")
            .trim()
            .to_owned();
        {
            let mut seen = self.seen.lock().unwrap();
            let entry = seen.entry(stage.clone()).or_default();
            entry.0 += 1;
            entry.1 += asked.images.len();
        }
        let text = {
            let mut texts = self.texts.lock().unwrap();
            match texts.get_mut(&stage) {
                Some(queue) if queue.len() > 1 => queue.pop_front(),
                Some(queue) => queue.front().cloned(),
                None => None,
            }
        };
        let Some(text) = text else {
            let message = format!("the fake model has no reply for the stage `{stage}`");
            return Reply::status(400, json!({"error": {"message": message}}));
        };
        formatted(format, &asked, &Said { text: Some(text), calls: vec![] }, false)
    }
}

/// A text split in two (at a character boundary), for streaming in pieces.
fn halves(text: &str) -> (String, String) {
    let n = text.chars().count() / 2;
    (text.chars().take(n).collect(), text.chars().skip(n).collect())
}

fn plain(body: Value, truncate: bool) -> Reply {
    if truncate {
        let text = body.to_string();
        Reply::JsonCut { prefix: text[..text.len() / 2].to_owned() }
    } else {
        Reply::ok(body)
    }
}

fn openai_plain(asked: &Asked, said: &Said, round: usize, truncate: bool) -> Reply {
    let mut message = json!({"role": "assistant", "content": said.text});
    if !said.calls.is_empty() {
        message["tool_calls"] = said
            .calls
            .iter()
            .enumerate()
            .map(|(k, (name, args))| {
                json!({"id": format!("call_{round}_{k}"), "type": "function",
                    "function": {"name": name, "arguments": args.to_string()}})
            })
            .collect();
    }
    let finish = if said.calls.is_empty() { "stop" } else { "tool_calls" };
    let body = json!({
        "id": format!("chatcmpl-scn{round}"), "object": "chat.completion", "created": 1,
        "model": asked.model,
        "choices": [{"index": 0, "message": message, "finish_reason": finish}],
        "usage": {"prompt_tokens": PROMPT_TOKENS, "completion_tokens": COMPLETION_TOKENS,
            "total_tokens": PROMPT_TOKENS + COMPLETION_TOKENS}
    });
    plain(body, truncate)
}

fn openai_stream(asked: &Asked, said: &Said, round: usize, truncate: bool) -> Reply {
    let chunk = |delta: Value, finish: Value| {
        json!({"id": format!("chatcmpl-scn{round}"), "object": "chat.completion.chunk",
            "created": 1, "model": asked.model,
            "choices": [{"index": 0, "delta": delta, "finish_reason": finish}]})
        .to_string()
    };
    let mut data = vec![chunk(json!({"role": "assistant", "content": ""}), Value::Null)];
    if let Some(text) = &said.text {
        let (a, b) = halves(text);
        data.push(chunk(json!({"content": a}), Value::Null));
        if truncate {
            return Reply::data_events(&data);
        }
        data.push(chunk(json!({"content": b}), Value::Null));
    }
    for (k, (name, args)) in said.calls.iter().enumerate() {
        data.push(chunk(
            json!({"tool_calls": [{"index": k, "id": format!("call_{round}_{k}"), "type": "function",
                "function": {"name": name, "arguments": ""}}]}),
            Value::Null,
        ));
        let (a, b) = halves(&args.to_string());
        for piece in [a, b] {
            data.push(chunk(
                json!({"tool_calls": [{"index": k, "function": {"arguments": piece}}]}),
                Value::Null,
            ));
        }
    }
    let finish = if said.calls.is_empty() { "stop" } else { "tool_calls" };
    data.push(chunk(json!({}), json!(finish)));
    if asked.include_usage {
        data.push(
            json!({"id": format!("chatcmpl-scn{round}"), "object": "chat.completion.chunk",
                "created": 1, "model": asked.model, "choices": [],
                "usage": {"prompt_tokens": PROMPT_TOKENS, "completion_tokens": COMPLETION_TOKENS,
                    "total_tokens": PROMPT_TOKENS + COMPLETION_TOKENS}})
            .to_string(),
        );
    }
    data.push("[DONE]".to_owned());
    Reply::data_events(&data)
}

fn anthropic_plain(asked: &Asked, said: &Said, round: usize, truncate: bool) -> Reply {
    let mut content = Vec::new();
    if let Some(text) = &said.text {
        content.push(json!({"type": "text", "text": text}));
    }
    for (k, (name, args)) in said.calls.iter().enumerate() {
        content.push(json!({"type": "tool_use", "id": format!("toolu_{round}_{k}"), "name": name, "input": args}));
    }
    let stop = if said.calls.is_empty() { "end_turn" } else { "tool_use" };
    let body = json!({
        "id": format!("msg_scn{round}"), "type": "message", "role": "assistant", "model": asked.model,
        "content": content, "stop_reason": stop, "stop_sequence": null,
        "usage": {"input_tokens": PROMPT_TOKENS, "output_tokens": COMPLETION_TOKENS}
    });
    plain(body, truncate)
}

fn anthropic_stream(asked: &Asked, said: &Said, round: usize, truncate: bool) -> Reply {
    let mut events: Vec<(&str, Value)> = vec![(
        "message_start",
        json!({"type": "message_start", "message": {"id": format!("msg_scn{round}"), "type": "message",
            "role": "assistant", "model": asked.model, "content": [], "stop_reason": null,
            "usage": {"input_tokens": PROMPT_TOKENS, "output_tokens": 1}}}),
    )];
    let mut block_idx = 0;
    if let Some(text) = &said.text {
        events.push((
            "content_block_start",
            json!({"type": "content_block_start", "index": block_idx, "content_block": {"type": "text", "text": ""}}),
        ));
        events.push(("ping", json!({"type": "ping"})));
        let (a, b) = halves(text);
        for (piece_idx, piece) in [a, b].into_iter().enumerate() {
            events.push((
                "content_block_delta",
                json!({"type": "content_block_delta", "index": block_idx, "delta": {"type": "text_delta", "text": piece}}),
            ));
            if truncate && piece_idx == 0 {
                return named(&events);
            }
        }
        events.push((
            "content_block_stop",
            json!({"type": "content_block_stop", "index": block_idx}),
        ));
        block_idx += 1;
    }
    for (k, (name, args)) in said.calls.iter().enumerate() {
        events.push((
            "content_block_start",
            json!({"type": "content_block_start", "index": block_idx, "content_block": {
                "type": "tool_use", "id": format!("toolu_{round}_{k}"), "name": name, "input": {}}}),
        ));
        let (a, b) = halves(&args.to_string());
        for piece in [a, b] {
            events.push((
                "content_block_delta",
                json!({"type": "content_block_delta", "index": block_idx, "delta": {"type": "input_json_delta", "partial_json": piece}}),
            ));
        }
        events.push((
            "content_block_stop",
            json!({"type": "content_block_stop", "index": block_idx}),
        ));
        block_idx += 1;
    }
    let stop = if said.calls.is_empty() { "end_turn" } else { "tool_use" };
    events.push((
        "message_delta",
        json!({"type": "message_delta", "delta": {"stop_reason": stop, "stop_sequence": null},
            "usage": {"output_tokens": COMPLETION_TOKENS}}),
    ));
    events.push(("message_stop", json!({"type": "message_stop"})));
    named(&events)
}

fn named(events: &[(&str, Value)]) -> Reply {
    Reply::named_events(events)
}

fn gemini_parts(text: Option<&str>, calls: &[(&'static str, Value)]) -> Vec<Value> {
    let mut parts: Vec<Value> =
        text.filter(|t| !t.is_empty()).map(|t| json!({"text": t})).into_iter().collect();
    parts.extend(
        calls.iter().map(|(name, args)| json!({"functionCall": {"name": name, "args": args}})),
    );
    parts
}

fn gemini_usage() -> Value {
    json!({"promptTokenCount": PROMPT_TOKENS, "candidatesTokenCount": COMPLETION_TOKENS,
        "totalTokenCount": PROMPT_TOKENS + COMPLETION_TOKENS})
}

fn gemini_plain(asked: &Asked, said: &Said, round: usize, truncate: bool) -> Reply {
    let body = json!({
        "candidates": [{"content": {"role": "model", "parts": gemini_parts(said.text.as_deref(), &said.calls)},
            "finishReason": "STOP", "index": 0}],
        "usageMetadata": gemini_usage(),
        "modelVersion": asked.model,
        "responseId": format!("scn{round}")
    });
    plain(body, truncate)
}

fn gemini_stream(asked: &Asked, said: &Said, round: usize, truncate: bool) -> Reply {
    let (a, b) = halves(said.text.as_deref().unwrap_or(""));
    let first = json!({"candidates": [{"content": {"role": "model", "parts": gemini_parts(Some(&a), &[])}}],
        "modelVersion": asked.model, "responseId": format!("scn{round}")});
    if truncate {
        return Reply::data_events(&[first.to_string()]);
    }
    let second = json!({"candidates": [{"content": {"role": "model", "parts": gemini_parts(Some(&b), &said.calls)}}],
        "modelVersion": asked.model, "responseId": format!("scn{round}")});
    let last = json!({"candidates": [{"content": {"role": "model", "parts": [{"text": ""}]}, "finishReason": "STOP"}],
        "usageMetadata": gemini_usage(), "modelVersion": asked.model, "responseId": format!("scn{round}")});
    Reply::data_events(&[first.to_string(), second.to_string(), last.to_string()])
}
