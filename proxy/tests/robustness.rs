//! The proxy against misbehaving fake upstreams: 429, 5xx, slow, truncated, aborted and
//! garbage replies; retries with backoff that honour Retry-After and are always reported.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use std::time::{Duration, Instant};

use common::*;
use serde_json::{Value, json};

fn simple(model: &str, stream: bool) -> Value {
    json!({"model": model, "stream": stream, "messages": [{"role": "user", "content": "hi"}]})
}

fn anthropic_ok() -> Reply {
    Reply::ok(
        json!({"id": "msg_ok", "type": "message", "model": "claude-test", "content": [{"type": "text", "text": "fine"}],
        "stop_reason": "end_turn", "usage": {"input_tokens": 1, "output_tokens": 1}}),
    )
}

fn rate_limited(retry_after_ms: &'static str) -> Reply {
    Reply::Json {
        status: 429,
        body: json!({"type": "error", "error": {"type": "rate_limit_error", "message": "Rate limit reached"}}),
        headers: vec![("retry-after-ms", retry_after_ms)],
    }
}

/// No upstream header or internal detail reaches the client.
fn assert_clean(answer: &Answer) {
    let all = answer.everything();
    for needle in [
        "x-upstream-internal",
        "trace-id-upstream-secret",
        "set-cookie",
        "openai-organization",
        "stack",
    ] {
        assert!(!all.contains(needle), "`{needle}` leaked: {all}");
    }
}

fn error_event(answer: &Answer) -> Value {
    let events = answer.events();
    assert_ne!(events.last().map(String::as_str), Some("[DONE]"), "{}", answer.body);
    assert!(!events.iter().any(|e| e == "[DONE]"));
    let last: Value = serde_json::from_str(events.last().unwrap()).unwrap();
    assert!(last.get("error").is_some(), "{last}");
    last
}

#[tokio::test]
async fn a_429_is_retried_after_the_upstream_wait_and_reported() {
    let upstream = FakeUpstream::start(vec![rate_limited("60"), anthropic_ok()]).await;
    let state = state(config_for(&upstream));
    let started = Instant::now();
    let answer = chat(&state, simple("anthropic/claude-test", false)).await;
    assert_eq!(answer.status, 200, "{}", answer.body);
    assert!(started.elapsed() >= Duration::from_millis(60));
    assert_eq!(answer.retries(), Some(1));
    assert_eq!(upstream.requests().len(), 2);
    assert_clean(&answer);
}

#[tokio::test]
async fn persistent_429_reaches_the_client_with_retry_after() {
    let upstream = FakeUpstream::start(vec![rate_limited("10")]).await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, simple("anthropic/claude-test", false)).await;
    assert_eq!(answer.status, 429);
    assert_eq!(answer.retries(), Some(2));
    assert_eq!(upstream.requests().len(), 3);
    assert_eq!(answer.headers["retry-after"], "1");
    let error = &answer.json()["error"];
    assert_eq!(error["code"], "upstream_rate_limited");
    assert_eq!(error["message"], "anthropic returned HTTP 429: Rate limit reached");
    assert_clean(&answer);
}

#[tokio::test]
async fn a_long_retry_after_is_passed_on_instead_of_waited_out() {
    let upstream = FakeUpstream::start(vec![Reply::Json {
        status: 429,
        body: json!({"error": {"message": "quota"}}),
        headers: vec![("retry-after", "600")],
    }])
    .await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, simple("openai/gpt-test", false)).await;
    assert_eq!(answer.status, 429);
    assert_eq!(answer.retries(), Some(0));
    assert_eq!(upstream.requests().len(), 1);
    assert_eq!(answer.headers["retry-after"], "600");
}

#[tokio::test]
async fn server_errors_are_retried_then_reported_as_bad_gateway() {
    let upstream = FakeUpstream::start(vec![Reply::Raw {
        status: 500,
        content_type: "text/html",
        body: "<h1>Internal</h1> stack trace at /srv/app.py line 3".into(),
    }])
    .await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, simple("gemini/gemini-test", false)).await;
    assert_eq!(answer.status, 502);
    assert_eq!(answer.retries(), Some(2));
    assert_eq!(upstream.requests().len(), 3);
    assert_eq!(answer.json()["error"]["message"], "gemini returned HTTP 500");
    assert_clean(&answer);

    let upstream = FakeUpstream::start(vec![Reply::status(503, json!({})), anthropic_ok()]).await;
    let state = common::state(config_for(&upstream));
    let answer = chat(&state, simple("anthropic/claude-test", false)).await;
    assert_eq!(answer.status, 200);
    assert_eq!(answer.retries(), Some(1));
}

#[tokio::test]
async fn client_errors_and_gateway_timeouts_are_not_retried() {
    let cases = [
        (
            400,
            json!({"error": {"message": "max_tokens: 99999 > 8192", "type": "invalid_request_error"}}),
            400,
            Some("max_tokens: 99999 > 8192"),
        ),
        (401, json!({"error": {"message": "invalid x-api-key"}}), 502, Some("invalid x-api-key")),
        (404, json!({"error": {"message": "model not found"}}), 404, Some("model not found")),
        (504, json!({}), 504, None),
    ];
    for (upstream_status, body, client_status, message) in cases {
        let upstream = FakeUpstream::start(vec![Reply::status(upstream_status, body)]).await;
        let state = state(config_for(&upstream));
        let answer = chat(&state, simple("anthropic/claude-test", false)).await;
        assert_eq!(answer.status, client_status, "{upstream_status}");
        assert_eq!(answer.retries(), Some(0));
        assert_eq!(upstream.requests().len(), 1, "{upstream_status} was retried");
        let expected = match message {
            Some(m) => format!("anthropic returned HTTP {upstream_status}: {m}"),
            None => format!("anthropic returned HTTP {upstream_status}"),
        };
        assert_eq!(answer.json()["error"]["message"], expected);
        assert_clean(&answer);
    }
}

#[tokio::test]
async fn a_slow_upstream_times_out_without_a_retry() {
    let upstream = FakeUpstream::start(vec![Reply::Slow {
        delay: Duration::from_secs(4),
        then: Box::new(anthropic_ok()),
    }])
    .await;
    let state = state(config_for(&upstream));
    let started = Instant::now();
    let answer = chat(&state, simple("anthropic/claude-test", false)).await;
    assert!(started.elapsed() < Duration::from_secs(3));
    assert_eq!(answer.status, 504);
    assert_eq!(answer.json()["error"]["code"], "upstream_timeout");
    assert_eq!(upstream.requests().len(), 1);
    assert_eq!(answer.retries(), Some(0));

    // The same for a stream whose headers never come.
    let answer = chat(&state, simple("anthropic/claude-test", true)).await;
    assert_eq!(answer.status, 504);
    assert_eq!(upstream.requests().len(), 2);
}

#[tokio::test]
async fn each_timeout_means_what_it_says() {
    // Whole request 1.6 s, first byte 1.2 s, idle 0.5 s: an upstream that answers a plain
    // call after 0.8 s is within the whole-request limit (the idle one is for streams).
    let upstream = FakeUpstream::start(vec![
        Reply::Slow { delay: Duration::from_millis(800), then: Box::new(anthropic_ok()) },
        Reply::Slow {
            delay: Duration::from_millis(800),
            then: Box::new(Reply::Sse {
                pieces: vec![
                    format!(
                        "data: {}\n\n",
                        json!({"model": "m", "choices": [{"index": 0, "delta": {"content": "late"}, "finish_reason": "stop"}]})
                    ),
                    "data: [DONE]\n\n".into(),
                ],
                delay: Duration::ZERO,
            }),
        },
    ])
    .await;
    let mut config = config_for(&upstream);
    config.limits.request_timeout = Duration::from_millis(1600);
    config.limits.first_byte_timeout = Duration::from_millis(1200);
    config.limits.stream_idle_timeout = Duration::from_millis(500);
    let state = state(config);
    let answer = chat(&state, simple("anthropic/claude-test", false)).await;
    assert_eq!(answer.status, 200, "{:?}", answer.json());
    // A stream whose headers come after 0.8 s: within the first-byte limit, though longer
    // than the idle one.
    let answer = chat(&state, simple("openai/gpt-test", true)).await;
    assert_eq!(answer.status, 200);
    assert!(answer.body.contains("late") && answer.body.contains("[DONE]"), "{}", answer.body);
}

#[tokio::test]
async fn a_stalled_stream_ends_with_an_error_event() {
    let upstream = FakeUpstream::start(vec![Reply::Sse {
        pieces: vec![
            format!(
                "data: {}\n\n",
                json!({"model": "m", "choices": [{"index": 0, "delta": {"content": "a"}}]})
            ),
            format!(
                "data: {}\n\n",
                json!({"model": "m", "choices": [{"index": 0, "delta": {"content": "b"}}]})
            ),
        ],
        delay: Duration::from_secs(3),
    }])
    .await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, simple("openai/gpt-test", true)).await;
    assert_eq!(answer.status, 200);
    let error = error_event(&answer);
    assert_eq!(error["error"]["code"], "upstream_timeout");
    assert!(error["error"]["message"].as_str().unwrap().contains("no data"), "{error}");
}

#[tokio::test]
async fn an_unreachable_upstream_is_retried_then_reported() {
    let port = {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        listener.local_addr().unwrap().port()
    };
    let config = Config {
        endpoints: vec![endpoint(
            "openai",
            EndpointKind::OpenAi,
            format!("http://127.0.0.1:{port}/v1"),
            Some(OPENAI_KEY),
        )],
        limits: test_limits(),
        ..Config::default()
    };
    let state = state(config);
    let answer = chat(&state, simple("openai/gpt-test", false)).await;
    assert_eq!(answer.status, 502);
    assert_eq!(answer.retries(), Some(2));
    assert_eq!(
        answer.json()["error"],
        json!({"message": "openai could not be reached", "type": "upstream_error", "code": "upstream_unreachable"})
    );
    assert!(!answer.body.contains("127.0.0.1"), "{}", answer.body);
}

#[tokio::test]
async fn garbage_replies_are_malformed_upstream_errors() {
    let upstream = FakeUpstream::start(vec![Reply::Raw {
        status: 200,
        content_type: "text/html",
        body: "<html>oops</html>".into(),
    }])
    .await;
    let state = state(config_for(&upstream));
    for model in ["openai/gpt-test", "anthropic/claude-test", "gemini/gemini-test"] {
        let answer = chat(&state, simple(model, false)).await;
        assert_eq!(answer.status, 502, "{model}");
        assert_eq!(answer.json()["error"]["code"], "upstream_malformed");
        assert!(!answer.body.contains("oops"));
    }
    // JSON, but not the provider's shape.
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({"unexpected": true}))]).await;
    let state = common::state(config_for(&upstream));
    for model in ["openai/gpt-test", "anthropic/claude-test", "gemini/gemini-test"] {
        let answer = chat(&state, simple(model, false)).await;
        assert_eq!(answer.status, 502, "{model}");
    }
    // Garbage inside an event stream.
    let upstream = FakeUpstream::start(vec![Reply::Sse {
        pieces: vec!["data: <html>\n\n".into()],
        delay: Duration::ZERO,
    }])
    .await;
    let state = common::state(config_for(&upstream));
    for model in ["openai/gpt-test", "anthropic/claude-test", "gemini/gemini-test"] {
        let answer = chat(&state, simple(model, true)).await;
        assert_eq!(answer.status, 200);
        assert_eq!(error_event(&answer)["error"]["code"], "upstream_malformed", "{model}");
    }
}

#[tokio::test]
async fn truncated_and_aborted_streams_end_with_an_error_event() {
    let start = (
        "message_start",
        json!({"type": "message_start", "message": {"id": "m", "model": "c", "usage": {"input_tokens": 1}}}),
    );
    let delta = (
        "content_block_delta",
        json!({"type": "content_block_delta", "index": 0, "delta": {"type": "text_delta", "text": "par"}}),
    );
    let block = (
        "content_block_start",
        json!({"type": "content_block_start", "index": 0, "content_block": {"type": "text", "text": ""}}),
    );
    // Cleanly closed before message_stop.
    let upstream = FakeUpstream::start(vec![Reply::named_events(&[
        start.clone(),
        block.clone(),
        delta.clone(),
    ])])
    .await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, simple("anthropic/claude-test", true)).await;
    let events = answer.events();
    assert_eq!(events.len(), 3, "{events:?}");
    assert!(events[1].contains("\"par\""));
    let error = error_event(&answer);
    assert_eq!(
        error["error"]["message"],
        "anthropic's stream broke off: the upstream stream ended before the reply was complete"
    );
    assert_eq!(error["error"]["code"], "upstream_stream_truncated");

    // The connection is cut mid-stream.
    let pieces =
        [start, block, delta].iter().map(|(e, d)| format!("event: {e}\ndata: {d}\n\n")).collect();
    let upstream = FakeUpstream::start(vec![Reply::SseAbort { pieces }]).await;
    let state = common::state(config_for(&upstream));
    let answer = chat(&state, simple("anthropic/claude-test", true)).await;
    assert_eq!(answer.status, 200);
    let error = error_event(&answer);
    assert_eq!(error["error"]["code"], "upstream_stream_truncated");
    assert_eq!(upstream.requests().len(), 1, "a stream that began is never retried");

    // Gemini and OpenAI streams that stop early.
    let half = [
        // Gemini: the proxy's role chunk, the text, the error.
        (
            "gemini/gemini-test",
            json!({"candidates": [{"content": {"parts": [{"text": "half"}]}}]}),
            3,
        ),
        // OpenAI: the chunk as it came, the error.
        (
            "openai/gpt-test",
            json!({"model": "m", "choices": [{"index": 0, "delta": {"content": "half"}, "finish_reason": null}]}),
            2,
        ),
    ];
    for (model, event, n_events) in half {
        let upstream = FakeUpstream::start(vec![Reply::data_events(&[event.to_string()])]).await;
        let state = common::state(config_for(&upstream));
        let answer = chat(&state, simple(model, true)).await;
        assert_eq!(answer.events().len(), n_events, "{model}: {}", answer.body);
        assert!(
            error_event(&answer)["error"]["message"].as_str().unwrap().contains("ended before"),
            "{model}"
        );
    }
}

#[tokio::test]
async fn an_error_event_mid_stream_is_passed_on() {
    let upstream = FakeUpstream::start(vec![Reply::named_events(&[
        ("message_start", json!({"type": "message_start", "message": {"id": "m", "model": "c", "usage": {}}})),
        ("error", json!({"type": "error", "error": {"type": "overloaded_error", "message": "Overloaded"}})),
    ])])
    .await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, simple("anthropic/claude-test", true)).await;
    let error = error_event(&answer);
    assert_eq!(
        error["error"]["message"],
        "anthropic's stream broke off: the upstream reported an error mid-stream: Overloaded"
    );
    assert_eq!(error["error"]["code"], "upstream_stream_error");
}

#[tokio::test]
async fn a_stream_refused_with_429_before_its_body_is_retried() {
    let upstream = FakeUpstream::start(vec![
        rate_limited("5"),
        Reply::data_events(&[
            json!({"model": "m", "choices": [{"index": 0, "delta": {"content": "ok"}, "finish_reason": "stop"}]}).to_string(),
        ]),
    ])
    .await;
    let state = state(config_for(&upstream));
    let answer = chat(&state, simple("openai/gpt-test", true)).await;
    assert_eq!(answer.status, 200);
    assert_eq!(answer.retries(), Some(1));
    // No [DONE] upstream, but a finish reason: complete, and the proxy adds [DONE].
    assert_eq!(answer.events().last().map(String::as_str), Some("[DONE]"));
    assert_clean(&answer);
}

/// Every provider format, plain and streamed: (endpoint, model, stream).
const COMBOS: [(&str, &str, bool); 6] = [
    ("openai", "openai/scn-gpt", false),
    ("openai", "openai/scn-gpt", true),
    ("anthropic", "anthropic/scn-claude", false),
    ("anthropic", "anthropic/scn-claude", true),
    ("gemini", "gemini/scn-gemini", false),
    ("gemini", "gemini/scn-gemini", true),
];

/// Runs `case` for every combination at once (each against its own fake upstream).
async fn for_each_combo<F, Fut>(case: F)
where
    F: Fn(&'static str, &'static str, bool) -> Fut,
    Fut: Future<Output = ()>,
{
    futures_util::future::join_all(COMBOS.iter().map(|&(e, m, s)| case(e, m, s))).await;
}

fn ask(model: &str, stream: bool, text: &str) -> Value {
    json!({"model": model, "stream": stream, "messages": [{"role": "user", "content": text}]})
}

/// The provider's own 429 body and wait header.
fn provider_429(endpoint: &str) -> Reply {
    let (body, header) = match endpoint {
        "openai" => (
            json!({"error": {"message": "Rate limit reached", "type": "requests", "code": "rate_limit_exceeded"}}),
            ("retry-after-ms", "40"),
        ),
        "anthropic" => (
            json!({"type": "error", "error": {"type": "rate_limit_error", "message": "Rate limit reached"}}),
            ("retry-after-ms", "40"),
        ),
        _ => (
            json!({"error": {"code": 429, "message": "Rate limit reached", "status": "RESOURCE_EXHAUSTED"}}),
            ("retry-after", "1"),
        ),
    };
    Reply::Json { status: 429, body, headers: vec![header] }
}

/// The answer is the scenario's `echo: hi`, whole: a completion, or chunks ending in [DONE].
fn assert_echo(answer: &Answer, endpoint: &str, stream: bool) {
    assert_eq!(answer.status, 200, "{endpoint} {stream}: {}", answer.body);
    if stream {
        let events = answer.events();
        assert_eq!(events.last().map(String::as_str), Some("[DONE]"), "{endpoint}");
        let text: String = events[..events.len() - 1]
            .iter()
            .map(|e| serde_json::from_str::<Value>(e).unwrap())
            .filter_map(|c| c.pointer("/choices/0/delta/content")?.as_str().map(str::to_owned))
            .collect();
        assert_eq!(text, "echo: hi", "{endpoint}");
    } else {
        assert_eq!(answer.json()["choices"][0]["message"]["content"], "echo: hi", "{endpoint}");
    }
    assert_clean(answer);
}

#[tokio::test]
async fn every_format_plain_and_streamed_retries_a_429_after_the_wait_asked_for() {
    for_each_combo(|endpoint, model, stream| async move {
        let upstream = FakeUpstream::start(vec![provider_429(endpoint), Reply::Scenario]).await;
        let state = state(config_for(&upstream));
        let started = Instant::now();
        let answer = chat(&state, ask(model, stream, "hi")).await;
        assert_echo(&answer, endpoint, stream);
        let waited = if endpoint == "gemini" { 1000 } else { 40 };
        assert!(started.elapsed() >= Duration::from_millis(waited), "{endpoint}");
        assert_eq!(answer.retries(), Some(1));
        assert_eq!(upstream.requests().len(), 2);
    })
    .await;
}

#[tokio::test]
async fn every_format_plain_and_streamed_passes_on_a_persistent_429() {
    for_each_combo(|endpoint, model, stream| async move {
        let upstream = FakeUpstream::start(vec![provider_429(endpoint)]).await;
        let mut config = config_for(&upstream);
        config.limits.retry.max_retries = 1;
        let state = state(config);
        let answer = chat(&state, ask(model, stream, "hi")).await;
        assert_eq!(answer.status, 429, "{endpoint} {stream}");
        assert_eq!(answer.retries(), Some(1));
        assert_eq!(upstream.requests().len(), 2);
        assert!(answer.headers.contains_key("retry-after"));
        assert_eq!(
            answer.json()["error"]["message"],
            format!("{endpoint} returned HTTP 429: Rate limit reached")
        );
        assert_clean(&answer);
    })
    .await;
}

#[tokio::test]
async fn every_format_plain_and_streamed_retries_a_500_then_reports_it() {
    for_each_combo(|endpoint, model, stream| async move {
        let page = Reply::Raw {
            status: 500,
            content_type: "text/html",
            body: "<h1>Internal</h1> stack trace at /srv/app.py".into(),
        };
        let upstream = FakeUpstream::start(vec![page.clone(), Reply::Scenario]).await;
        let state = state(config_for(&upstream));
        let answer = chat(&state, ask(model, stream, "hi")).await;
        assert_echo(&answer, endpoint, stream);
        assert_eq!(answer.retries(), Some(1));

        let upstream = FakeUpstream::start(vec![page]).await;
        let state = common::state(config_for(&upstream));
        let answer = chat(&state, ask(model, stream, "hi")).await;
        assert_eq!(answer.status, 502, "{endpoint} {stream}");
        assert_eq!(answer.retries(), Some(2));
        assert_eq!(upstream.requests().len(), 3);
        assert_eq!(answer.json()["error"]["message"], format!("{endpoint} returned HTTP 500"));
        assert_clean(&answer);
    })
    .await;
}

#[tokio::test]
async fn every_format_plain_and_streamed_times_out_a_slow_upstream_once() {
    for_each_combo(|endpoint, model, stream| async move {
        let slow = Reply::Slow { delay: Duration::from_secs(4), then: Box::new(Reply::Scenario) };
        let upstream = FakeUpstream::start(vec![slow]).await;
        let state = state(config_for(&upstream));
        let started = Instant::now();
        let answer = chat(&state, ask(model, stream, "hi")).await;
        assert!(started.elapsed() < Duration::from_secs(3), "{endpoint} {stream}");
        assert_eq!(answer.status, 504, "{endpoint} {stream}");
        assert_eq!(answer.json()["error"]["code"], "upstream_timeout");
        assert_eq!(answer.retries(), Some(0));
        assert_eq!(upstream.requests().len(), 1, "a call that may be billed is not retried");

        // A stream that starts, then stalls, ends with an error event.
        if stream {
            let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
            let state = common::state(config_for(&upstream));
            let answer = chat(&state, ask(model, true, "scenario:stall")).await;
            assert_eq!(answer.status, 200);
            assert_eq!(error_event(&answer)["error"]["code"], "upstream_timeout", "{endpoint}");
            assert_eq!(upstream.requests().len(), 1);
        }
    })
    .await;
}

#[tokio::test]
async fn every_format_plain_and_streamed_reports_a_truncated_reply() {
    for_each_combo(|endpoint, model, stream| async move {
        let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
        let state = state(config_for(&upstream));
        let answer = chat(&state, ask(model, stream, "scenario:truncate")).await;
        if stream {
            assert_eq!(answer.status, 200);
            let error = error_event(&answer);
            assert_eq!(error["error"]["code"], "upstream_stream_truncated", "{endpoint}");
            // What came before the cut was relayed.
            assert!(answer.events().len() >= 2, "{endpoint}: {}", answer.body);
        } else {
            assert_eq!(answer.status, 502, "{endpoint}");
            assert_eq!(
                answer.json()["error"],
                json!({"message": format!("{endpoint} sent a malformed reply: the reply broke off"),
                    "type": "upstream_error", "code": "upstream_malformed"})
            );
        }
        assert_eq!(upstream.requests().len(), 1);
        assert_clean(&answer);
    })
    .await;
}

#[tokio::test]
async fn every_format_plain_and_streamed_reports_garbage() {
    for_each_combo(|endpoint, model, stream| async move {
        let garbage = if stream {
            Reply::Sse { pieces: vec!["data: <html>oops</html>\n\n".into()], delay: Duration::ZERO }
        } else {
            Reply::Raw { status: 200, content_type: "text/html", body: "<html>oops</html>".into() }
        };
        let upstream = FakeUpstream::start(vec![garbage]).await;
        let state = state(config_for(&upstream));
        let answer = chat(&state, ask(model, stream, "hi")).await;
        let error = if stream {
            assert_eq!(answer.status, 200);
            error_event(&answer)
        } else {
            assert_eq!(answer.status, 502, "{endpoint}");
            answer.json()
        };
        assert_eq!(error["error"]["code"], "upstream_malformed", "{endpoint} {stream}");
        assert!(!answer.body.contains("oops"));
        assert_eq!(upstream.requests().len(), 1);
    })
    .await;
}
