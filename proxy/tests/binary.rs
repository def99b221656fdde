//! The `pddl-art-proxy` binary: port 0 and the printed address, keys from the environment,
//! `--config`, `--app-dir`, and the refusal to listen beyond loopback without a bearer token.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use std::process::{Command, Stdio};

use common::*;
use serde_json::json;

fn proxy(args: &[&str], env: &[(&str, String)]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_pddl-art-proxy"));
    command.args(args).env_clear().env("RUST_LOG", "trace");
    for (name, value) in env {
        command.env(name, value);
    }
    command.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    command
}

#[tokio::test(flavor = "multi_thread")]
async fn serves_on_port_zero_with_keys_from_the_environment() {
    let upstream = FakeUpstream::start(vec![
        Reply::ok(json!({"object": "list", "data": [{"id": "gpt-test", "object": "model"}]})),
        Reply::ok(json!({"model": "gpt-test", "choices": [
            {"index": 0, "message": {"role": "assistant", "content": "hello"}, "finish_reason": "stop"}]})),
    ])
    .await;
    let env = [
        ("OPENAI_API_KEY", OPENAI_KEY.to_owned()),
        ("OPENAI_BASE_URL", format!("{}/v1", upstream.url())),
    ];
    let (child, url) = start_binary(proxy(&["--listen", "127.0.0.1:0"], &env)).await;
    assert!(url.starts_with("http://127.0.0.1:") && !url.ends_with(":0"), "{url}");

    let http = reqwest::Client::new();
    let health: serde_json::Value =
        http.get(format!("{url}/healthz")).send().await.unwrap().json().await.unwrap();
    assert_eq!(health, json!({"status": "ok"}));
    let models: serde_json::Value =
        http.get(format!("{url}/v1/models")).send().await.unwrap().json().await.unwrap();
    assert_eq!(models["data"][0]["id"], "openai/gpt-test");
    let reply = http
        .post(format!("{url}/v1/chat/completions"))
        .json(&json!({"model": "openai/gpt-test", "messages": [{"role": "user", "content": "hi"}]}))
        .send()
        .await
        .unwrap();
    assert_eq!(reply.status(), 200);
    assert_eq!(reply.headers()["x-pddl-art-upstream-retries"], "0");
    let reply: serde_json::Value = reply.json().await.unwrap();
    assert_eq!(reply["choices"][0]["message"]["content"], "hello");
    let seen = upstream.requests();
    assert_eq!(seen[0].path_and_query, "/v1/models");
    for request in &seen {
        assert_eq!(request.header("authorization"), Some(format!("Bearer {OPENAI_KEY}").as_str()));
    }

    let log = stop_binary(child);
    assert!(log.contains("chat completion"), "{log}");
    assert!(!log.contains(OPENAI_KEY), "the key leaked into the log: {log}");
}

#[tokio::test(flavor = "multi_thread")]
async fn refuses_to_listen_beyond_loopback_without_a_token() {
    let output = proxy(&["--listen", "0.0.0.0:0"], &[("OPENAI_API_KEY", OPENAI_KEY.to_owned())])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("PDDL_ART_PROXY_TOKEN"), "{stderr}");
    assert!(!stderr.contains(OPENAI_KEY));

    // The model list is asked of a fake, not of OpenAI.
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let env = [
        ("OPENAI_API_KEY", OPENAI_KEY.to_owned()),
        ("OPENAI_BASE_URL", format!("{}/v1", upstream.url())),
        ("PDDL_ART_PROXY_TOKEN", "proxy-token-0123456789".to_owned()),
    ];
    let (child, url) = start_binary(proxy(&["--listen", "0.0.0.0:0"], &env)).await;
    let port = url.rsplit(':').next().unwrap();
    let http = reqwest::Client::new();
    let models = format!("http://127.0.0.1:{port}/v1/models");
    assert_eq!(http.get(&models).send().await.unwrap().status(), 401);
    let authorized = http.get(&models).bearer_auth("proxy-token-0123456789").send().await.unwrap();
    assert_eq!(authorized.status(), 200);
    let listed: serde_json::Value = authorized.json().await.unwrap();
    assert_eq!(listed["data"][0]["id"], "openai/scn-gpt");
    stop_binary(child);
}

#[tokio::test(flavor = "multi_thread")]
async fn reads_more_endpoints_from_a_config_file() {
    let upstream =
        FakeUpstream::start(vec![Reply::ok(json!({"model": "llava:13b", "choices": []}))]).await;
    let dir = std::env::temp_dir().join(format!("pddl-art-proxy-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("proxy.toml");
    std::fs::write(
        &path,
        format!(
            "[[endpoint]]\nname = \"ollama\"\nbase_url = \"{}/v1\"\nmodels = [\"llava:13b\"]\n",
            upstream.url()
        ),
    )
    .unwrap();
    let (child, url) =
        start_binary(proxy(&["--listen", "127.0.0.1:0", "--config", path.to_str().unwrap()], &[]))
            .await;
    let http = reqwest::Client::new();
    let models: serde_json::Value =
        http.get(format!("{url}/v1/models")).send().await.unwrap().json().await.unwrap();
    assert_eq!(
        models["data"],
        json!([{"id": "ollama/llava:13b", "object": "model", "created": 0, "owned_by": "ollama"}])
    );
    let reply = http
        .post(format!("{url}/v1/chat/completions"))
        .json(
            &json!({"model": "ollama/llava:13b", "messages": [{"role": "user", "content": "hi"}]}),
        )
        .send()
        .await
        .unwrap();
    assert_eq!(reply.status(), 200);
    stop_binary(child);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test(flavor = "multi_thread")]
async fn serves_the_app_folder_given_with_app_dir() {
    let dir = std::env::temp_dir().join(format!("pddl-art-proxy-app-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("index.html"), "<!doctype html><title>pddl-art</title>").unwrap();
    std::fs::write(dir.join("app-3f9a1c0d2b.wasm"), b"\0asm\x01\0\0\0").unwrap();
    let args = ["--listen", "127.0.0.1:0", "--app-dir", dir.to_str().unwrap()];
    let (child, url) = start_binary(proxy(&args, &[])).await;
    let http = reqwest::Client::new();
    let page = http.get(format!("{url}/")).send().await.unwrap();
    assert_eq!(page.status(), 200);
    assert_eq!(page.headers()["content-type"], "text/html; charset=utf-8");
    assert_eq!(page.headers()["cache-control"], "no-cache");
    assert_eq!(page.text().await.unwrap(), "<!doctype html><title>pddl-art</title>");
    let wasm = http.get(format!("{url}/app-3f9a1c0d2b.wasm")).send().await.unwrap();
    assert_eq!(wasm.headers()["content-type"], "application/wasm");
    assert_eq!(wasm.headers()["cache-control"], "public, max-age=31536000, immutable");
    assert_eq!(wasm.bytes().await.unwrap().as_ref(), b"\0asm\x01\0\0\0");
    let missing = http.get(format!("{url}/nope.js")).send().await.unwrap();
    assert_eq!(missing.status(), 404);
    let health = http.get(format!("{url}/healthz")).send().await.unwrap();
    assert_eq!(health.text().await.unwrap(), r#"{"status":"ok"}"#);
    let log = stop_binary(child);
    assert!(log.contains("serving the app"), "{log}");

    // A folder that does not exist is refused at startup.
    let output = proxy(&["--listen", "127.0.0.1:0", "--app-dir", "/nonexistent/pddl-art-app"], &[])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("/nonexistent/pddl-art-app"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test(flavor = "multi_thread")]
async fn slow_clients_are_cut_off_and_connections_are_capped() {
    use std::io::{Read, Write};
    use std::time::{Duration, Instant};
    let dir = std::env::temp_dir().join(format!("pddl-art-proxy-slow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("proxy.toml");
    std::fs::write(
        &path,
        "[limits]\nheader_read_timeout_secs = 1\nbody_read_timeout_secs = 1\nmax_connections = 3\n",
    )
    .unwrap();
    let (child, url) =
        start_binary(proxy(&["--listen", "127.0.0.1:0", "--config", path.to_str().unwrap()], &[]))
            .await;
    let addr = url.trim_start_matches("http://").to_owned();
    let closed_within = |mut socket: std::net::TcpStream, limit: Duration| {
        socket.set_read_timeout(Some(limit)).unwrap();
        let started = Instant::now();
        let mut buf = [0u8; 64];
        // A closed connection reads 0 bytes (or a reset); a held one times out.
        let closed = !matches!(socket.read(&mut buf), Err(e) if e.kind() == std::io::ErrorKind::WouldBlock || e.kind() == std::io::ErrorKind::TimedOut);
        (closed, started.elapsed())
    };
    let addr2 = addr.clone();
    tokio::task::spawn_blocking(move || {
        // Headers sent one byte at a time, slower than the limit allows.
        let mut slow = std::net::TcpStream::connect(&addr2).unwrap();
        slow.write_all(b"GET /healthz HTTP/1.1\r\nHo").unwrap();
        let (closed, after) = closed_within(slow, Duration::from_secs(5));
        assert!(closed && after < Duration::from_secs(3), "held for {after:?}");
        // A body sent slower than the limit allows: 408, and the connection closed.
        let mut slow = std::net::TcpStream::connect(&addr2).unwrap();
        slow.write_all(
            b"POST /v1/chat/completions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 100\r\n\r\n{",
        )
        .unwrap();
        slow.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let started = Instant::now();
        let mut answer = Vec::new();
        let _ = slow.read_to_end(&mut answer);
        let answer = String::from_utf8_lossy(&answer);
        assert!(answer.starts_with("HTTP/1.1 408"), "{answer}");
        assert!(answer.contains("did not arrive within 1 s"), "{answer}");
        assert!(started.elapsed() < Duration::from_secs(3), "held for {:?}", started.elapsed());
        // Three silent connections fill the cap; a fourth is closed at once.
        let held: Vec<_> = (0..3).map(|_| std::net::TcpStream::connect(&addr2).unwrap()).collect();
        std::thread::sleep(Duration::from_millis(200));
        let fourth = std::net::TcpStream::connect(&addr2).unwrap();
        let (closed, after) = closed_within(fourth, Duration::from_millis(800));
        assert!(closed && after < Duration::from_millis(800), "the fourth was held {after:?}");
        drop(held);
    })
    .await
    .unwrap();
    // Once they are gone, the proxy answers again.
    std::thread::sleep(Duration::from_millis(1500));
    let health = reqwest::get(format!("{url}/healthz")).await.unwrap();
    assert_eq!(health.status(), 200);
    stop_binary(child);
}
