//! The OpenAI Chat Completions format: requests encoded against hand-written JSON, replies
//! and error bodies decoded from hand-written JSON, and round trips.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use common::{jpeg_part, png_part};
use serde_json::json;
use vlm::openai::{decode_error, decode_response, encode_request};
use vlm::{ChatRequest, Message, Part, Role, Sampling, StopReason, ToolSpec, Usage, VlmError};

fn distance_tool() -> ToolSpec {
    ToolSpec::new(
        "distance",
        "Distance between two objects, in metres.",
        json!({
            "type": "object",
            "properties": { "a": { "type": "string" }, "b": { "type": "string" } },
            "required": ["a", "b"]
        }),
    )
}

/// A request with every kind of part: images, a tool call, tool results (ok and error).
fn full_request() -> ChatRequest {
    ChatRequest::new("openai/gpt-4o")
        .with_system("You write PDDL.")
        .with_message(Message::new(
            Role::User,
            vec![Part::text("What is on the table?"), png_part(), jpeg_part()],
        ))
        .with_message(Message::new(
            Role::Assistant,
            vec![
                Part::text("Let me measure."),
                Part::ToolCall {
                    id: "call_1".into(),
                    name: "distance".into(),
                    arguments: json!({ "a": "cube", "b": "bowl" }),
                },
                Part::ToolCall {
                    id: "call_2".into(),
                    name: "distance".into(),
                    arguments: json!("{not json"),
                },
            ],
        ))
        .with_message(Message::new(
            Role::Tool,
            vec![
                Part::ToolResult {
                    call_id: "call_1".into(),
                    content: json!({ "distance_m": 0.25 }),
                    is_error: false,
                },
                Part::ToolResult {
                    call_id: "call_2".into(),
                    content: json!("arguments are not JSON"),
                    is_error: true,
                },
            ],
        ))
        .with_tools(vec![distance_tool()])
        .with_sampling(Sampling {
            temperature: Some(0.0),
            top_p: Some(0.9),
            max_tokens: Some(512),
            seed: Some(7),
            stop: Some(vec!["END".into()]),
        })
}

#[test]
fn a_request_with_images_tools_and_tool_results_encodes_to_openai_json() {
    let expected = json!({
        "model": "openai/gpt-4o",
        "messages": [
            { "role": "system", "content": "You write PDDL." },
            { "role": "user", "content": [
                { "type": "text", "text": "What is on the table?" },
                { "type": "image_url", "image_url": { "url": "data:image/png;base64,iVBORw0KGgowMTIz" } },
                { "type": "image_url", "image_url": { "url": "data:image/jpeg;base64,/9j/4GpwZw==" } }
            ] },
            { "role": "assistant", "content": "Let me measure.", "tool_calls": [
                { "id": "call_1", "type": "function",
                  "function": { "name": "distance", "arguments": "{\"a\":\"cube\",\"b\":\"bowl\"}" } },
                { "id": "call_2", "type": "function",
                  "function": { "name": "distance", "arguments": "{not json" } }
            ] },
            { "role": "tool", "tool_call_id": "call_1", "content": "{\"distance_m\":0.25}" },
            { "role": "tool", "tool_call_id": "call_2", "content": "Error: arguments are not JSON" }
        ],
        "tools": [ { "type": "function", "function": {
            "name": "distance",
            "description": "Distance between two objects, in metres.",
            "parameters": {
                "type": "object",
                "properties": { "a": { "type": "string" }, "b": { "type": "string" } },
                "required": ["a", "b"]
            }
        } } ],
        "temperature": 0.0,
        "top_p": 0.9,
        "max_tokens": 512,
        "seed": 7,
        "stop": ["END"]
    });
    assert_eq!(encode_request(&full_request(), false), expected);
}

#[test]
fn a_one_text_message_is_a_string_and_streaming_asks_for_usage() {
    let req = ChatRequest::new("llava").with_message(Message::user_text("hi"));
    assert_eq!(
        encode_request(&req, true),
        json!({
            "model": "llava",
            "messages": [ { "role": "user", "content": "hi" } ],
            "stream": true,
            "stream_options": { "include_usage": true }
        })
    );
}

#[test]
fn an_assistant_message_of_tool_calls_only_has_null_content() {
    let req = ChatRequest::new("m").with_message(Message::new(
        Role::Assistant,
        vec![Part::ToolCall { id: "c".into(), name: "t".into(), arguments: json!({}) }],
    ));
    let body = encode_request(&req, false);
    assert_eq!(body["messages"][0]["content"], serde_json::Value::Null);
    assert_eq!(body["messages"][0]["tool_calls"][0]["function"]["arguments"], "{}");
}

#[test]
fn text_beside_tool_results_follows_them_as_a_user_message() {
    let req = ChatRequest::new("m").with_message(Message::new(
        Role::Tool,
        vec![
            Part::ToolResult { call_id: "c".into(), content: json!("ok"), is_error: false },
            Part::text("Now decide."),
        ],
    ));
    assert_eq!(
        encode_request(&req, false)["messages"],
        json!([
            { "role": "tool", "tool_call_id": "c", "content": "ok" },
            { "role": "user", "content": "Now decide." }
        ])
    );
}

/// A reply as OpenAI sends it, with fields we do not read.
const TEXT_REPLY: &str = r#"{
  "id": "chatcmpl-123",
  "object": "chat.completion",
  "created": 1741570283,
  "model": "gpt-4o-2024-08-06",
  "choices": [ {
    "index": 0,
    "message": { "role": "assistant", "content": "A red cube and a bowl.", "refusal": null, "annotations": [] },
    "logprobs": null,
    "finish_reason": "stop"
  } ],
  "usage": {
    "prompt_tokens": 1117, "completion_tokens": 46, "total_tokens": 1163,
    "prompt_tokens_details": { "cached_tokens": 0, "audio_tokens": 0 },
    "completion_tokens_details": { "reasoning_tokens": 0 }
  },
  "service_tier": "default",
  "system_fingerprint": "fp_fc9f1d7035"
}"#;

#[test]
fn a_text_reply_decodes_with_usage_model_and_stop_reason() {
    let r = decode_response(TEXT_REPLY.as_bytes()).unwrap();
    assert_eq!(r.message, Message::assistant_text("A red cube and a bowl."));
    assert_eq!(r.stop_reason, StopReason::EndTurn);
    assert_eq!(r.usage, Usage { input_tokens: 1117, output_tokens: 46 });
    assert_eq!(r.model, "gpt-4o-2024-08-06");
    assert_eq!(r.provider, "openai-compatible");
    assert_eq!(r.latency_ms, 0.0);
}

const TOOL_REPLY: &str = r#"{
  "id": "chatcmpl-456", "object": "chat.completion", "model": "gpt-4o", "provider": "openai",
  "choices": [ { "index": 0, "finish_reason": "tool_calls", "message": {
    "role": "assistant", "content": null,
    "tool_calls": [
      { "id": "call_a", "type": "function", "function": { "name": "distance", "arguments": "{\"a\": \"cube\", \"b\": \"bowl\"}" } },
      { "id": "call_b", "type": "function", "function": { "name": "distance", "arguments": "{\"a\": \"cube\"" } },
      { "id": "call_c", "type": "function", "function": { "name": "now", "arguments": "" } }
    ] } } ],
  "usage": { "prompt_tokens": 80, "completion_tokens": 30, "total_tokens": 110 }
}"#;

#[test]
fn tool_call_arguments_are_parsed_from_their_json_string_or_kept_when_malformed() {
    let r = decode_response(TOOL_REPLY.as_bytes()).unwrap();
    assert_eq!(r.stop_reason, StopReason::ToolUse);
    assert_eq!(r.provider, "openai");
    let calls: Vec<_> = r.message.tool_calls().collect();
    assert_eq!(calls.len(), 3);
    assert_eq!(calls[0], ("call_a", "distance", &json!({ "a": "cube", "b": "bowl" })));
    assert_eq!(calls[1], ("call_b", "distance", &json!("{\"a\": \"cube\"")));
    assert_eq!(calls[2], ("call_c", "now", &json!({})));
    assert_eq!(r.message.text(), "");
}

#[test]
fn content_as_parts_and_refusals_decode() {
    let parts = br#"{"choices":[{"message":{"content":[{"type":"text","text":"a"},{"type":"text","text":"b"}]},"finish_reason":"length"}]}"#;
    let r = decode_response(parts).unwrap();
    assert_eq!(r.message.parts, vec![Part::text("a"), Part::text("b")]);
    assert_eq!(r.stop_reason, StopReason::MaxTokens);
    assert_eq!(r.usage, Usage::default());

    let refusal = br#"{"choices":[{"message":{"content":null,"refusal":"I cannot help."},"finish_reason":"stop"}]}"#;
    let r = decode_response(refusal).unwrap();
    assert_eq!(r.message.text(), "I cannot help.");
    assert_eq!(r.stop_reason, StopReason::ContentFilter);

    let odd = br#"{"choices":[{"message":{"content":"x"},"finish_reason":"eos_token"}]}"#;
    assert_eq!(decode_response(odd).unwrap().stop_reason, StopReason::Other("eos_token".into()));
}

#[test]
fn bad_replies_are_malformed_reply_errors() {
    for body in [
        &b"<html>502 Bad Gateway</html>"[..],
        b"",
        b"[1, 2]",
        br#"{"choices": []}"#,
        br#"{"choices": [{"index": 0}]}"#,
        br#"{"choices": [{"message": {"content": 3}}]}"#,
        br#"{"choices": [{"message": {"tool_calls": [{"id": "x"}]}}]}"#,
        br#"{"error": {"message": "model overloaded"}}"#,
    ] {
        match decode_response(body) {
            Err(VlmError::MalformedReply { detail }) => assert!(!detail.is_empty()),
            other => panic!("{:?}: {other:?}", String::from_utf8_lossy(body)),
        }
    }
}

#[test]
fn error_bodies_give_the_providers_message() {
    let openai = br#"{"error":{"message":"Incorrect API key provided.","type":"invalid_request_error","code":"invalid_api_key"}}"#;
    assert_eq!(
        decode_error(401, openai, None),
        VlmError::Http { status: 401, message: "Incorrect API key provided.".into() }
    );
    assert_eq!(
        decode_error(500, b"upstream exploded\n", None),
        VlmError::Http { status: 500, message: "upstream exploded".into() }
    );
    assert_eq!(
        decode_error(503, b"", None),
        VlmError::Http { status: 503, message: "HTTP status 503 with an empty body".into() }
    );
    assert_eq!(
        decode_error(429, openai, Some(2.5)),
        VlmError::RateLimited { retry_after_secs: Some(2.5) }
    );
    let long = "x".repeat(5000);
    match decode_error(500, long.as_bytes(), None) {
        VlmError::Http { message, .. } => assert_eq!(message.chars().count(), 2001),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_decoded_reply_encodes_back_to_the_same_assistant_message() {
    let r = decode_response(TOOL_REPLY.as_bytes()).unwrap();
    let req = ChatRequest::new("m").with_message(r.message);
    let sent = &encode_request(&req, false)["messages"][0];
    let original: serde_json::Value = serde_json::from_str(TOOL_REPLY).unwrap();
    let original = &original["choices"][0]["message"];
    assert_eq!(sent["content"], original["content"]);
    for (s, o) in sent["tool_calls"]
        .as_array()
        .unwrap()
        .iter()
        .zip(original["tool_calls"].as_array().unwrap())
    {
        assert_eq!(s["id"], o["id"]);
        assert_eq!(s["function"]["name"], o["function"]["name"]);
        let parsed = |v: &serde_json::Value| -> serde_json::Value {
            let text = v["function"]["arguments"].as_str().unwrap();
            serde_json::from_str(text).unwrap_or_else(|_| json!(text))
        };
        // Valid arguments keep their meaning; malformed ones are sent back verbatim.
        if o["id"] == "call_c" {
            assert_eq!(parsed(s), json!({}));
        } else {
            assert_eq!(parsed(s), parsed(o));
        }
    }
}

#[test]
fn requests_round_trip_through_serde_with_images_as_base64() {
    let req = full_request();
    let text = serde_json::to_string(&req).unwrap();
    assert!(text.contains("\"iVBORw0KGgowMTIz\""), "{text}");
    let back: ChatRequest = serde_json::from_str(&text).unwrap();
    assert_eq!(back, req);
}

#[test]
fn image_types_are_sniffed_and_named() {
    assert_eq!(vlm::ImageType::sniff(common::PNG), Some(vlm::ImageType::Png));
    assert_eq!(vlm::ImageType::sniff(common::JPEG), Some(vlm::ImageType::Jpeg));
    assert_eq!(vlm::ImageType::sniff(b"GIF89a"), None);
    assert_eq!(vlm::ImageType::from_mime("image/jpg"), Some(vlm::ImageType::Jpeg));
}
