//! The HTTP client against a fake OpenAI-compatible server on 127.0.0.1: text, images (the
//! exact JSON received), a tool-call round trip, 429, 500, garbage, timeouts, streams whole
//! and truncated. Nothing leaves loopback.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde_json::{Value, json};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use vlm::{
    ChatRequest, FnToolSet, ImageType, Message, Outcome, Part, Role, StopReason, ToolSpec, Usage,
    VlmClient, VlmError, run_tools,
};
use vlm_http::{HttpClient, HttpConfig};

/// A request as the fake server received it.
#[derive(Debug)]
struct Received {
    request_line: String,
    headers: Vec<(String, String)>,
    body: Value,
}

impl Received {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(n, _)| n.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
}

/// What the fake server answers.
enum Reply {
    /// A complete response with a `Content-Length`.
    Full { status: u16, headers: Vec<(&'static str, String)>, body: Vec<u8> },
    /// An SSE body written in pieces (with a pause between), then the connection closes.
    Sse { pieces: Vec<String>, pause_ms: u64 },
    /// A chunked body whose connection closes in the middle of a chunk.
    ChunkedCut { first: String },
    /// Waits, then answers.
    Slow { delay_ms: u64, then: Box<Reply> },
}

fn ok_json(body: &Value) -> Reply {
    Reply::Full { status: 200, headers: vec![], body: body.to_string().into_bytes() }
}

fn text_reply(text: &str) -> Value {
    json!({
        "id": "chatcmpl-1", "object": "chat.completion", "created": 1, "model": "fake-model",
        "choices": [ { "index": 0, "message": { "role": "assistant", "content": text }, "finish_reason": "stop" } ],
        "usage": { "prompt_tokens": 12, "completion_tokens": 3, "total_tokens": 15 }
    })
}

type Log = Arc<Mutex<Vec<Received>>>;

/// Starts the fake server with its replies (one per request, in order); returns its `/v1`
/// base URL and the log of received requests.
async fn serve(replies: Vec<Reply>) -> (String, Log) {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base_url = format!("http://{}/v1", listener.local_addr().unwrap());
    let log: Log = Arc::default();
    let replies = Arc::new(Mutex::new(VecDeque::from(replies)));
    let server_log = log.clone();
    tokio::spawn(async move {
        while let Ok((mut socket, _)) = listener.accept().await {
            let log = server_log.clone();
            let replies = replies.clone();
            tokio::spawn(async move {
                let Some(received) = read_request(&mut socket).await else { return };
                log.lock().unwrap().push(received);
                let reply = replies.lock().unwrap().pop_front();
                let reply = reply.unwrap_or(Reply::Full {
                    status: 500,
                    headers: vec![],
                    body: b"{\"error\":{\"message\":\"the fake server has no reply left\"}}"
                        .to_vec(),
                });
                write_reply(&mut socket, reply).await;
            });
        }
    });
    (base_url, log)
}

/// Reads one HTTP/1.1 request with a `Content-Length` body.
async fn read_request(socket: &mut TcpStream) -> Option<Received> {
    let mut data = Vec::new();
    let mut buf = [0u8; 8192];
    let head_end = loop {
        if let Some(at) = data.windows(4).position(|w| w == b"\r\n\r\n") {
            break at;
        }
        let n = socket.read(&mut buf).await.ok()?;
        if n == 0 {
            return None;
        }
        data.extend_from_slice(&buf[..n]);
    };
    let head = String::from_utf8(data[..head_end].to_vec()).ok()?;
    let mut lines = head.split("\r\n");
    let request_line = lines.next()?.to_owned();
    let headers: Vec<(String, String)> = lines
        .filter_map(|line| line.split_once(':'))
        .map(|(n, v)| (n.trim().to_owned(), v.trim().to_owned()))
        .collect();
    let length: usize = headers
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case("content-length"))
        .and_then(|(_, v)| v.parse().ok())
        .unwrap_or(0);
    let mut body = data[head_end + 4..].to_vec();
    while body.len() < length {
        let n = socket.read(&mut buf).await.ok()?;
        if n == 0 {
            return None;
        }
        body.extend_from_slice(&buf[..n]);
    }
    let body = serde_json::from_slice(&body).unwrap_or(Value::Null);
    Some(Received { request_line, headers, body })
}

async fn write_reply(socket: &mut TcpStream, reply: Reply) {
    match reply {
        Reply::Full { status, headers, body } => {
            let mut head = format!(
                "HTTP/1.1 {status} Fake\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n",
                body.len()
            );
            for (name, value) in headers {
                head.push_str(&format!("{name}: {value}\r\n"));
            }
            head.push_str("\r\n");
            let _ = socket.write_all(head.as_bytes()).await;
            let _ = socket.write_all(&body).await;
        }
        Reply::Sse { pieces, pause_ms } => {
            let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n";
            let _ = socket.write_all(head.as_bytes()).await;
            for piece in pieces {
                let _ = socket.write_all(piece.as_bytes()).await;
                let _ = socket.flush().await;
                tokio::time::sleep(Duration::from_millis(pause_ms)).await;
            }
        }
        Reply::ChunkedCut { first } => {
            let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nTransfer-Encoding: chunked\r\n\r\n";
            let chunk = format!("{:x}\r\n{first}\r\n", first.len());
            let _ = socket.write_all(head.as_bytes()).await;
            let _ = socket.write_all(chunk.as_bytes()).await;
            // A chunk announced as 0x100 bytes, of which only a few arrive.
            let _ = socket.write_all(b"100\r\ndata: {\"cho").await;
            let _ = socket.flush().await;
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        Reply::Slow { delay_ms, then } => {
            tokio::time::sleep(Duration::from_millis(delay_ms)).await;
            Box::pin(write_reply(socket, *then)).await;
        }
    }
    let _ = socket.shutdown().await;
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
    let (base_url, log) = serve(vec![ok_json(&text_reply("Hello."))]).await;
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
    let (base_url, log) = serve(vec![ok_json(&text_reply("A cube."))]).await;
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
    let (base_url, log) = serve(vec![ok_json(&call), ok_json(&text_reply("0.25 m apart."))]).await;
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
    let limited = |retry: Option<&str>| Reply::Full {
        status: 429,
        headers: retry.map(|r| vec![("Retry-After", r.to_owned())]).unwrap_or_default(),
        body: br#"{"error":{"message":"Rate limit reached","type":"requests"}}"#.to_vec(),
    };
    let (base_url, _) = serve(vec![limited(Some("7")), limited(None)]).await;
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
        Reply::Full { status: 500, headers: vec![], body: body.to_vec() },
        Reply::Full { status: 401, headers: vec![], body: b"bad token proxy-token-123".to_vec() },
    ])
    .await;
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
    let (base_url, _) = serve(vec![Reply::Full {
        status: 200,
        headers: vec![],
        body: b"<html><body>It works!</body></html>".to_vec(),
    }])
    .await;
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
    let (base_url, _) = serve(vec![slow(), slow()]).await;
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
    let (base_url, log) = serve(vec![Reply::Sse { pieces: sse_pieces(), pause_ms: 20 }]).await;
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
    let (base_url, _) = serve(vec![ok_json(&text_reply("plain JSON"))]).await;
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
    ])
    .await;
    let http = client(&base_url, true);
    assert_eq!(http.chat(&ask("x")).await, Err(VlmError::TruncatedStream), "closed early");
    assert_eq!(http.chat(&ask("x")).await, Err(VlmError::TruncatedStream), "cut inside a chunk");
}

#[tokio::test]
async fn a_stalled_stream_times_out() {
    let mut pieces = sse_pieces();
    pieces.truncate(1);
    let stalled = Reply::Sse { pieces, pause_ms: 3000 };
    let (base_url, _) = serve(vec![stalled]).await;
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
