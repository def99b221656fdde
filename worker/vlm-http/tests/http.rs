//! The HTTP client against a fake OpenAI-compatible server on 127.0.0.1: text, images (the
//! exact JSON received), a tool-call round trip, 429, 500, garbage, timeouts, streams whole
//! and truncated. Nothing leaves loopback.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::time::Duration;

use serde_json::{Value, json};
use test_support::fake_http::{Reply, serve};
use tokio::net::TcpListener;
use vlm::{
    ChatRequest, FnToolSet, ImageType, Message, Outcome, Part, Role, StopReason, ToolSpec, Usage,
    VlmClient, VlmError, run_tools,
};
use vlm_http::{HttpClient, HttpConfig};

fn ok_json(body: &Value) -> Reply {
    Reply::json(200, body)
}

fn text_reply(text: &str) -> Value {
    json!({
        "id": "chatcmpl-1", "object": "chat.completion", "created": 1, "model": "fake-model",
        "choices": [ { "index": 0, "message": { "role": "assistant", "content": text }, "finish_reason": "stop" } ],
        "usage": { "prompt_tokens": 12, "completion_tokens": 3, "total_tokens": 15 }
    })
}

fn client(base_url: &str, stream: bool) -> HttpClient {
    HttpClient::new(HttpConfig {
        base_url: base_url.to_owned(),
        api_key_or_token: Some("proxy-token-123".into()),
        timeout_secs: 5.0,
        stream,
        provider: None,
    })
    .unwrap()
}

fn ask(text: &str) -> ChatRequest {
    ChatRequest::new("fake/model").with_message(Message::user_text(text))
}

#[tokio::test]
async fn a_text_reply_arrives_with_usage_and_latency() {
    let (base_url, log) = serve(vec![ok_json(&text_reply("Hello."))]);
    let r = client(&base_url, false).chat(&ask("Hi")).await.unwrap();
    assert_eq!(r.message, Message::assistant_text("Hello."));
    assert_eq!(r.stop_reason, StopReason::EndTurn);
    assert_eq!(r.usage, Usage { input_tokens: 12, output_tokens: 3 });
    assert_eq!(r.model, "fake-model");
    assert_eq!(r.provider, "openai-compatible");
    assert!(r.latency_ms > 0.0);
    let log = log.lock().unwrap();
    assert_eq!(log[0].request_line, "POST /v1/chat/completions HTTP/1.1");
    assert_eq!(log[0].header("authorization"), Some("Bearer proxy-token-123"));
    assert_eq!(log[0].header("content-type"), Some("application/json"));
    assert_eq!(
        log[0].body,
        json!({ "model": "fake/model", "messages": [ { "role": "user", "content": "Hi" } ] })
    );
}

#[tokio::test]
async fn an_image_request_sends_exactly_this_json() {
    let (base_url, log) = serve(vec![ok_json(&text_reply("A cube."))]);
    let mut req =
        ChatRequest::new("openai/gpt-4o").with_system("Describe.").with_message(Message::new(
            Role::User,
            vec![
                Part::text("What is this?"),
                Part::image(ImageType::Png, &b"\x89PNG\r\n\x1a\n0123"[..]),
            ],
        ));
    req.sampling.temperature = Some(0.0);
    let config =
        HttpConfig { provider: Some("proxy".into()), ..client(&base_url, false).config().clone() };
    let r = HttpClient::new(config).unwrap().chat(&req).await.unwrap();
    assert_eq!(r.provider, "proxy");
    assert_eq!(
        log.lock().unwrap()[0].body,
        json!({
            "model": "openai/gpt-4o",
            "messages": [
                { "role": "system", "content": "Describe." },
                { "role": "user", "content": [
                    { "type": "text", "text": "What is this?" },
                    { "type": "image_url", "image_url": { "url": "data:image/png;base64,iVBORw0KGgowMTIz" } }
                ] }
            ],
            "temperature": 0.0
        })
    );
}

#[tokio::test]
async fn a_tool_call_round_trip_sends_the_results_back() {
    let call = json!({
        "model": "fake-model",
        "choices": [ { "index": 0, "finish_reason": "tool_calls", "message": { "role": "assistant", "content": null,
            "tool_calls": [ { "id": "call_9", "type": "function", "function": { "name": "distance", "arguments": "{\"a\":\"cube\",\"b\":\"bowl\"}" } } ] } } ],
        "usage": { "prompt_tokens": 40, "completion_tokens": 9 }
    });
    let (base_url, log) = serve(vec![ok_json(&call), ok_json(&text_reply("0.25 m apart."))]);
    let mut tools = FnToolSet::new().with(
        ToolSpec::new("distance", "Distance in metres.", json!({ "type": "object" })),
        |args: &Value| Ok(json!({ "distance_m": 0.25, "between": [args["a"], args["b"]] })),
    );
    let req = ask("How far?").with_tools(tools.specs());
    let conv = run_tools(&client(&base_url, false), &req, &mut tools, 4).await.unwrap();
    assert_eq!(conv.outcome, Outcome::Finished);
    assert_eq!(conv.final_text(), "0.25 m apart.");
    assert_eq!(conv.usage, Usage { input_tokens: 52, output_tokens: 12 });
    let log = log.lock().unwrap();
    assert_eq!(log.len(), 2);
    assert_eq!(log[0].body["tools"][0]["function"]["name"], "distance");
    assert_eq!(
        log[1].body["messages"],
        json!([
            { "role": "user", "content": "How far?" },
            { "role": "assistant", "content": null, "tool_calls": [
                { "id": "call_9", "type": "function", "function": { "name": "distance", "arguments": "{\"a\":\"cube\",\"b\":\"bowl\"}" } }
            ] },
            { "role": "tool", "tool_call_id": "call_9", "content": "{\"between\":[\"cube\",\"bowl\"],\"distance_m\":0.25}" }
        ])
    );
}

#[tokio::test]
async fn status_429_is_rate_limited_with_retry_after() {
    let limited = |retry: Option<&str>| {
        let reply = Reply::full(
            429,
            "application/json",
            &br#"{"error":{"message":"Rate limit reached","type":"requests"}}"#[..],
        );
        match retry {
            Some(r) => reply.with_header("Retry-After", r),
            None => reply,
        }
    };
    let (base_url, _) = serve(vec![limited(Some("7")), limited(None)]);
    let http = client(&base_url, false);
    assert_eq!(
        http.chat(&ask("x")).await,
        Err(VlmError::RateLimited { retry_after_secs: Some(7.0) })
    );
    assert_eq!(http.chat(&ask("x")).await, Err(VlmError::RateLimited { retry_after_secs: None }));
}

#[tokio::test]
async fn status_500_gives_the_providers_message() {
    let body = br#"{"error":{"message":"The server had an error while processing your request.","type":"server_error","param":null,"code":null}}"#;
    let (base_url, _) = serve(vec![
        Reply::full(500, "application/json", body.to_vec()),
        Reply::full(401, "application/json", &b"bad token proxy-token-123"[..]),
    ]);
    let http = client(&base_url, false);
    let err = http.chat(&ask("x")).await.unwrap_err();
    assert_eq!(
        err,
        VlmError::Http {
            status: 500,
            message: "The server had an error while processing your request.".into()
        }
    );
    assert_eq!(err.to_string(), "HTTP 500: The server had an error while processing your request.");
    let err = http.chat(&ask("x")).await.unwrap_err();
    assert_eq!(err, VlmError::Http { status: 401, message: "bad token <redacted>".into() });
    assert!(!err.to_string().contains("proxy-token-123"));
}

#[tokio::test]
async fn a_garbage_body_is_a_malformed_reply() {
    let (base_url, _) = serve(vec![Reply::full(
        200,
        "application/json",
        &b"<html><body>It works!</body></html>"[..],
    )]);
    match client(&base_url, false).chat(&ask("x")).await {
        Err(VlmError::MalformedReply { detail }) => {
            assert!(detail.contains("It works!"), "{detail}")
        }
        other => panic!("{other:?}"),
    }
}

#[tokio::test]
async fn a_slow_reply_past_the_timeout_is_a_timeout() {
    let slow = || Reply::Slow { delay_ms: 3000, then: Box::new(ok_json(&text_reply("late"))) };
    let (base_url, _) = serve(vec![slow(), slow()]);
    for stream in [false, true] {
        let http = HttpClient::new(HttpConfig {
            base_url: base_url.clone(),
            timeout_secs: 0.3,
            stream,
            ..HttpConfig::default()
        })
        .unwrap();
        let started = std::time::Instant::now();
        assert_eq!(http.chat(&ask("x")).await, Err(VlmError::Timeout), "stream: {stream}");
        assert!(started.elapsed() < Duration::from_secs(2));
    }
}

/// A streamed reply: text, then a tool call whose arguments are split, with usage.
fn sse_pieces() -> Vec<String> {
    vec![
        "data: {\"model\":\"fake-model\",\"choices\":[{\"index\":0,\"delta\":{\"role\":\"assistant\",\"content\":\"Let me \"}}]}\n\n".into(),
        "data: {\"choices\":[{\"index\":0,\"delta\":{\"content\":\"check.\"}}]}\n\ndata: {\"choices\":[{\"index\":0,\"delta\":{\"tool_calls\":[{\"index\":0,\"id\":\"call_s\",\"type\":\"function\",\"function\":{\"name\":\"distance\",\"arguments\":\"{\\\"a\\\":\"}}]}}]}\n".into(),
        "\ndata: {\"choices\":[{\"index\":0,\"delta\":{\"tool_calls\":[{\"index\":0,\"function\":{\"arguments\":\"\\\"cube\\\"}\"}}]}}]}\n\n".into(),
        "data: {\"choices\":[{\"index\":0,\"delta\":{},\"finish_reason\":\"tool_calls\"}]}\n\n".into(),
        "data: {\"choices\":[],\"usage\":{\"prompt_tokens\":30,\"completion_tokens\":7}}\n\ndata: [DONE]\n\n".into(),
    ]
}

#[tokio::test]
async fn a_streamed_reply_is_assembled() {
    let (base_url, log) = serve(vec![Reply::Sse { pieces: sse_pieces(), pause_ms: 20 }]);
    let r = client(&base_url, true).chat(&ask("x")).await.unwrap();
    assert_eq!(
        r.message.parts,
        vec![
            Part::text("Let me check."),
            Part::ToolCall {
                id: "call_s".into(),
                name: "distance".into(),
                arguments: json!({ "a": "cube" })
            },
        ]
    );
    assert_eq!(r.stop_reason, StopReason::ToolUse);
    assert_eq!(r.usage, Usage { input_tokens: 30, output_tokens: 7 });
    assert!(r.latency_ms >= 60.0, "{}", r.latency_ms);
    let log = log.lock().unwrap();
    assert_eq!(log[0].body["stream"], true);
    assert_eq!(log[0].body["stream_options"], json!({ "include_usage": true }));
}

#[tokio::test]
async fn a_server_that_ignores_stream_true_still_works() {
    let (base_url, _) = serve(vec![ok_json(&text_reply("plain JSON"))]);
    let r = client(&base_url, true).chat(&ask("x")).await.unwrap();
    assert_eq!(r.message.text(), "plain JSON");
}

#[tokio::test]
async fn a_truncated_stream_is_reported() {
    let mut cut = sse_pieces();
    cut.truncate(3);
    let (base_url, _) = serve(vec![
        Reply::Sse { pieces: cut, pause_ms: 5 },
        Reply::ChunkedCut { first: sse_pieces()[0].clone() },
    ]);
    let http = client(&base_url, true);
    assert_eq!(http.chat(&ask("x")).await, Err(VlmError::TruncatedStream), "closed early");
    assert_eq!(http.chat(&ask("x")).await, Err(VlmError::TruncatedStream), "cut inside a chunk");
}

#[tokio::test]
async fn a_stalled_stream_times_out() {
    let mut pieces = sse_pieces();
    pieces.truncate(1);
    let stalled = Reply::Sse { pieces, pause_ms: 3000 };
    let (base_url, _) = serve(vec![stalled]);
    let http = HttpClient::new(HttpConfig {
        base_url,
        timeout_secs: 0.3,
        stream: true,
        ..HttpConfig::default()
    })
    .unwrap();
    assert_eq!(http.chat(&ask("x")).await, Err(VlmError::Timeout));
}

#[tokio::test]
async fn a_server_that_is_not_there_is_a_transport_error() {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base_url = format!("http://{}/v1", listener.local_addr().unwrap());
    drop(listener);
    match client(&base_url, false).chat(&ask("x")).await {
        Err(VlmError::Transport(text)) => {
            assert!(
                text.starts_with(&format!("cannot connect to {base_url}/chat/completions")),
                "{text}"
            );
            assert!(!text.contains("proxy-token-123"));
        }
        other => panic!("{other:?}"),
    }
}
