//! Shared runs through a real server on 127.0.0.1 (real HTTP): `POST /api/runs` stores a
//! share document byte for byte, `GET /api/runs/<id>` gives it back, `GET /r/<id>` opens the
//! app on it; refusals (not JSON, another schema major, not a run record, a secret of the
//! proxy inside, too large, too many) with their statuses and messages; `--no-share`; and
//! the binary's `--runs-db`, its default, and a restart that keeps every stored run.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use pddl_art_proxy::default_origins;
use serde_json::{Value, json};

const INDEX: &str =
    "<!doctype html><title>pddl-art</title><script type=module src=/app-3f9a1c0d2b.js></script>";
const TOKEN: &str = "proxy-token-0123456789";
const IMMUTABLE: &str = "public, max-age=31536000, immutable";

/// A share document as the page sends it, with spacing, escapes and a long number that a
/// re-serialisation would change: what is served back must be these bytes exactly.
fn run_document(seed: usize) -> String {
    format!(
        r#"{{
  "schema_version": "1.0",
  "engine_version": "0.1.0",
  "inputs": {{"task": "check-oil", "seed": {seed}, "provider": null}},
  "record": {{"format": "pddl-art-run", "events": [{{"stage": "plan", "note": "caf\u00e9 \u2615 ☕"}}],
              "score": 0.1000000000000000055511151231257827, "z": 1, "a": 2}},
  "demo": {{"files": [{{"name": "frame_000.png", "base64": "iVBORw0KGgoAAAANSUhEUg=="}}]}}
}}"#
    )
}

/// A scratch folder with `app/index.html` and room for a database, removed on drop.
struct Scratch {
    base: PathBuf,
}

impl Scratch {
    fn new() -> Scratch {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let base = std::env::temp_dir().join(format!(
            "pddl-art-runs-{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(base.join("app")).unwrap();
        std::fs::write(base.join("app/index.html"), INDEX).unwrap();
        Scratch { base }
    }

    fn app(&self) -> PathBuf {
        self.base.join("app")
    }

    fn db(&self) -> PathBuf {
        self.base.join("data/runs.sqlite3")
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.base);
    }
}

/// Rows in the database's table (read beside the server: WAL lets both at it).
fn stored_rows(db: &Path) -> i64 {
    let connection = rusqlite::Connection::open(db).unwrap();
    connection.query_row("SELECT count(*) FROM runs", [], |row| row.get(0)).unwrap()
}

/// A config with a key and a bearer token (neither may be needed to share, or be stored),
/// the app folder and the scratch database.
fn share_config(scratch: &Scratch) -> Config {
    Config {
        endpoints: vec![endpoint(
            "openai",
            EndpointKind::OpenAi,
            "http://127.0.0.1:9/v1".into(),
            Some(OPENAI_KEY),
        )],
        token: Some(Secret::new(TOKEN)),
        limits: test_limits(),
        app_dir: Some(scratch.app()),
        runs_db: Some(scratch.db()),
        ..Config::default()
    }
}

/// The proxy, served in this process on 127.0.0.1:0 through `serve::serve`.
struct Server {
    url: String,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
}

impl Server {
    async fn start(config: Config) -> Server {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let state = AppState::new(config, &default_origins(addr)).unwrap();
        let limits = state.config().limits.clone();
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        tokio::spawn(async move {
            let shutdown = async {
                let _ = stopped.await;
            };
            pddl_art_proxy::serve::serve(listener, app(state), &limits, shutdown).await.unwrap();
        });
        Server { url: format!("http://{addr}"), stop: Some(stop) }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
    }
}

/// One answer: status, headers and the body's bytes.
struct Got {
    status: u16,
    headers: reqwest::header::HeaderMap,
    body: Vec<u8>,
}

impl Got {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers.get(name).and_then(|v| v.to_str().ok())
    }
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|_| panic!("not JSON: {}", String::from_utf8_lossy(&self.body)))
    }
    fn text(&self) -> String {
        String::from_utf8(self.body.clone()).unwrap()
    }
    /// The JSON error's message.
    fn message(&self) -> String {
        self.json()["error"]["message"].as_str().unwrap().to_owned()
    }
}

async fn answer(request: reqwest::RequestBuilder) -> Got {
    let response = request.send().await.unwrap();
    let status = response.status().as_u16();
    let headers = response.headers().clone();
    let body = response.bytes().await.unwrap().to_vec();
    Got { status, headers, body }
}

async fn post(url: &str, body: impl Into<reqwest::Body>) -> Got {
    let http = reqwest::Client::new();
    answer(
        http.post(format!("{url}/api/runs")).header("content-type", "application/json").body(body),
    )
    .await
}

async fn get(url: &str, path: &str) -> Got {
    answer(reqwest::Client::new().get(format!("{url}{path}"))).await
}

/// Posts `document` and returns the new id (asserting the whole 201 answer).
async fn share(url: &str, document: &str) -> String {
    let got = post(url, document.to_owned()).await;
    assert_eq!(got.status, 201, "{}", got.text());
    let reply = got.json();
    let id = reply["id"].as_str().unwrap().to_owned();
    assert_eq!(id.len(), 32, "{id}");
    assert!(id.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b)), "{id}");
    assert_eq!(reply, json!({"id": id, "url": format!("/r/{id}")}));
    assert_eq!(got.header("location"), Some(format!("/r/{id}").as_str()));
    assert_eq!(got.header("content-type"), Some("application/json"));
    id
}

fn error(message: &str, kind: &str, code: &str) -> Value {
    json!({"error": {"message": message, "type": kind, "code": code}})
}

#[tokio::test(flavor = "multi_thread")]
async fn a_shared_run_is_stored_and_served_back_byte_for_byte() {
    let scratch = Scratch::new();
    let server = Server::start(share_config(&scratch)).await;
    let document = run_document(7);
    // No bearer token, though the proxy has one: the page has none.
    let id = share(&server.url, &document).await;
    let got = get(&server.url, &format!("/api/runs/{id}")).await;
    assert_eq!(got.status, 200);
    assert_eq!(got.body, document.as_bytes());
    assert_eq!(got.header("content-type"), Some("application/json"));
    assert_eq!(got.header("cache-control"), Some(IMMUTABLE));
    assert_eq!(got.header("x-content-type-options"), Some("nosniff"));
    // The same id in capitals names the same run.
    let upper = get(&server.url, &format!("/api/runs/{}", id.to_ascii_uppercase())).await;
    assert_eq!(upper.body, document.as_bytes());
    // The same document again is another run with another id.
    let again = share(&server.url, &document).await;
    assert_ne!(again, id);
    assert_eq!(stored_rows(&scratch.db()), 2);
    // The model relay still needs the token.
    assert_eq!(get(&server.url, "/v1/models").await.status, 401);
}

#[tokio::test(flavor = "multi_thread")]
async fn unknown_ids_are_404_and_malformed_ones_400() {
    let scratch = Scratch::new();
    let server = Server::start(share_config(&scratch)).await;
    let unknown = get(&server.url, "/api/runs/0123456789abcdef0123456789abcdef").await;
    assert_eq!(unknown.status, 404);
    assert_eq!(
        unknown.json(),
        error("no run is shared under this id on this proxy", "not_found_error", "not_found")
    );
    for bad in [
        "abc",
        "0123456789abcdef0123456789abcdef0",
        "0123456789abcdef0123456789abcdeg",
        "0123456789abcdef%200123456789abcde",
        "%ff%fe",
    ] {
        let got = get(&server.url, &format!("/api/runs/{bad}")).await;
        assert_eq!(got.status, 400, "{bad}");
        assert_eq!(
            got.json(),
            error(
                "`/r/` and `/api/runs/` take a run id: 32 hex digits",
                "invalid_request_error",
                "invalid_run_id"
            ),
            "{bad}"
        );
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn documents_that_are_not_runs_are_refused_with_a_reason() {
    let scratch = Scratch::new();
    let server = Server::start(share_config(&scratch)).await;
    let not_json = post(&server.url, "{\n  \"schema_version\": \"1.0\",\n  \"record\": }").await;
    assert_eq!(not_json.status, 400);
    assert_eq!(
        not_json.json(),
        error(
            "the shared run is not JSON: expected value at line 3, column 13",
            "invalid_request_error",
            "invalid_json"
        )
    );
    let array = post(&server.url, "[]").await;
    assert_eq!(array.status, 400);
    assert_eq!(array.message(), "the shared run must be a JSON object, not an array");

    let newer =
        run_document(1).replace("\"schema_version\": \"1.0\"", "\"schema_version\": \"2.0\"");
    let got = post(&server.url, newer).await;
    assert_eq!(got.status, 422);
    assert_eq!(
        got.json(),
        error(
            "share schema_version 2.0 is not supported by this proxy (it reads 1.x)",
            "invalid_request_error",
            "unsupported_schema_version"
        )
    );
    let minor =
        run_document(1).replace("\"schema_version\": \"1.0\"", "\"schema_version\": \"1.7\"");
    assert_eq!(post(&server.url, minor).await.status, 201);

    let no_version = post(&server.url, r#"{"record": {"format": "pddl-art-run"}}"#).await;
    assert_eq!(no_version.status, 422);
    assert_eq!(
        no_version.message(),
        "the shared run needs a `schema_version` string such as \"1.0\" (MAJOR.MINOR); it has none"
    );
    let no_format =
        post(&server.url, r#"{"schema_version": "1.0", "record": {"events": []}}"#).await;
    assert_eq!(no_format.status, 422);
    assert_eq!(
        no_format.json(),
        error(
            "the shared run's `record` must be a pddl-art run record (an object with \"format\": \"pddl-art-run\"); it has no format",
            "invalid_request_error",
            "not_a_run_record"
        )
    );
    let text = answer(
        reqwest::Client::new()
            .post(format!("{}/api/runs", server.url))
            .header("content-type", "text/plain")
            .body(run_document(1)),
    )
    .await;
    assert_eq!(text.status, 415);
    // Only the 1.7 document was stored.
    assert_eq!(stored_rows(&scratch.db()), 1);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_run_holding_a_key_or_the_token_is_refused_without_echoing_it() {
    let scratch = Scratch::new();
    let server = Server::start(share_config(&scratch)).await;
    let escaped_key = OPENAI_KEY.replacen('s', "\\u0073", 1);
    for secret in [OPENAI_KEY, TOKEN, escaped_key.as_str()] {
        let document = run_document(1).replace("check-oil", &format!("check-oil {secret}"));
        let got = post(&server.url, document).await;
        assert_eq!(got.status, 422, "{secret}");
        assert_eq!(
            got.json(),
            error(
                "the run holds a secret of this proxy; it was not stored",
                "invalid_request_error",
                "holds_secret"
            )
        );
        let everything = format!("{:?}{}", got.headers, got.text());
        assert!(!everything.contains(OPENAI_KEY) && !everything.contains(TOKEN), "{everything}");
    }
    assert_eq!(stored_rows(&scratch.db()), 0);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_run_over_the_size_limit_gets_a_readable_413_while_it_is_still_sent() {
    let scratch = Scratch::new();
    let mut config = share_config(&scratch);
    config.limits.share_body_limit_bytes = 4096;
    let server = Server::start(config).await;
    let limit_message =
        "the shared run is larger than this proxy's limit of 4 KiB (4096 bytes); it was not stored";
    // Exactly at the limit: stored.
    let small = run_document(1);
    let padding = 4096 - small.len() - "\"pad\": \"\", ".len();
    let exact = small.replacen(
        "\"engine_version\"",
        &format!("\"pad\": \"{}\", \"engine_version\"", "x".repeat(padding)),
        1,
    );
    assert_eq!(exact.len(), 4096);
    share(&server.url, &exact).await;
    // One byte over: refused.
    let over = exact.replacen("\"pad\": \"", "\"pad\": \"x", 1);
    let got = post(&server.url, over).await;
    assert_eq!(got.status, 413);
    assert_eq!(got.json(), error(limit_message, "invalid_request_error", "body_too_large"));
    // A chunked body that never ends is answered once the limit is passed, without waiting
    // for the rest (the body is not buffered whole).
    let addr = server.url.trim_start_matches("http://").to_owned();
    let reply = tokio::task::spawn_blocking(move || {
        let mut socket = std::net::TcpStream::connect(&addr).unwrap();
        socket.set_read_timeout(Some(std::time::Duration::from_secs(10))).unwrap();
        let head = "POST /api/runs HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ntransfer-encoding: chunked\r\n\r\n";
        socket.write_all(head.as_bytes()).unwrap();
        let chunk = format!("{:x}\r\n{}\r\n", 16 * 1024, " ".repeat(16 * 1024));
        socket.write_all(chunk.as_bytes()).unwrap();
        let mut reply = Vec::new();
        let mut buf = [0u8; 4096];
        while !String::from_utf8_lossy(&reply).contains("it was not stored") {
            match socket.read(&mut buf) {
                Ok(0) | Err(_) => break,
                Ok(n) => reply.extend_from_slice(&buf[..n]),
            }
        }
        String::from_utf8_lossy(&reply).into_owned()
    })
    .await
    .unwrap();
    assert!(reply.starts_with("HTTP/1.1 413"), "{reply}");
    assert!(reply.contains(limit_message), "{reply}");
    assert_eq!(stored_rows(&scratch.db()), 1);
}

#[tokio::test(flavor = "multi_thread")]
async fn shares_are_rate_limited_per_client_with_retry_after() {
    let scratch = Scratch::new();
    let mut config = share_config(&scratch);
    config.limits.share_rate_burst = 2;
    config.limits.share_rate_per_hour = 30.0;
    let server = Server::start(config).await;
    let first = share(&server.url, &run_document(1)).await;
    share(&server.url, &run_document(2)).await;
    let got = post(&server.url, run_document(3)).await;
    assert_eq!(got.status, 429);
    assert_eq!(got.header("retry-after"), Some("120"));
    assert_eq!(
        got.json(),
        error(
            "too many runs shared from this address (at most 30 an hour, 2 at once); retry after 120 s",
            "rate_limit_error",
            "rate_limited"
        )
    );
    // Refused documents count too; reading runs does not.
    assert_eq!(post(&server.url, "[]").await.status, 429);
    assert_eq!(get(&server.url, &format!("/api/runs/{first}")).await.status, 200);
    assert_eq!(get(&server.url, &format!("/r/{first}")).await.status, 200);
    assert_eq!(stored_rows(&scratch.db()), 2);
}

#[tokio::test(flavor = "multi_thread")]
async fn the_page_route_opens_the_app_on_a_stored_run() {
    let scratch = Scratch::new();
    let server = Server::start(share_config(&scratch)).await;
    let id = share(&server.url, &run_document(1)).await;
    let page = get(&server.url, &format!("/r/{id}")).await;
    assert_eq!(page.status, 200);
    assert_eq!(page.text(), INDEX);
    assert_eq!(page.header("content-type"), Some("text/html; charset=utf-8"));
    assert_eq!(page.header("cache-control"), Some("no-cache"));
    // The same headers the app's own `/` gives index.html.
    let root = get(&server.url, "/").await;
    assert_eq!(page.header("etag"), root.header("etag"));
    let unknown = get(&server.url, "/r/0123456789abcdef0123456789abcdef").await;
    assert_eq!(unknown.status, 404);
    assert_eq!(unknown.text(), "no run is shared under this id on this proxy\n");
    assert_eq!(unknown.header("content-type"), Some("text/plain; charset=utf-8"));
    let bad = get(&server.url, "/r/not-an-id").await;
    assert_eq!(bad.status, 400);
    assert_eq!(bad.text(), "`/r/` and `/api/runs/` take a run id: 32 hex digits\n");

    // Without an app folder the run is still served, the page is not.
    let mut config = share_config(&scratch);
    config.app_dir = None;
    let api_only = Server::start(config).await;
    let page = get(&api_only.url, &format!("/r/{id}")).await;
    assert_eq!(page.status, 404);
    assert_eq!(
        page.text(),
        "this proxy serves no app (it was started without --app-dir), so it cannot show the run; its record is at /api/runs/<id>\n"
    );
    assert_eq!(
        get(&api_only.url, &format!("/api/runs/{id}")).await.body,
        run_document(1).as_bytes()
    );
    drop(server);
}

#[tokio::test(flavor = "multi_thread")]
async fn other_origins_are_refused_and_the_own_origin_may_share() {
    let scratch = Scratch::new();
    let server = Server::start(share_config(&scratch)).await;
    let http = reqwest::Client::new();
    let from = |origin: &str| {
        http.post(format!("{}/api/runs", server.url))
            .header("content-type", "application/json")
            .header("origin", origin)
            .body(run_document(1))
    };
    let evil = answer(from("https://evil.example")).await;
    assert_eq!(evil.status, 403);
    let own = answer(from(&server.url)).await;
    assert_eq!(own.status, 201);
    assert_eq!(own.header("access-control-allow-origin"), Some(server.url.as_str()));
    let exposed = own.header("access-control-expose-headers").unwrap().to_ascii_lowercase();
    assert!(exposed.contains("location"), "{exposed}");
    assert_eq!(stored_rows(&scratch.db()), 1);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_stored_run_that_holds_a_secret_configured_later_is_not_served() {
    let scratch = Scratch::new();
    let later_key = "sk-LATER-key-configured-after-sharing";
    let server = Server::start(share_config(&scratch)).await;
    let id = share(&server.url, &run_document(1).replace("check-oil", later_key)).await;
    drop(server);
    let mut config = share_config(&scratch);
    config.endpoints[0].key = Some(Secret::new(later_key));
    let server = Server::start(config).await;
    let got = get(&server.url, &format!("/api/runs/{id}")).await;
    assert_eq!(got.status, 403);
    assert_eq!(
        got.json(),
        error(
            "this run holds a secret of this proxy, so it is not served",
            "invalid_request_error",
            "withheld"
        )
    );
    assert!(!got.text().contains(later_key));
}

#[tokio::test(flavor = "multi_thread")]
async fn with_sharing_off_every_route_says_so() {
    let scratch = Scratch::new();
    let mut config = share_config(&scratch);
    config.runs_db = None;
    let server = Server::start(config).await;
    let disabled =
        error("sharing is disabled on this proxy", "not_found_error", "sharing_disabled");
    let got = post(&server.url, run_document(1)).await;
    assert_eq!(got.status, 404);
    assert_eq!(got.json(), disabled);
    let got = get(&server.url, "/api/runs/0123456789abcdef0123456789abcdef").await;
    assert_eq!(got.status, 404);
    assert_eq!(got.json(), disabled);
    let got = get(&server.url, "/r/0123456789abcdef0123456789abcdef").await;
    assert_eq!(got.status, 404);
    assert_eq!(got.text(), "sharing is disabled on this proxy\n");
    assert!(!scratch.db().exists());
}

// The binary: `--runs-db`, `--no-share`, the default path, and a restart.

fn proxy(args: &[&str], env: &[(&str, &Path)]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_pddl-art-proxy"));
    command.args(args).env_clear().env("RUST_LOG", "info").env("OPENAI_API_KEY", OPENAI_KEY);
    for (name, value) in env {
        command.env(name, value);
    }
    command.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    command
}

#[tokio::test(flavor = "multi_thread")]
async fn a_restarted_proxy_serves_every_stored_run() {
    let scratch = Scratch::new();
    let db = scratch.db();
    let app = scratch.app();
    let args = [
        "--listen",
        "127.0.0.1:0",
        "--runs-db",
        db.to_str().unwrap(),
        "--app-dir",
        app.to_str().unwrap(),
    ];
    let (child, url) = start_binary(proxy(&args, &[])).await;
    let documents: Vec<String> = vec![
        run_document(1),
        run_document(2).replace("iVBORw0KGgoAAAANSUhEUg==", &"A".repeat(200_000)),
        r#"{"schema_version":"1","record":{"format":"pddl-art-run"},"inputs":null}"#.to_owned(),
    ];
    let mut ids = Vec::new();
    for document in &documents {
        ids.push(share(&url, document).await);
    }
    let log = stop_binary(child);
    assert!(log.contains("keeping shared runs") && log.contains("runs.sqlite3"), "{log}");
    assert!(log.contains("run shared"), "{log}");
    assert!(!log.contains(OPENAI_KEY));

    let (child, url) = start_binary(proxy(&args, &[])).await;
    for (id, document) in ids.iter().zip(&documents) {
        let got = get(&url, &format!("/api/runs/{id}")).await;
        assert_eq!(got.status, 200, "{id}");
        assert_eq!(got.body, document.as_bytes(), "{id}");
        let page = get(&url, &format!("/r/{id}")).await;
        assert_eq!(page.text(), INDEX, "{id}");
    }
    // And it keeps storing beside them.
    share(&url, &run_document(4)).await;
    stop_binary(child);
    assert_eq!(stored_rows(&db), 4);

    // The same file with sharing turned off: nothing is served, nothing is lost.
    let (child, url) = start_binary(proxy(&["--listen", "127.0.0.1:0", "--no-share"], &[])).await;
    assert_eq!(get(&url, &format!("/api/runs/{}", ids[0])).await.status, 404);
    let log = stop_binary(child);
    assert!(log.contains("sharing is disabled"), "{log}");
    assert_eq!(stored_rows(&db), 4);
}

#[tokio::test(flavor = "multi_thread")]
async fn the_database_defaults_under_the_data_folder_and_a_bad_path_stops_startup() {
    let scratch = Scratch::new();
    let data = scratch.base.join("xdg");
    let home = scratch.base.join("home");
    // XDG_DATA_HOME first.
    let (child, url) = start_binary(proxy(
        &["--listen", "127.0.0.1:0"],
        &[("XDG_DATA_HOME", &data), ("HOME", &home)],
    ))
    .await;
    let id = share(&url, &run_document(1)).await;
    stop_binary(child);
    let xdg_db = data.join("pddl-art/runs.sqlite3");
    assert_eq!(stored_rows(&xdg_db), 1, "{id}");
    // Else HOME's .local/share.
    let (child, url) = start_binary(proxy(&["--listen", "127.0.0.1:0"], &[("HOME", &home)])).await;
    share(&url, &run_document(1)).await;
    stop_binary(child);
    assert_eq!(stored_rows(&home.join(".local/share/pddl-art/runs.sqlite3")), 1);
    // Neither: the proxy serves, without sharing, and says why.
    let (child, url) = start_binary(proxy(&["--listen", "127.0.0.1:0"], &[])).await;
    assert_eq!(post(&url, run_document(1)).await.status, 404);
    let log = stop_binary(child);
    assert!(log.contains("neither XDG_DATA_HOME nor HOME is set"), "{log}");

    // A path that cannot be a database stops the proxy with a readable error.
    std::fs::write(scratch.base.join("a-file"), b"x").unwrap();
    let bad = scratch.base.join("a-file/runs.sqlite3");
    let output = proxy(&["--listen", "127.0.0.1:0", "--runs-db", bad.to_str().unwrap()], &[])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("the shared runs database's folder"), "{stderr}");
    assert!(stderr.contains("a-file"), "{stderr}");
    let not_a_db = scratch.base.join("text.sqlite3");
    std::fs::write(&not_a_db, "not a database, only text\n".repeat(200)).unwrap();
    let output = proxy(&["--listen", "127.0.0.1:0", "--runs-db", not_a_db.to_str().unwrap()], &[])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("cannot be opened") && stderr.contains("text.sqlite3"), "{stderr}");
    // `--runs-db` and `--no-share` contradict each other.
    let output = proxy(&["--runs-db", "x.sqlite3", "--no-share"], &[]).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
}
