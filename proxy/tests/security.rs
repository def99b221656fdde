//! Security properties, each with a test: keys never reach clients, logs or shared runs, the
//! bearer token, CORS and origins, the body limit, no open relay, rate limit and concurrency
//! cap.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use std::io::Write;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

use axum::extract::ConnectInfo;
use common::*;
use http_body_util::BodyExt;
use serde_json::{Value, json};
use tower::ServiceExt;

/// Every log line of this test process (tracing events and `log` records, all levels).
fn captured_log() -> &'static Arc<Mutex<Vec<u8>>> {
    static LOG: OnceLock<Arc<Mutex<Vec<u8>>>> = OnceLock::new();
    LOG.get_or_init(|| {
        let buffer = Arc::new(Mutex::new(Vec::new()));
        let sink = buffer.clone();
        let subscriber = tracing_subscriber::fmt()
            .with_max_level(tracing::Level::TRACE)
            .with_ansi(false)
            .with_writer(move || LogWriter(sink.clone()))
            .finish();
        use tracing_subscriber::util::SubscriberInitExt;
        subscriber.try_init().unwrap();
        buffer
    })
}

struct LogWriter(Arc<Mutex<Vec<u8>>>);

impl Write for LogWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn assert_no_key(text: &str, what: &str) {
    for key in ALL_KEYS {
        assert!(!text.contains(key), "a key leaked into {what}: {text}");
    }
}

fn simple(model: &str, stream: bool) -> Value {
    json!({"model": model, "stream": stream, "messages": [{"role": "user", "content": "hi"}]})
}

#[tokio::test]
async fn keys_never_reach_a_response_an_error_a_header_or_a_log_line() {
    let log = captured_log();
    let mut answers = Vec::new();

    // Successes, plain and streaming, for each provider.
    let ok_openai = json!({"model": "gpt-test", "choices": [{"index": 0, "message": {"role": "assistant", "content": "ok"}, "finish_reason": "stop"}]});
    let upstream = FakeUpstream::start(vec![Reply::ok(ok_openai)]).await;
    let state = state(config_for(&upstream));
    answers.push(chat(&state, simple("openai/gpt-test", false)).await);
    assert_eq!(answers.last().unwrap().status, 200);
    // The upstream did get the key: the test is not vacuous.
    assert_eq!(
        upstream.requests()[0].header("authorization"),
        Some(format!("Bearer {OPENAI_KEY}").as_str())
    );

    // Upstreams that echo the key back, in an error message and inside a stream.
    let echo = format!("Incorrect API key provided: {ANTHROPIC_KEY}. You can find your key at ...");
    let upstream =
        FakeUpstream::start(vec![Reply::status(401, json!({"error": {"message": echo}}))]).await;
    let state = common::state(config_for(&upstream));
    let answer = chat(&state, simple("anthropic/claude-test", false)).await;
    assert_eq!(answer.status, 502);
    assert!(answer.body.contains("[redacted]"), "{}", answer.body);
    answers.push(answer);

    let upstream = FakeUpstream::start(vec![Reply::data_events(&[
        json!({"model": "m", "choices": [{"index": 0, "delta": {"content": format!("your key is {OPENAI_KEY}")}, "finish_reason": "stop"}]}).to_string(),
        "[DONE]".into(),
    ])])
    .await;
    let state = common::state(config_for(&upstream));
    let answer = chat(&state, simple("openai/gpt-test", true)).await;
    assert!(answer.body.contains("your key is [redacted]"), "{}", answer.body);
    answers.push(answer);

    let upstream = FakeUpstream::start(vec![Reply::ok(json!({"candidates": [{"content": {"parts": [{"text": GEMINI_KEY}]}, "finishReason": "STOP"}]}))]).await;
    let state = common::state(config_for(&upstream));
    answers.push(chat(&state, simple("gemini/gemini-test", false)).await);

    // Every kind of failure.
    let upstream = FakeUpstream::start(vec![Reply::Raw {
        status: 500,
        content_type: "text/plain",
        body: format!("boom {GEMINI_KEY}"),
    }])
    .await;
    let state = common::state(config_for(&upstream));
    for model in ["openai/gpt-test", "anthropic/claude-test", "gemini/gemini-test"] {
        answers.push(chat(&state, simple(model, false)).await);
        answers.push(chat(&state, simple(model, true)).await);
    }
    answers.push(chat(&state, simple("nope/x", false)).await);
    answers.push(
        send(
            &state,
            "POST",
            "/v1/chat/completions",
            &[("content-type", "application/json")],
            Some("{not json".into()),
        )
        .await,
    );
    answers.push(send(&state, "GET", "/v1/models", &[], None).await);
    let upstream = FakeUpstream::start(vec![Reply::SseAbort {
        pieces: vec!["event: message_start\ndata: {}\n\n".into()],
    }])
    .await;
    let state = common::state(config_for(&upstream));
    answers.push(chat(&state, simple("anthropic/claude-test", true)).await);

    // Shared runs that hold a key are refused without echoing it.
    let runs_db = std::env::temp_dir()
        .join(format!("pddl-art-security-{}", std::process::id()))
        .join("runs.sqlite3");
    let state = common::state(Config { runs_db: Some(runs_db.clone()), ..config_for(&upstream) });
    for key in ALL_KEYS {
        let run =
            json!({"schema_version": "1.0", "record": {"format": "pddl-art-run", "note": key}});
        let headers = [("content-type", "application/json")];
        let answer = send(&state, "POST", "/api/runs", &headers, Some(run.to_string())).await;
        assert_eq!(answer.status, 422, "{}", answer.body);
        answers.push(answer);
    }
    drop(state);
    if let Some(folder) = runs_db.parent() {
        let _ = std::fs::remove_dir_all(folder);
    }

    for answer in &answers {
        assert_no_key(&answer.everything(), "a response");
        for name in ["authorization", "x-api-key", "x-goog-api-key"] {
            assert!(answer.headers.get(name).is_none());
        }
    }
    // The state's own Debug output hides keys too.
    assert_no_key(&format!("{:?}", config_for(&upstream)), "Debug output");

    let log = String::from_utf8(log.lock().unwrap().clone()).unwrap();
    assert!(log.contains("chat completion"), "the log capture works");
    assert!(log.contains("starting new connection"), "`log` records (reqwest's) are captured too");
    assert_no_key(&log, "the log");
}

#[tokio::test]
async fn a_configured_token_is_required_on_the_api() {
    let _log = captured_log();
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({"model": "m", "choices": []}))]).await;
    let mut config = config_for(&upstream);
    config.token = Some(Secret::new("proxy-token-0123456789"));
    let state = state(config);
    let body = Some(simple("openai/gpt-test", false).to_string());
    let json_type = ("content-type", "application/json");

    for auth in [
        None,
        Some("Bearer wrong-token-0123456789"),
        Some("proxy-token-0123456789"),
        Some("Basic proxy-token-0123456789"),
    ] {
        let mut headers = vec![json_type];
        if let Some(auth) = auth {
            headers.push(("authorization", auth));
        }
        let answer = send(&state, "POST", "/v1/chat/completions", &headers, body.clone()).await;
        assert_eq!(answer.status, 401, "{auth:?}");
        assert_eq!(answer.headers["www-authenticate"], "Bearer");
        assert_eq!(answer.json()["error"]["code"], "unauthorized");
        assert!(!answer.body.contains("proxy-token"));
    }
    assert!(upstream.requests().is_empty());
    let models = send(&state, "GET", "/v1/models", &[], None).await;
    assert_eq!(models.status, 401);

    let headers = [json_type, ("authorization", "Bearer proxy-token-0123456789")];
    let answer = send(&state, "POST", "/v1/chat/completions", &headers, body.clone()).await;
    assert_eq!(answer.status, 200, "{}", answer.body);
    // The scheme is case-insensitive (RFC 9110); the token is not.
    for (auth, status) in [
        ("bearer proxy-token-0123456789", 200),
        ("BEARER proxy-token-0123456789", 200),
        ("bEaReR proxy-token-0123456789", 200),
        ("bearer PROXY-TOKEN-0123456789", 401),
    ] {
        let headers = [json_type, ("authorization", auth)];
        let answer = send(&state, "POST", "/v1/chat/completions", &headers, body.clone()).await;
        assert_eq!(answer.status, status, "{auth}");
    }
    // The proxy's token is not the upstream's key: it is never forwarded.
    assert_eq!(
        upstream.requests()[0].header("authorization"),
        Some(format!("Bearer {OPENAI_KEY}").as_str())
    );
    // Liveness needs no token.
    assert_eq!(send(&state, "GET", "/healthz", &[], None).await.status, 200);
}

#[tokio::test]
async fn cors_and_origins_admit_only_the_app() {
    let _log = captured_log();
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({"model": "m", "choices": []}))]).await;
    let state = state(config_for(&upstream));
    let preflight = |origin: &'static str| {
        let state = state.clone();
        async move {
            send(
                &state,
                "OPTIONS",
                "/v1/chat/completions",
                &[
                    ("origin", origin),
                    ("access-control-request-method", "POST"),
                    ("access-control-request-headers", "content-type,authorization"),
                ],
                None,
            )
            .await
        }
    };
    let allowed = preflight(APP_ORIGIN).await;
    assert_eq!(allowed.status, 200);
    assert_eq!(allowed.headers["access-control-allow-origin"], APP_ORIGIN);
    let methods = allowed.headers["access-control-allow-methods"].to_str().unwrap().to_owned();
    assert!(methods.contains("POST"), "{methods}");

    let refused = preflight("https://evil.example").await;
    assert_eq!(refused.status, 403);
    assert!(refused.headers.get("access-control-allow-origin").is_none());

    let body = Some(simple("openai/gpt-test", false).to_string());
    let answer = send(
        &state,
        "POST",
        "/v1/chat/completions",
        &[("content-type", "application/json"), ("origin", "https://evil.example")],
        body.clone(),
    )
    .await;
    assert_eq!(answer.status, 403);
    assert!(upstream.requests().is_empty(), "a refused origin must not reach the upstream");
    let answer = send(
        &state,
        "POST",
        "/v1/chat/completions",
        &[("content-type", "application/json"), ("origin", "null")],
        body.clone(),
    )
    .await;
    assert_eq!(answer.status, 403);

    let answer = send(
        &state,
        "POST",
        "/v1/chat/completions",
        &[("content-type", "application/json"), ("origin", APP_ORIGIN)],
        body,
    )
    .await;
    assert_eq!(answer.status, 200);
    assert_eq!(answer.headers["access-control-allow-origin"], APP_ORIGIN);
    let exposed = answer.headers["access-control-expose-headers"].to_str().unwrap().to_owned();
    assert!(exposed.contains("x-pddl-art-upstream-retries"), "{exposed}");

    // Form posts (a cross-site "simple" request that skips preflight) are refused.
    let answer = send(
        &state,
        "POST",
        "/v1/chat/completions",
        &[("content-type", "text/plain")],
        Some(simple("openai/gpt-test", false).to_string()),
    )
    .await;
    assert_eq!(answer.status, 415);
    assert_eq!(upstream.requests().len(), 1);
}

/// A base64 data URL as large as a 512x384 RGBA PNG that does not compress at all.
fn worst_case_frame() -> String {
    format!("data:image/png;base64,{}", "A".repeat(1_050_800))
}

#[tokio::test]
async fn a_dozen_frames_fit_and_larger_bodies_get_413() {
    let _log = captured_log();
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({"id": "m", "type": "message", "model": "c", "content": [], "stop_reason": "end_turn"}))]).await;
    let state = state(config_for(&upstream));
    let frame = worst_case_frame();
    let mut parts =
        vec![json!({"type": "text", "text": "Twelve keyframes of the demonstration follow."})];
    parts.extend((0..12).map(|_| json!({"type": "image_url", "image_url": {"url": frame}})));
    let request =
        json!({"model": "anthropic/claude-test", "messages": [{"role": "user", "content": parts}]})
            .to_string();
    assert!(request.len() > 12_600_000 && request.len() < 16 * 1024 * 1024, "{}", request.len());
    let answer = send(
        &state,
        "POST",
        "/v1/chat/completions",
        &[("content-type", "application/json")],
        Some(request),
    )
    .await;
    assert_eq!(answer.status, 200, "{}", answer.body);
    assert_eq!(
        upstream.requests()[0].json()["messages"][0]["content"].as_array().unwrap().len(),
        13
    );

    let too_big = format!(
        "{{\"model\":\"anthropic/claude-test\",\"messages\":[],\"pad\":\"{}\"}}",
        "x".repeat(16 * 1024 * 1024)
    );
    let answer = send(
        &state,
        "POST",
        "/v1/chat/completions",
        &[("content-type", "application/json")],
        Some(too_big),
    )
    .await;
    assert_eq!(answer.status, 413);
    assert_eq!(answer.json()["error"]["code"], "body_too_large");
    assert_eq!(upstream.requests().len(), 1);
}

#[tokio::test]
async fn model_never_chooses_the_upstream_host() {
    let _log = captured_log();
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({"model": "m", "choices": []}))]).await;
    let state = state(config_for(&upstream));
    for model in [
        "http://evil.example/v1",
        "https://evil.example/v1/chat/completions",
        "evil.example/gpt",
        "evil/gpt-4o",
        "gpt-4o",
        "openai",
        "../openai/x",
        "gemini/x:generateContent?key=1",
        "gemini/../../evil",
        "openai/a\nHost: evil.example",
    ] {
        let answer = chat(&state, simple(model, false)).await;
        assert_eq!(answer.status, 400, "{model}");
        let error = &answer.json()["error"];
        assert_eq!(error["code"], "model_not_offered", "{model}");
        assert!(
            error["message"]
                .as_str()
                .unwrap()
                .ends_with("offered: openai/*, anthropic/*, gemini/*"),
            "{error}"
        );
    }
    // Fields that look like hosts are only data for the configured upstream.
    let mut request = simple("openai/gpt-test", false);
    request["base_url"] = json!("http://evil.example/v1");
    assert_eq!(chat(&state, request).await.status, 200);
    let seen = upstream.requests();
    assert_eq!(seen.len(), 1);
    assert_eq!(seen[0].path_and_query, "/v1/chat/completions");
    let answer = chat(&state, json!({"messages": []})).await;
    assert_eq!(answer.status, 400);
}

async fn send_from(state: &AppState, client: SocketAddr) -> Answer {
    let mut request = axum::http::Request::post("/v1/chat/completions")
        .header("content-type", "application/json")
        .body(axum::body::Body::from(simple("openai/gpt-test", false).to_string()))
        .unwrap();
    request.extensions_mut().insert(ConnectInfo(client));
    let response = app(state.clone()).oneshot(request).await.unwrap();
    let status = response.status();
    let headers = response.headers().clone();
    let body = String::from_utf8(response.into_body().collect().await.unwrap().to_bytes().to_vec())
        .unwrap();
    Answer { status, headers, body }
}

#[tokio::test]
async fn each_client_has_a_token_bucket() {
    let _log = captured_log();
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({"model": "m", "choices": []}))]).await;
    let mut config = config_for(&upstream);
    config.limits.rate_burst = 2;
    config.limits.rate_per_sec = 0.1;
    let state = state(config);
    let alice: SocketAddr = "10.0.0.1:5000".parse().unwrap();
    let bob: SocketAddr = "10.0.0.2:5000".parse().unwrap();
    assert_eq!(send_from(&state, alice).await.status, 200);
    assert_eq!(send_from(&state, alice).await.status, 200);
    let limited = send_from(&state, alice).await;
    assert_eq!(limited.status, 429);
    assert_eq!(limited.headers["retry-after"], "10");
    assert_eq!(limited.json()["error"]["code"], "rate_limited");
    assert_eq!(send_from(&state, bob).await.status, 200);
    assert_eq!(upstream.requests().len(), 3);
}

#[tokio::test]
async fn the_concurrency_cap_answers_503_with_retry_after() {
    let _log = captured_log();
    let slow = Reply::Slow {
        delay: Duration::from_millis(600),
        then: Box::new(Reply::ok(json!({"model": "m", "choices": []}))),
    };
    let upstream = FakeUpstream::start(vec![slow]).await;
    let mut config = config_for(&upstream);
    config.limits.max_concurrent = 1;
    let state = state(config);
    let first = {
        let state = state.clone();
        tokio::spawn(async move { chat(&state, simple("openai/gpt-test", false)).await })
    };
    tokio::time::sleep(Duration::from_millis(200)).await;
    let busy = chat(&state, simple("openai/gpt-test", false)).await;
    assert_eq!(busy.status, 503);
    assert_eq!(busy.headers["retry-after"], "1");
    assert_eq!(busy.json()["error"]["code"], "busy");
    assert_eq!(first.await.unwrap().status, 200);
    assert_eq!(chat(&state, simple("openai/gpt-test", false)).await.status, 200);
}
