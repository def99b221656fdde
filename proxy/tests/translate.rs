//! The proxy against fake upstreams: the exact requests each provider receives (images,
//! tools, tool results) and the exact OpenAI-shaped replies, plain and streaming.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use common::*;
use serde_json::{Value, json};

fn conversation(model: &str) -> Value {
    json!({
        "model": model,
        "messages": [
            {"role": "system", "content": "You check PDDL."},
            {"role": "user", "content": [
                {"type": "text", "text": "Frame 1:"},
                {"type": "image_url", "image_url": {"url": "data:image/png;base64,iVBORw0KGgo="}}
            ]},
            {"role": "assistant", "content": null, "tool_calls": [
                {"id": "call_1", "type": "function", "function": {"name": "near", "arguments": "{\"a\":\"cube\",\"b\":\"bowl\"}"}}
            ]},
            {"role": "tool", "tool_call_id": "call_1", "content": "{\"near\":true}"}
        ],
        "tools": [{"type": "function", "function": {
            "name": "near", "description": "Whether two objects are close.",
            "parameters": {"type": "object", "properties": {"a": {"type": "string"}, "b": {"type": "string"}}, "required": ["a", "b"]}
        }}],
        "max_tokens": 300
    })
}

fn parsed_events(answer: &Answer) -> Vec<Value> {
    answer
        .events()
        .iter()
        .map(|e| if e == "[DONE]" { json!("[DONE]") } else { serde_json::from_str(e).unwrap() })
        .collect()
}

/// Drops the volatile `created` field of chunks.
fn without_created(mut values: Vec<Value>) -> Vec<Value> {
    for v in &mut values {
        if let Some(map) = v.as_object_mut() {
            map.remove("created");
        }
    }
    values
}

#[tokio::test]
async fn openai_passes_through_with_the_model_renamed() {
    let reply = json!({
        "id": "chatcmpl-1", "object": "chat.completion", "created": 1, "model": "gpt-test-2025",
        "choices": [{"index": 0, "finish_reason": "tool_calls", "message": {"role": "assistant", "content": null,
            "tool_calls": [{"id": "call_2", "type": "function", "function": {"name": "near", "arguments": "{}"}}]}}],
        "usage": {"prompt_tokens": 5, "completion_tokens": 2, "total_tokens": 7},
        "system_fingerprint": "fp_1"
    });
    let upstream = FakeUpstream::start(vec![Reply::ok(reply.clone())]).await;
    let state = state(config_for(&upstream));
    let mut request = conversation("openai/gpt-test");
    request["seed"] = json!(7);
    let answer = chat(&state, request.clone()).await;
    assert_eq!(answer.status, 200, "{}", answer.body);
    assert_eq!(answer.retries(), Some(0));
    let mut expected = reply;
    expected["model"] = json!("openai/gpt-test-2025");
    expected["provider"] = json!("openai");
    assert_eq!(answer.json(), expected);

    let seen = upstream.requests();
    assert_eq!(seen.len(), 1);
    assert_eq!(seen[0].path_and_query, "/v1/chat/completions");
    assert_eq!(seen[0].header("authorization"), Some(format!("Bearer {OPENAI_KEY}").as_str()));
    let mut forwarded = request;
    forwarded["model"] = json!("gpt-test");
    assert_eq!(seen[0].json(), forwarded);
}

#[tokio::test]
async fn openai_stream_passes_through_and_ends_with_done() {
    let chunk = |delta: Value, finish: Value| {
        json!({"id": "c1", "object": "chat.completion.chunk", "created": 1, "model": "gpt-test",
            "choices": [{"index": 0, "delta": delta, "finish_reason": finish}]})
        .to_string()
    };
    let upstream = FakeUpstream::start(vec![Reply::data_events(&[
        chunk(json!({"role": "assistant", "content": ""}), Value::Null),
        chunk(json!({"content": "Hel"}), Value::Null),
        chunk(json!({"content": "lo"}), Value::Null),
        chunk(json!({}), json!("stop")),
        "[DONE]".to_owned(),
    ])])
    .await;
    let state = state(config_for(&upstream));
    let mut request = conversation("openai/gpt-test");
    request["stream"] = json!(true);
    let answer = chat(&state, request).await;
    assert_eq!(answer.status, 200);
    assert_eq!(answer.headers["content-type"], "text/event-stream");
    let events = parsed_events(&answer);
    assert_eq!(events.len(), 5);
    assert_eq!(events[1]["choices"][0]["delta"]["content"], "Hel");
    assert!(events[..4].iter().all(|e| e["model"] == "openai/gpt-test"));
    assert!(events[..4].iter().all(|e| e["provider"] == "openai"));
    assert_eq!(events[4], "[DONE]");
    assert_eq!(upstream.requests()[0].json()["stream"], true);
}

#[tokio::test]
async fn anthropic_messages_request_and_reply() {
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({
        "id": "msg_01", "type": "message", "role": "assistant", "model": "claude-test-2025",
        "content": [
            {"type": "text", "text": "They are close; checking the bowl."},
            {"type": "tool_use", "id": "toolu_02", "name": "near", "input": {"a": "bowl", "b": "table"}}
        ],
        "stop_reason": "tool_use", "stop_sequence": null,
        "usage": {"input_tokens": 120, "output_tokens": 30}
    }))])
    .await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, conversation("anthropic/claude-test")).await;
    assert_eq!(answer.status, 200, "{}", answer.body);

    let seen = upstream.requests();
    assert_eq!(seen[0].path_and_query, "/v1/messages");
    assert_eq!(seen[0].header("x-api-key"), Some(ANTHROPIC_KEY));
    assert_eq!(seen[0].header("anthropic-version"), Some("2023-06-01"));
    assert_eq!(seen[0].header("authorization"), None);
    assert_eq!(
        seen[0].json(),
        json!({
            "model": "claude-test",
            "max_tokens": 300,
            "system": "You check PDDL.",
            "messages": [
                {"role": "user", "content": [
                    {"type": "text", "text": "Frame 1:"},
                    {"type": "image", "source": {"type": "base64", "media_type": "image/png", "data": "iVBORw0KGgo="}}
                ]},
                {"role": "assistant", "content": [
                    {"type": "tool_use", "id": "call_1", "name": "near", "input": {"a": "cube", "b": "bowl"}}
                ]},
                {"role": "user", "content": [
                    {"type": "tool_result", "tool_use_id": "call_1", "content": "{\"near\":true}"}
                ]}
            ],
            "tools": [{"name": "near", "description": "Whether two objects are close.",
                "input_schema": {"type": "object", "properties": {"a": {"type": "string"}, "b": {"type": "string"}}, "required": ["a", "b"]}}]
        })
    );

    let mut reply = answer.json();
    assert!(reply["created"].as_u64().unwrap() > 1_700_000_000);
    reply.as_object_mut().unwrap().remove("created");
    assert_eq!(
        reply,
        json!({
            "id": "msg_01", "object": "chat.completion", "model": "anthropic/claude-test-2025",
            "provider": "anthropic",
            "choices": [{"index": 0, "finish_reason": "tool_calls", "message": {
                "role": "assistant", "content": "They are close; checking the bowl.",
                "tool_calls": [{"id": "toolu_02", "type": "function",
                    "function": {"name": "near", "arguments": "{\"a\":\"bowl\",\"b\":\"table\"}"}}]
            }}],
            "usage": {"prompt_tokens": 120, "completion_tokens": 30, "total_tokens": 150}
        })
    );
}

#[tokio::test]
async fn anthropic_event_stream_becomes_openai_chunks() {
    let upstream = FakeUpstream::start(vec![Reply::named_events(&[
        ("message_start", json!({"type": "message_start", "message": {"id": "msg_s", "type": "message", "role": "assistant",
            "model": "claude-test", "content": [], "stop_reason": null, "usage": {"input_tokens": 50, "output_tokens": 1}}})),
        ("content_block_start", json!({"type": "content_block_start", "index": 0, "content_block": {"type": "text", "text": ""}})),
        ("ping", json!({"type": "ping"})),
        ("content_block_delta", json!({"type": "content_block_delta", "index": 0, "delta": {"type": "text_delta", "text": "Near."}})),
        ("content_block_stop", json!({"type": "content_block_stop", "index": 0})),
        ("content_block_start", json!({"type": "content_block_start", "index": 1, "content_block": {"type": "tool_use", "id": "toolu_s", "name": "near", "input": {}}})),
        ("content_block_delta", json!({"type": "content_block_delta", "index": 1, "delta": {"type": "input_json_delta", "partial_json": "{\"a\": \"cube\","}})),
        ("content_block_delta", json!({"type": "content_block_delta", "index": 1, "delta": {"type": "input_json_delta", "partial_json": " \"b\": \"bowl\"}"}})),
        ("content_block_stop", json!({"type": "content_block_stop", "index": 1})),
        ("message_delta", json!({"type": "message_delta", "delta": {"stop_reason": "tool_use", "stop_sequence": null}, "usage": {"output_tokens": 21}})),
        ("message_stop", json!({"type": "message_stop"})),
    ])])
    .await;
    let state = state(config_for(&upstream));
    let mut request = conversation("anthropic/claude-test");
    request["stream"] = json!(true);
    request["stream_options"] = json!({"include_usage": true});
    let answer = chat(&state, request).await;
    assert_eq!(answer.status, 200);
    assert_eq!(upstream.requests()[0].json()["stream"], true);
    let head = |delta: Value, finish: Value| {
        json!({"id": "msg_s", "object": "chat.completion.chunk", "model": "anthropic/claude-test",
            "provider": "anthropic", "choices": [{"index": 0, "delta": delta, "finish_reason": finish}]})
    };
    let mut events = parsed_events(&answer);
    let done = events.pop().unwrap();
    assert_eq!(done, "[DONE]");
    assert_eq!(
        without_created(events),
        vec![
            head(json!({"role": "assistant", "content": ""}), Value::Null),
            head(json!({"content": "Near."}), Value::Null),
            head(
                json!({"tool_calls": [{"index": 0, "id": "toolu_s", "type": "function", "function": {"name": "near", "arguments": ""}}]}),
                Value::Null
            ),
            head(
                json!({"tool_calls": [{"index": 0, "function": {"arguments": "{\"a\": \"cube\","}}]}),
                Value::Null
            ),
            head(
                json!({"tool_calls": [{"index": 0, "function": {"arguments": " \"b\": \"bowl\"}"}}]}),
                Value::Null
            ),
            head(json!({}), json!("tool_calls")),
            json!({"id": "msg_s", "object": "chat.completion.chunk", "model": "anthropic/claude-test",
                "provider": "anthropic", "choices": [],
                "usage": {"prompt_tokens": 50, "completion_tokens": 21, "total_tokens": 71}}),
        ]
    );
}

#[tokio::test]
async fn gemini_generate_content_request_and_reply() {
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({
        "candidates": [{"content": {"role": "model", "parts": [
            {"text": "Checking."},
            {"functionCall": {"name": "near", "args": {"a": "bowl", "b": "table"}}, "thoughtSignature": "U0lHMQ=="}
        ]}, "finishReason": "STOP", "index": 0}],
        "usageMetadata": {"promptTokenCount": 80, "candidatesTokenCount": 12, "totalTokenCount": 92},
        "modelVersion": "gemini-test-001",
        "responseId": "resp7"
    }))])
    .await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, conversation("gemini/gemini-test")).await;
    assert_eq!(answer.status, 200, "{}", answer.body);

    let seen = upstream.requests();
    assert_eq!(seen[0].path_and_query, "/v1beta/models/gemini-test:generateContent");
    assert_eq!(seen[0].header("x-goog-api-key"), Some(GEMINI_KEY));
    assert_eq!(
        seen[0].json(),
        json!({
            "contents": [
                {"role": "user", "parts": [
                    {"text": "Frame 1:"},
                    {"inline_data": {"mime_type": "image/png", "data": "iVBORw0KGgo="}}
                ]},
                {"role": "model", "parts": [{"functionCall": {"name": "near", "args": {"a": "cube", "b": "bowl"}}}]},
                {"role": "user", "parts": [{"functionResponse": {"name": "near", "response": {"near": true}}}]}
            ],
            "systemInstruction": {"parts": [{"text": "You check PDDL."}]},
            "tools": [{"functionDeclarations": [{"name": "near", "description": "Whether two objects are close.",
                "parameters": {"type": "object", "properties": {"a": {"type": "string"}, "b": {"type": "string"}}, "required": ["a", "b"]}}]}],
            "generationConfig": {"maxOutputTokens": 300}
        })
    );
    let mut reply = answer.json();
    reply.as_object_mut().unwrap().remove("created");
    assert_eq!(
        reply,
        json!({
            "id": "chatcmpl-resp7", "object": "chat.completion", "model": "gemini/gemini-test-001",
            "provider": "gemini",
            "choices": [{"index": 0, "finish_reason": "tool_calls", "message": {
                "role": "assistant", "content": "Checking.",
                "tool_calls": [{"id": "call_resp7_0~ts~U0lHMQ==", "type": "function",
                    "function": {"name": "near", "arguments": "{\"a\":\"bowl\",\"b\":\"table\"}"}}]
            }}],
            "usage": {"prompt_tokens": 80, "completion_tokens": 12, "total_tokens": 92}
        })
    );

    // The tool result goes back with the thought signature restored.
    let next = json!({"model": "gemini/gemini-test", "messages": [
        {"role": "user", "content": "Is the bowl on the table?"},
        reply["choices"][0]["message"].clone(),
        {"role": "tool", "tool_call_id": "call_resp7_0~ts~U0lHMQ==", "content": "true"}
    ]});
    let answer = chat(&state, next).await;
    assert_eq!(answer.status, 200);
    assert_eq!(
        upstream.requests()[1].json()["contents"],
        json!([
            {"role": "user", "parts": [{"text": "Is the bowl on the table?"}]},
            {"role": "model", "parts": [
                {"text": "Checking."},
                {"functionCall": {"name": "near", "args": {"a": "bowl", "b": "table"}}, "thoughtSignature": "U0lHMQ=="}
            ]},
            {"role": "user", "parts": [{"functionResponse": {"name": "near", "response": {"output": true}}}]}
        ])
    );
}

#[tokio::test]
async fn gemini_sse_stream_becomes_openai_chunks() {
    let upstream = FakeUpstream::start(vec![Reply::data_events(&[
        json!({"candidates": [{"content": {"role": "model", "parts": [{"text": "Ne"}]}}], "modelVersion": "gemini-test", "responseId": "rs"}).to_string(),
        json!({"candidates": [{"content": {"role": "model", "parts": [{"text": "ar."}, {"functionCall": {"name": "near", "args": {"a": "cube"}}}]}}]}).to_string(),
        json!({"candidates": [{"content": {"role": "model", "parts": [{"text": ""}]}, "finishReason": "STOP"}],
            "usageMetadata": {"promptTokenCount": 9, "candidatesTokenCount": 4, "totalTokenCount": 13}}).to_string(),
    ])])
    .await;
    let state = state(config_for(&upstream));
    let mut request = conversation("gemini/gemini-test");
    request["stream"] = json!(true);
    request["stream_options"] = json!({"include_usage": true});
    let answer = chat(&state, request).await;
    assert_eq!(answer.status, 200);
    let seen = upstream.requests();
    assert_eq!(seen[0].path_and_query, "/v1beta/models/gemini-test:streamGenerateContent?alt=sse");
    assert_eq!(seen[0].header("x-goog-api-key"), Some(GEMINI_KEY));
    let head = |delta: Value, finish: Value| {
        json!({"id": "chatcmpl-rs", "object": "chat.completion.chunk", "model": "gemini/gemini-test",
            "provider": "gemini", "choices": [{"index": 0, "delta": delta, "finish_reason": finish}]})
    };
    assert_eq!(
        without_created(parsed_events(&answer)),
        vec![
            head(json!({"role": "assistant", "content": ""}), Value::Null),
            head(json!({"content": "Ne"}), Value::Null),
            head(json!({"content": "ar."}), Value::Null),
            head(
                json!({"tool_calls": [{"index": 0, "id": "call_rs_0", "type": "function", "function": {"name": "near", "arguments": "{\"a\":\"cube\"}"}}]}),
                Value::Null
            ),
            head(json!({}), json!("tool_calls")),
            json!({"id": "chatcmpl-rs", "object": "chat.completion.chunk", "model": "gemini/gemini-test",
                "provider": "gemini", "choices": [],
                "usage": {"prompt_tokens": 9, "completion_tokens": 4, "total_tokens": 13}}),
            json!("[DONE]"),
        ]
    );
}

#[tokio::test]
async fn models_and_health() {
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let mut config = config_for(&upstream);
    config.endpoints.push(Endpoint {
        models: Some(vec!["llava:13b".into()]),
        ..endpoint("ollama", EndpointKind::OpenAi, upstream.url(), None)
    });
    let state = state(config);
    let answer = send(&state, "GET", "/v1/models", &[], None).await;
    assert_eq!(answer.status, 200);
    let ids: Vec<Value> =
        answer.json()["data"].as_array().unwrap().iter().map(|m| m["id"].clone()).collect();
    assert_eq!(
        ids,
        [
            json!("openai/scn-gpt"),
            json!("anthropic/scn-claude"),
            json!("gemini/scn-gemini"),
            json!("ollama/llava:13b")
        ]
    );
    assert_eq!(answer.json()["object"], "list");
    assert_eq!(answer.json()["data"][3]["owned_by"], "ollama");
    assert_eq!(answer.json()["errors"], json!([]));
    let health = send(&state, "GET", "/healthz", &[], None).await;
    assert_eq!(health.json(), json!({"status": "ok"}));
}

#[tokio::test]
async fn keyless_local_endpoint_sends_no_authorization() {
    let upstream =
        FakeUpstream::start(vec![Reply::ok(json!({"model": "llava:13b", "choices": []}))]).await;
    let config = Config {
        endpoints: vec![Endpoint {
            models: Some(vec!["llava:13b".into()]),
            ..endpoint("ollama", EndpointKind::OpenAi, format!("{}/v1", upstream.url()), None)
        }],
        limits: test_limits(),
        ..Default::default()
    };
    let state = state(config);
    let answer = chat(
        &state,
        json!({"model": "ollama/llava:13b", "messages": [{"role": "user", "content": "hi"}]}),
    )
    .await;
    assert_eq!(answer.status, 200);
    assert_eq!(answer.json()["model"], "ollama/llava:13b");
    assert_eq!(upstream.requests()[0].header("authorization"), None);
}
