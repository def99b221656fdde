//! The browser app's static files (`--app-dir`): bodies, content types, precompressed
//! variants chosen by `Accept-Encoding`, cache rules, paths that cannot leave the folder, the
//! API's priority and guards, and no folder = the API alone.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use axum::extract::ConnectInfo;
use common::*;
use http_body_util::BodyExt;
use pddl_art_proxy::app_state::StateError;
use serde_json::json;
use tower::ServiceExt;

const INDEX: &str =
    "<!doctype html><title>pddl-art</title><script type=module src=/app-3f9a1c0d2b.js></script>";
const WORKER: &str = "import init from './engine-0a1b2c3d4e.js'; self.onmessage = () => {};";
const WASM: &[u8] = b"\0asm\x01\0\0\0 identity";
const WASM_GZ: &[u8] = b"\x1f\x8b gzip variant";
const WASM_BR: &[u8] = b"brotli variant";
const SECRET: &str = "outside-the-app-folder: secret";

const IMMUTABLE: &str = "public, max-age=31536000, immutable";

/// A scratch folder: `app/` (the app) beside `secret.txt` and `outside/` (which it must
/// never serve), removed on drop.
struct Scratch {
    base: PathBuf,
}

impl Scratch {
    fn new() -> Scratch {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let base = std::env::temp_dir().join(format!(
            "pddl-art-app-files-{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&base);
        let app = base.join("app");
        std::fs::create_dir_all(app.join("assets")).unwrap();
        std::fs::create_dir_all(base.join("outside")).unwrap();
        let write = |path: &Path, bytes: &[u8]| std::fs::write(path, bytes).unwrap();
        write(&base.join("secret.txt"), SECRET.as_bytes());
        write(&base.join("outside/secret.txt"), SECRET.as_bytes());
        write(&base.join("outside/worker.js.br"), SECRET.as_bytes());
        write(&app.join("index.html"), INDEX.as_bytes());
        write(&app.join("worker.js"), WORKER.as_bytes());
        write(&app.join("app-3f9a1c0d2b.wasm"), WASM);
        write(&app.join("app-3f9a1c0d2b.wasm.gz"), WASM_GZ);
        write(&app.join("app-3f9a1c0d2b.wasm.br"), WASM_BR);
        write(&app.join("app-3f9a1c0d2b.js"), b"export default 1;");
        write(&app.join("style.3f9a1c0d.css"), b"body { margin: 0 }");
        write(&app.join("manifest.json"), b"{}");
        write(&app.join("assets/logo.svg"), b"<svg xmlns='http://www.w3.org/2000/svg'/>");
        write(&app.join("assets/icon.png"), b"\x89PNG\r\n\x1a\n");
        write(&app.join(".hidden"), SECRET.as_bytes());
        #[cfg(unix)]
        {
            use std::os::unix::fs::symlink;
            symlink(base.join("secret.txt"), app.join("escape.txt")).unwrap();
            symlink(base.join("outside"), app.join("linkdir")).unwrap();
            // A precompressed sibling that leads out of the folder is not used either.
            symlink(base.join("outside/worker.js.br"), app.join("worker.js.br")).unwrap();
            // A link that stays inside is fine.
            symlink(app.join("worker.js"), app.join("alias.js")).unwrap();
        }
        Scratch { base }
    }

    fn app(&self) -> PathBuf {
        self.base.join("app")
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.base);
    }
}

fn state_with_app(scratch: &Scratch) -> AppState {
    let upstream_less =
        Config { limits: test_limits(), app_dir: Some(scratch.app()), ..Config::default() };
    state(upstream_less)
}

/// Sends a request and keeps the body as bytes.
async fn get_bytes(
    state: &AppState,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    client: Option<SocketAddr>,
) -> (u16, axum::http::HeaderMap, Vec<u8>) {
    let mut request = axum::http::Request::builder().method(method).uri(path);
    for (name, value) in headers {
        request = request.header(*name, *value);
    }
    let mut request = request.body(axum::body::Body::empty()).unwrap();
    if let Some(client) = client {
        request.extensions_mut().insert(ConnectInfo(client));
    }
    let response = app(state.clone()).oneshot(request).await.unwrap();
    let status = response.status().as_u16();
    let headers = response.headers().clone();
    let body = response.into_body().collect().await.unwrap().to_bytes().to_vec();
    (status, headers, body)
}

fn header<'a>(headers: &'a axum::http::HeaderMap, name: &str) -> Option<&'a str> {
    headers.get(name).and_then(|v| v.to_str().ok())
}

fn varies_by_encoding(headers: &axum::http::HeaderMap) -> bool {
    headers
        .get_all("vary")
        .iter()
        .filter_map(|v| v.to_str().ok())
        .any(|v| v.to_ascii_lowercase().contains("accept-encoding"))
}

#[tokio::test]
async fn serves_index_worker_and_hashed_files_with_their_types_and_cache_rules() {
    let scratch = Scratch::new();
    let state = state_with_app(&scratch);
    let cases: [(&str, &[u8], &str, &str); 9] = [
        ("/", INDEX.as_bytes(), "text/html; charset=utf-8", "no-cache"),
        ("/index.html", INDEX.as_bytes(), "text/html; charset=utf-8", "no-cache"),
        ("/worker.js", WORKER.as_bytes(), "text/javascript", "no-cache"),
        ("/app-3f9a1c0d2b.wasm", WASM, "application/wasm", IMMUTABLE),
        ("/app-3f9a1c0d2b.js", b"export default 1;", "text/javascript", IMMUTABLE),
        ("/style.3f9a1c0d.css", b"body { margin: 0 }", "text/css; charset=utf-8", IMMUTABLE),
        ("/manifest.json", b"{}", "application/json", "no-cache"),
        (
            "/assets/logo.svg",
            b"<svg xmlns='http://www.w3.org/2000/svg'/>",
            "image/svg+xml",
            "no-cache",
        ),
        ("/assets/icon.png", b"\x89PNG\r\n\x1a\n", "image/png", "no-cache"),
    ];
    for (path, body, content_type, cache) in cases {
        let (status, headers, got) = get_bytes(&state, "GET", path, &[], None).await;
        assert_eq!(status, 200, "{path}");
        assert_eq!(got, body, "{path}");
        assert_eq!(header(&headers, "content-type"), Some(content_type), "{path}");
        assert_eq!(header(&headers, "cache-control"), Some(cache), "{path}");
        assert_eq!(header(&headers, "x-content-type-options"), Some("nosniff"), "{path}");
        assert_eq!(header(&headers, "content-encoding"), None, "{path}");
        assert!(varies_by_encoding(&headers), "{path}");
        assert!(header(&headers, "etag").is_some_and(|t| t.starts_with("W/\"")), "{path}");
    }
    // HEAD: the same headers, no body.
    let (status, headers, body) = get_bytes(&state, "HEAD", "/worker.js", &[], None).await;
    assert_eq!(status, 200);
    assert_eq!(header(&headers, "content-type"), Some("text/javascript"));
    assert!(body.is_empty());
    // A link that stays inside the folder is followed.
    #[cfg(unix)]
    assert_eq!(get_bytes(&state, "GET", "/alias.js", &[], None).await.2, WORKER.as_bytes());
}

#[tokio::test]
async fn precompressed_variants_follow_accept_encoding() {
    let scratch = Scratch::new();
    let state = state_with_app(&scratch);
    let cases: [(Option<&str>, &[u8], Option<&str>); 8] = [
        (Some("gzip, deflate, br, zstd"), WASM_BR, Some("br")),
        (Some("br"), WASM_BR, Some("br")),
        (Some("gzip;q=1.0, br;q=0.1"), WASM_BR, Some("br")),
        (Some("gzip, deflate"), WASM_GZ, Some("gzip")),
        (Some("br;q=0, gzip"), WASM_GZ, Some("gzip")),
        (Some("identity"), WASM, None),
        (Some("br;q=0, gzip;q=0"), WASM, None),
        (None, WASM, None),
    ];
    let path = "/app-3f9a1c0d2b.wasm";
    let mut etags = Vec::new();
    for (accept, body, encoding) in cases {
        let headers: Vec<(&str, &str)> =
            accept.map(|a| ("accept-encoding", a)).into_iter().collect();
        let (status, headers, got) = get_bytes(&state, "GET", path, &headers, None).await;
        assert_eq!(status, 200, "{accept:?}");
        assert_eq!(got, body, "{accept:?}");
        assert_eq!(header(&headers, "content-encoding"), encoding, "{accept:?}");
        // The type is the file's, whatever the encoding: streaming compilation needs it.
        assert_eq!(header(&headers, "content-type"), Some("application/wasm"), "{accept:?}");
        assert_eq!(header(&headers, "cache-control"), Some(IMMUTABLE), "{accept:?}");
        assert!(varies_by_encoding(&headers), "{accept:?}");
        etags.push((encoding, header(&headers, "etag").unwrap().to_owned()));
    }
    // Each variant has its own validator.
    let br = etags.iter().find(|(e, _)| *e == Some("br")).unwrap();
    let plain = etags.iter().find(|(e, _)| e.is_none()).unwrap();
    assert_ne!(br.1, plain.1);

    // No variant on disk: the file itself, whatever is accepted.
    let (_, headers, got) =
        get_bytes(&state, "GET", "/index.html", &[("accept-encoding", "br, gzip")], None).await;
    assert_eq!(got, INDEX.as_bytes());
    assert_eq!(header(&headers, "content-encoding"), None);
}

#[tokio::test]
async fn unchanged_files_revalidate_with_304() {
    let scratch = Scratch::new();
    let state = state_with_app(&scratch);
    let (_, headers, _) = get_bytes(&state, "GET", "/worker.js", &[], None).await;
    let etag = header(&headers, "etag").unwrap().to_owned();
    let (status, headers, body) =
        get_bytes(&state, "GET", "/worker.js", &[("if-none-match", &etag)], None).await;
    assert_eq!(status, 304);
    assert!(body.is_empty());
    assert_eq!(header(&headers, "cache-control"), Some("no-cache"));
    assert_eq!(header(&headers, "etag"), Some(etag.as_str()));
    let (status, _, body) =
        get_bytes(&state, "GET", "/worker.js", &[("if-none-match", "W/\"other\"")], None).await;
    assert_eq!(status, 200);
    assert_eq!(body, WORKER.as_bytes());
}

#[tokio::test]
async fn paths_cannot_leave_the_app_folder() {
    let scratch = Scratch::new();
    let state = state_with_app(&scratch);
    let refused = [
        "/../Cargo.toml",
        "/../secret.txt",
        "/%2e%2e/secret.txt",
        "/%2E%2E/secret.txt",
        "/%2e%2e/x",
        "/assets/../../secret.txt",
        "/assets/%2e%2e%2f%2e%2e%2fsecret.txt",
        "/..%2fsecret.txt",
        "/..%5csecret.txt",
        "/%2fetc%2fpasswd",
        "//etc/passwd",
        "/escape.txt",
        "/linkdir/secret.txt",
        "/linkdir/",
        "/.hidden",
        "/./index.html",
        "/assets",
        "/assets/",
        "/nope.js",
        "/app-3f9a1c0d2b.wasm%00.png",
        "/%zz",
    ];
    for path in refused {
        let (status, headers, body) = get_bytes(&state, "GET", path, &[], None).await;
        assert_eq!(status, 404, "{path}");
        let body = String::from_utf8(body).unwrap();
        assert!(body.starts_with("Not found"), "{path}: {body}");
        assert!(!body.contains("secret"), "{path}: {body}");
        assert_eq!(header(&headers, "content-type"), Some("text/plain; charset=utf-8"), "{path}");
    }
    // A `.br` sibling that is a link out of the folder is not served: the file itself is.
    let (status, headers, body) =
        get_bytes(&state, "GET", "/worker.js", &[("accept-encoding", "br")], None).await;
    assert_eq!(status, 200);
    assert_eq!(body, WORKER.as_bytes());
    assert_eq!(header(&headers, "content-encoding"), None);
    // Only GET and HEAD.
    let (status, _, _) = get_bytes(&state, "POST", "/index.html", &[], None).await;
    assert_eq!(status, 405);
}

#[tokio::test]
async fn the_api_keeps_priority_and_its_guards_while_files_need_neither() {
    let scratch = Scratch::new();
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let mut config = config_for(&upstream);
    config.app_dir = Some(scratch.app());
    config.token = Some(Secret::new("proxy-token-0123456789"));
    config.limits.rate_burst = 2;
    config.limits.rate_per_sec = 0.01;
    let state = state(config);
    let browser: SocketAddr = "127.0.0.1:50000".parse().unwrap();

    // A page load: many files from one loopback client, no token, the app's own origin on
    // some requests (module scripts and fetches may carry it).
    for round in 0..5 {
        for path in ["/", "/worker.js", "/app-3f9a1c0d2b.wasm", "/style.3f9a1c0d.css"] {
            let origin = [("origin", APP_ORIGIN)];
            let headers: &[(&str, &str)] = if round % 2 == 0 { &[] } else { &origin };
            let (status, _, _) = get_bytes(&state, "GET", path, headers, Some(browser)).await;
            assert_eq!(status, 200, "{path} (round {round})");
        }
    }
    // The API still needs the token, and answers JSON, not files.
    let (status, headers, _) = get_bytes(&state, "GET", "/v1/models", &[], Some(browser)).await;
    assert_eq!(status, 401);
    assert_eq!(header(&headers, "content-type"), Some("application/json"));
    let auth = ("authorization", "Bearer proxy-token-0123456789");
    let (status, _, body) = get_bytes(&state, "GET", "/v1/models", &[auth], Some(browser)).await;
    assert_eq!(status, 200);
    let listed: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(listed["object"], "list");
    // ... and its rate limit (burst 2, both used above): 429, while files still load.
    let (status, _, _) = get_bytes(&state, "GET", "/v1/models", &[auth], Some(browser)).await;
    assert_eq!(status, 429);
    let (status, _, _) = get_bytes(&state, "GET", "/", &[], Some(browser)).await;
    assert_eq!(status, 200);
    let chat = send(
        &state,
        "POST",
        "/v1/chat/completions",
        &[("content-type", "application/json")],
        Some(
            json!({"model": "openai/scn-gpt", "messages": [{"role": "user", "content": "hi"}]})
                .to_string(),
        ),
    )
    .await;
    assert_eq!(chat.status, 401);
    // Another method on an API path is still the API's (its guard answers), not a file lookup.
    let (status, _, _) = get_bytes(&state, "GET", "/v1/chat/completions", &[], None).await;
    assert_eq!(status, 401);
    let (status, _, body) = get_bytes(&state, "GET", "/healthz", &[], None).await;
    assert_eq!(status, 200);
    assert_eq!(body, br#"{"status":"ok"}"#);
    // Other web pages are refused, files included (the origin check covers every route).
    let evil = [("origin", "https://evil.example")];
    assert_eq!(get_bytes(&state, "GET", "/", &evil, None).await.0, 403);
    assert_eq!(get_bytes(&state, "GET", "/v1/models", &evil, None).await.0, 403);
}

#[tokio::test]
async fn without_an_app_dir_only_the_api_is_served() {
    let scratch = Scratch::new();
    let upstream = FakeUpstream::start(vec![Reply::Scenario]).await;
    let state = state(config_for(&upstream));
    assert!(state.app_files().is_none());
    for path in ["/", "/index.html", "/worker.js", "/app-3f9a1c0d2b.wasm"] {
        let (status, _, body) = get_bytes(&state, "GET", path, &[], None).await;
        // Axum's own 404, as before the option existed.
        assert_eq!(status, 404, "{path}");
        assert!(body.is_empty(), "{path}");
    }
    assert_eq!(get_bytes(&state, "GET", "/healthz", &[], None).await.0, 200);
    assert_eq!(get_bytes(&state, "GET", "/v1/models", &[], None).await.0, 200);
    drop(scratch);
}

#[test]
fn an_unusable_app_dir_is_refused() {
    let scratch = Scratch::new();
    let with_dir = |dir: PathBuf| Config { app_dir: Some(dir), ..Config::default() };
    let missing = AppState::new(with_dir(scratch.base.join("no-such-folder")), &[]);
    assert!(matches!(missing, Err(StateError::AppDir(_))), "a missing folder");
    let file = AppState::new(with_dir(scratch.app().join("index.html")), &[]);
    let message = file.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(message.contains("is not a directory"), "{message}");
}
