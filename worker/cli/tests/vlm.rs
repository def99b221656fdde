//! `pddl-art vlm ask` end to end: the built binary against a tiny fake OpenAI-compatible
//! server on 127.0.0.1 (text, images, streaming, the token, JSON output), and its errors
//! (an unreachable server, an error reply, a rate limit) with exit code 40.

#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::{Value, json};
use test_support::fake_http::{Reply, serve};

fn json_reply(status: u16, body: Value) -> Reply {
    Reply::json(status, &body)
}

fn completion(text: &str) -> Reply {
    json_reply(
        200,
        json!({
            "id": "chatcmpl-cli", "object": "chat.completion", "created": 1, "model": "fake-model",
            "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
            "usage": {"prompt_tokens": 12, "completion_tokens": 3, "total_tokens": 15}
        }),
    )
}

/// Runs `pddl-art vlm ask ARGS` with a clean token variable.
fn ask(args: &[&str], token: Option<&str>) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_pddl-art"));
    command.arg("vlm").arg("ask").args(args).env_remove("PDDL_ART_PROXY_TOKEN");
    if let Some(token) = token {
        command.env("PDDL_ART_PROXY_TOKEN", token);
    }
    command.output().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A scratch directory for image files, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("pddl-art-cli-vlm-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    fn file(&self, name: &str, bytes: &[u8]) -> String {
        let path = self.0.join(name);
        std::fs::write(&path, bytes).unwrap();
        path.display().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The usage and latency line the command prints last.
fn assert_usage_line(out: &str, input: u64, output: u64, model: &str) {
    let last = out.lines().last().unwrap();
    let prefix = format!("[{input} input + {output} output tokens; latency ");
    assert!(last.starts_with(&prefix), "{out}");
    assert!(
        last.ends_with(&format!(" ms; openai-compatible {model}; stop: end of turn]")),
        "{out}"
    );
}

#[test]
fn a_text_question_prints_the_reply_usage_and_latency() {
    let (base_url, server) = serve(vec![completion("Hello from the fake model.")]);
    let o = ask(
        &["--model", "fake-model", "--base-url", &base_url, "--system", "Be brief.", "Say", "hi"],
        Some("proxy-token-cli-0123456789"),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.lines().next(), Some("Hello from the fake model."));
    assert_usage_line(&out, 12, 3, "fake-model");
    assert_eq!(out.lines().count(), 2);

    let received = server.lock().unwrap();
    assert_eq!(received.len(), 1);
    assert_eq!(received[0].request_line, "POST /v1/chat/completions HTTP/1.1");
    assert_eq!(received[0].header("content-type"), Some("application/json"));
    assert_eq!(received[0].header("authorization"), Some("Bearer proxy-token-cli-0123456789"));
    assert_eq!(
        received[0].body,
        json!({"model": "fake-model", "messages": [
            {"role": "system", "content": "Be brief."},
            {"role": "user", "content": "Say hi"}
        ]})
    );
}

#[test]
fn images_are_sent_in_order_before_the_question() {
    let scratch = Scratch::new("images");
    let png = scratch.file("frame0.png", b"\x89PNG\r\n\x1a\n0123");
    let jpeg = scratch.file("frame1.jpg", b"\xff\xd8\xff\xe0jpg");
    let (base_url, server) = serve(vec![completion("A cube and a bowl.")]);
    let o = ask(
        &[
            "--model",
            "fake-model",
            "--base-url",
            &base_url,
            "--image",
            &png,
            "--image",
            &jpeg,
            "--max-tokens",
            "64",
            "What is on the table?",
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().next(), Some("A cube and a bowl."));

    let received = server.lock().unwrap();
    assert_eq!(received[0].header("authorization"), None);
    assert_eq!(
        received[0].body,
        json!({"model": "fake-model", "max_tokens": 64, "messages": [{"role": "user", "content": [
            {"type": "image_url", "image_url": {"url": "data:image/png;base64,iVBORw0KGgowMTIz"}},
            {"type": "image_url", "image_url": {"url": "data:image/jpeg;base64,/9j/4GpwZw=="}},
            {"type": "text", "text": "What is on the table?"}
        ]}]})
    );
}

#[test]
fn a_streamed_reply_is_printed_once_complete_and_json_output_is_parseable() {
    let chunk = |delta: Value, finish: Value| {
        format!(
            "data: {}\n\n",
            json!({"id": "c", "object": "chat.completion.chunk", "model": "fake-model",
                "choices": [{"index": 0, "delta": delta, "finish_reason": finish}]})
        )
    };
    let sse = [
        chunk(json!({"role": "assistant", "content": ""}), Value::Null),
        chunk(json!({"content": "Str"}), Value::Null),
        chunk(json!({"content": "eamed."}), Value::Null),
        chunk(json!({}), json!("stop")),
        format!(
            "data: {}\n\n",
            json!({"id": "c", "model": "fake-model", "choices": [], "usage": {"prompt_tokens": 4, "completion_tokens": 2}})
        ),
        "data: [DONE]\n\n".to_owned(),
    ]
    .concat();
    let (base_url, server) =
        serve(vec![Reply::full(200, "text/event-stream", sse), completion("As JSON.")]);
    let o = ask(&["--model", "fake-model", "--base-url", &base_url, "--stream", "Stream it"], None);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.lines().next(), Some("Streamed."));
    assert_usage_line(&out, 4, 2, "fake-model");

    let o = ask(&["--model", "fake-model", "--base-url", &base_url, "--json", "As JSON"], None);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let response: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(response["message"]["parts"], json!([{"text": "As JSON."}]));
    assert_eq!(response["usage"], json!({"input_tokens": 12, "output_tokens": 3}));
    assert_eq!(response["stop_reason"], "end_turn");

    let received = server.lock().unwrap();
    assert_eq!(received[0].body["stream"], true);
    assert_eq!(received[0].body["stream_options"], json!({"include_usage": true}));
    assert_eq!(received[1].body.get("stream"), None);
}

#[test]
fn an_unreachable_server_exits_40_with_a_clear_message() {
    let port = {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        listener.local_addr().unwrap().port()
    };
    let base_url = format!("http://127.0.0.1:{port}/v1");
    let o = ask(&["--model", "fake-model", "--base-url", &base_url, "hello?"], None);
    assert_eq!(o.status.code(), Some(40));
    assert_eq!(stdout(&o), "");
    let err = stderr(&o);
    let first = err.lines().next().unwrap();
    assert!(
        first.starts_with(&format!(
            "error: transport error: cannot connect to {base_url}/chat/completions"
        )),
        "{err}"
    );
    assert!(err.contains("Connection refused"), "{err}");
    assert!(err.contains(&format!("hint: is a server running at {base_url}?")), "{err}");
}

#[test]
fn error_replies_exit_40_with_the_providers_message() {
    let (base_url, server) = serve(vec![
        json_reply(
            502,
            json!({"error": {"message": "anthropic returned HTTP 500", "type": "upstream_error", "code": "upstream_error"}}),
        ),
        json_reply(429, json!({"error": {"message": "slow down"}})).with_header("Retry-After", "7"),
        json_reply(401, json!({"error": {"message": "a valid bearer token is required"}})),
    ]);
    let o = ask(&["--model", "anthropic/claude", "--base-url", &base_url, "hi"], None);
    assert_eq!(o.status.code(), Some(40));
    assert_eq!(stdout(&o), "");
    assert_eq!(
        stderr(&o).lines().next(),
        Some(
            format!(
                "error: HTTP 502: anthropic returned HTTP 500 (from {base_url}/chat/completions)"
            )
            .as_str()
        )
    );

    let o = ask(&["--model", "anthropic/claude", "--base-url", &base_url, "hi"], None);
    assert_eq!(o.status.code(), Some(40));
    let err = stderr(&o);
    assert!(err.starts_with("error: rate limited, retry after 7 s"), "{err}");
    assert!(err.contains("hint: try again in 7 s"), "{err}");

    let o =
        ask(&["--model", "anthropic/claude", "--base-url", &base_url, "hi"], Some("wrong-token"));
    assert_eq!(o.status.code(), Some(40));
    let err = stderr(&o);
    assert!(err.contains("HTTP 401: a valid bearer token is required"), "{err}");
    assert!(
        err.contains("hint: set the bearer token in the environment variable PDDL_ART_PROXY_TOKEN")
    );
    assert!(!err.contains("wrong-token"), "the token is never printed");
    assert_eq!(server.lock().unwrap().len(), 3);
}
