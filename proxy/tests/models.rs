//! `GET /v1/models` lists real model ids: configured lists, each upstream kind's own list
//! (fake servers), failures as notes, caching, and no key anywhere in the answer.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use std::time::Duration;

use common::*;
use serde_json::json;

fn ids(answer: &Answer) -> Vec<String> {
    answer.json()["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_str().unwrap().to_owned())
        .collect()
}

async fn models(state: &AppState) -> Answer {
    let answer = send(state, "GET", "/v1/models", &[], None).await;
    assert_eq!(answer.status, 200, "{}", answer.body);
    assert_eq!(answer.headers["content-type"], "application/json");
    assert_eq!(answer.json()["object"], "list");
    answer
}

fn config(endpoints: Vec<Endpoint>) -> Config {
    Config { endpoints, limits: test_limits(), ..Config::default() }
}

fn assert_no_key(answer: &Answer) {
    for key in ALL_KEYS {
        assert!(!answer.everything().contains(key), "a key leaked: {}", answer.everything());
    }
}

#[tokio::test]
async fn configured_lists_are_listed_without_asking_the_upstream() {
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let state = state(config(vec![Endpoint {
        models: Some(vec!["llava:13b".into(), "qwen2.5vl:7b".into()]),
        ..endpoint(
            "ollama",
            EndpointKind::OpenAi,
            format!("{}/v1", upstream.url()),
            Some(OPENAI_KEY),
        )
    }]));
    let answer = models(&state).await;
    assert_eq!(
        answer.json(),
        json!({"object": "list", "data": [
            {"id": "ollama/llava:13b", "object": "model", "created": 0, "owned_by": "ollama"},
            {"id": "ollama/qwen2.5vl:7b", "object": "model", "created": 0, "owned_by": "ollama"}],
            "errors": []})
    );
    assert!(upstream.requests().is_empty());
}

#[tokio::test]
async fn an_openai_compatible_upstream_is_asked_for_its_list() {
    let upstream = FakeUpstream::start(vec![Reply::ok(json!({"object": "list", "data": [
        {"id": "gpt-4o", "object": "model", "created": 1715367049, "owned_by": "system"},
        {"id": "Qwen/Qwen2-VL-7B", "object": "model"},
        {"id": "gpt-4o", "object": "model"},
        {"id": "bad name", "object": "model"},
        {"object": "model"}]}))])
    .await;
    let state = state(config(vec![endpoint(
        "openai",
        EndpointKind::OpenAi,
        format!("{}/v1", upstream.url()),
        Some(OPENAI_KEY),
    )]));
    let answer = models(&state).await;
    // Each usable name once, in the upstream's order; a name no request could use is left out.
    assert_eq!(ids(&answer), ["openai/gpt-4o", "openai/Qwen/Qwen2-VL-7B"]);
    assert_eq!(
        answer.json()["data"][0],
        json!({"id": "openai/gpt-4o", "object": "model", "created": 1715367049, "owned_by": "openai"})
    );
    let seen = upstream.requests();
    assert_eq!(seen.len(), 1);
    assert_eq!(seen[0].method, "GET");
    assert_eq!(seen[0].path_and_query, "/v1/models");
    assert_eq!(seen[0].header("authorization"), Some(format!("Bearer {OPENAI_KEY}").as_str()));
    assert_no_key(&answer);

    // Every listed id is one a chat request takes.
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let state = common::state(config_for(&upstream));
    for id in ids(&models(&state).await) {
        let reply =
            chat(&state, json!({"model": id, "messages": [{"role": "user", "content": "hi"}]}))
                .await;
        assert_eq!(reply.status, 200, "{id}: {}", reply.body);
    }
}

#[tokio::test]
async fn a_keyless_local_server_is_asked_without_authorization() {
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let state = state(config(vec![endpoint(
        "ollama",
        EndpointKind::OpenAi,
        format!("{}/v1", upstream.url()),
        None,
    )]));
    assert_eq!(ids(&models(&state).await), ["ollama/scn-gpt"]);
    assert_eq!(upstream.requests()[0].header("authorization"), None);
}

#[tokio::test]
async fn an_anthropic_upstream_is_asked_for_its_list() {
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let state = state(config(vec![endpoint(
        "anthropic",
        EndpointKind::Anthropic,
        upstream.url(),
        Some(ANTHROPIC_KEY),
    )]));
    let answer = models(&state).await;
    assert_eq!(
        answer.json()["data"],
        json!([{"id": "anthropic/scn-claude", "object": "model", "created": 0,
            "owned_by": "anthropic", "display_name": "Scenario Claude"}])
    );
    let seen = upstream.requests();
    assert_eq!(seen.len(), 1);
    assert_eq!(seen[0].method, "GET");
    assert_eq!(seen[0].path_and_query, "/v1/models?limit=1000");
    assert_eq!(seen[0].header("x-api-key"), Some(ANTHROPIC_KEY));
    assert_eq!(seen[0].header("anthropic-version"), Some("2023-06-01"));
    assert_eq!(seen[0].header("authorization"), None);
    assert_no_key(&answer);
}

#[tokio::test]
async fn a_gemini_upstream_is_asked_for_its_list_with_the_key_in_a_header() {
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let state = state(config(vec![endpoint(
        "gemini",
        EndpointKind::Gemini,
        upstream.url(),
        Some(GEMINI_KEY),
    )]));
    let answer = models(&state).await;
    // The embedding model cannot chat: not listed.
    assert_eq!(
        answer.json()["data"],
        json!([{"id": "gemini/scn-gemini", "object": "model", "created": 0,
            "owned_by": "gemini", "display_name": "Scenario Gemini"}])
    );
    let seen = upstream.requests();
    assert_eq!(seen.len(), 1);
    assert_eq!(seen[0].method, "GET");
    assert_eq!(seen[0].path_and_query, "/v1beta/models?pageSize=1000");
    assert!(!seen[0].path_and_query.contains(GEMINI_KEY), "the key never goes in a URL");
    assert_eq!(seen[0].header("x-goog-api-key"), Some(GEMINI_KEY));
    assert_no_key(&answer);
}

#[tokio::test]
async fn a_failing_upstream_contributes_only_a_note() {
    let good = FakeUpstream::start(vec![Reply::Scenario]).await;
    let echo = format!("Incorrect API key provided: {ANTHROPIC_KEY}");
    let refusing =
        FakeUpstream::start(vec![Reply::status(401, json!({"error": {"message": echo}}))]).await;
    let garbage = FakeUpstream::start(vec![Reply::Raw {
        status: 200,
        content_type: "text/html",
        body: format!("<html>{GEMINI_KEY}</html>"),
    }])
    .await;
    let unreachable_port = {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        listener.local_addr().unwrap().port()
    };
    let state = state(config(vec![
        endpoint("openai", EndpointKind::OpenAi, format!("{}/v1", good.url()), Some(OPENAI_KEY)),
        endpoint("anthropic", EndpointKind::Anthropic, refusing.url(), Some(ANTHROPIC_KEY)),
        endpoint("gemini", EndpointKind::Gemini, garbage.url(), Some(GEMINI_KEY)),
        endpoint(
            "local",
            EndpointKind::OpenAi,
            format!("http://127.0.0.1:{unreachable_port}/v1"),
            None,
        ),
    ]));
    let answer = models(&state).await;
    assert_eq!(ids(&answer), ["openai/scn-gpt"]);
    let errors = answer.json()["errors"].clone();
    let codes: Vec<(&str, &str)> = errors
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["endpoint"].as_str().unwrap(), e["code"].as_str().unwrap()))
        .collect();
    assert_eq!(
        codes,
        [
            ("anthropic", "upstream_auth_failed"),
            ("gemini", "upstream_malformed"),
            ("local", "upstream_unreachable")
        ]
    );
    let message = errors[0]["message"].as_str().unwrap();
    assert!(message.contains("HTTP 401") && message.contains("[redacted]"), "{message}");
    assert_no_key(&answer);
}

#[tokio::test]
async fn a_stalled_upstream_is_given_up_on_in_time() {
    let slow = FakeUpstream::start(vec![Reply::Slow {
        delay: Duration::from_secs(5),
        then: Box::new(Reply::Scenario),
    }])
    .await;
    let mut config = config(vec![endpoint(
        "openai",
        EndpointKind::OpenAi,
        format!("{}/v1", slow.url()),
        Some(OPENAI_KEY),
    )]);
    config.limits.request_timeout = Duration::from_millis(300);
    let state = state(config);
    let started = std::time::Instant::now();
    let answer = models(&state).await;
    assert!(started.elapsed() < Duration::from_secs(3), "{:?}", started.elapsed());
    assert_eq!(ids(&answer), Vec::<String>::new());
    assert_eq!(answer.json()["errors"][0]["code"], "upstream_timeout");
}

#[tokio::test]
async fn lists_are_cached_so_a_second_call_does_not_reach_the_upstream() {
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let state = state(config_for(&upstream));
    let first = models(&state).await;
    assert_eq!(ids(&first), ["openai/scn-gpt", "anthropic/scn-claude", "gemini/scn-gemini"]);
    assert_eq!(upstream.requests().len(), 3);
    // Concurrent and later callers are served from the cache.
    let (a, b) = tokio::join!(models(&state), models(&state));
    assert_eq!(a.body, first.body);
    assert_eq!(b.body, first.body);
    assert_eq!(upstream.requests().len(), 3);

    // With the cache off, every call asks again.
    let mut uncached = config_for(&upstream);
    uncached.limits.models_cache_ttl = Duration::ZERO;
    let state = common::state(uncached);
    models(&state).await;
    models(&state).await;
    assert_eq!(upstream.requests().len(), 3 + 6);
}

#[tokio::test]
async fn a_failed_list_is_reused_within_the_failure_ttl() {
    let flaky = FakeUpstream::start(vec![
        Reply::status(500, json!({"error": {"message": "down"}})),
        Reply::Scenario,
    ])
    .await;
    let mut config = config(vec![endpoint(
        "openai",
        EndpointKind::OpenAi,
        format!("{}/v1", flaky.url()),
        Some(OPENAI_KEY),
    )]);
    // No retries inside one call, so the first call sees the 500.
    config.limits.retry.max_retries = 0;
    let state = state(config);
    let first = models(&state).await;
    assert_eq!(ids(&first), Vec::<String>::new());
    assert_eq!(first.json()["errors"][0]["code"], "upstream_error");
    // Within the failure TTL (30 s; the expiry itself is a unit test) it is not asked again.
    let again = models(&state).await;
    assert_eq!(again.json()["errors"], first.json()["errors"]);
    assert_eq!(flaky.requests().len(), 1);
    assert_eq!(pddl_art_proxy::model_catalog::FAILURE_TTL, Duration::from_secs(30));
}

#[test]
fn the_default_cache_keeps_lists_ten_minutes() {
    assert_eq!(Limits::default().models_cache_ttl, Duration::from_secs(600));
}
