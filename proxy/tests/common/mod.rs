//! Test helpers: fake upstream servers on 127.0.0.1 that speak the providers' wire formats,
//! and a proxy state wired to them.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

pub mod scenario;

use std::collections::VecDeque;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::Router;
use axum::body::{Body, to_bytes};
use axum::extract::Request;
use axum::http::{HeaderMap, HeaderValue, StatusCode};
use axum::response::Response;
use http_body_util::BodyExt;
use pddl_art_proxy::upstream::retry_policy::RetryPolicy;
pub use pddl_art_proxy::{AppState, Config, Endpoint, EndpointKind, Limits, Secret, app};
use serde_json::Value;
use tower::ServiceExt;

/// Distinctive fake keys: no response, error, header or log line may ever contain them.
pub const OPENAI_KEY: &str = "sk-FAKE-openai-key-9f3a7c1e5b";
pub const ANTHROPIC_KEY: &str = "sk-ant-FAKE-anthropic-key-4d2e8b";
pub const GEMINI_KEY: &str = "AIzaFAKE-gemini-key-6c1f0a";
pub const ALL_KEYS: [&str; 3] = [OPENAI_KEY, ANTHROPIC_KEY, GEMINI_KEY];

/// One request the fake upstream received.
#[derive(Clone, Debug)]
pub struct Recorded {
    pub method: String,
    pub path_and_query: String,
    pub headers: HeaderMap,
    pub body: Vec<u8>,
}

impl Recorded {
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body).expect("upstream request body is JSON")
    }
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.get(name).and_then(|v| v.to_str().ok())
    }
}

/// A scripted reply of the fake upstream.
#[derive(Clone, Debug)]
pub enum Reply {
    /// A JSON body with a status and extra headers.
    Json { status: u16, body: Value, headers: Vec<(&'static str, &'static str)> },
    /// Any body with a content type.
    Raw { status: u16, content_type: &'static str, body: String },
    /// An event stream sent in pieces, `delay` apart.
    Sse { pieces: Vec<String>, delay: Duration },
    /// An event stream that is cut off (connection aborted) after its pieces.
    SseAbort { pieces: Vec<String> },
    /// Waits, then replies.
    Slow { delay: Duration, then: Box<Reply> },
    /// A JSON reply whose body breaks off (connection aborted) after `prefix`.
    JsonCut { prefix: String },
    /// The reply [`scenario::reply`] computes from the request (any format, plain or SSE).
    Scenario,
    /// A fake model of the pipeline's questions: the next text for the prompt's stage (its
    /// `<!-- pddl-art prompt: STAGE, version N -->` line), in the request's format.
    Model(scenario::StageReplies),
}

impl Reply {
    pub fn ok(body: Value) -> Reply {
        Reply::Json { status: 200, body, headers: vec![] }
    }
    pub fn status(status: u16, body: Value) -> Reply {
        Reply::Json { status, body, headers: vec![] }
    }
    /// SSE with `event:` names (Anthropic style): pairs of (event, data).
    pub fn named_events(events: &[(&str, Value)]) -> Reply {
        Reply::Sse {
            pieces: events.iter().map(|(e, d)| format!("event: {e}\ndata: {d}\n\n")).collect(),
            delay: Duration::ZERO,
        }
    }
    /// SSE with data lines only (OpenAI and Gemini style).
    pub fn data_events(data: &[String]) -> Reply {
        Reply::Sse {
            pieces: data.iter().map(|d| format!("data: {d}\n\n")).collect(),
            delay: Duration::ZERO,
        }
    }
}

/// A fake provider on 127.0.0.1 (port 0) that records requests and plays scripted replies
/// (the last one repeats).
pub struct FakeUpstream {
    pub addr: SocketAddr,
    requests: Arc<Mutex<Vec<Recorded>>>,
}

impl FakeUpstream {
    pub async fn start(replies: Vec<Reply>) -> FakeUpstream {
        FakeUpstream::start_on(0, replies).await.unwrap()
    }

    /// The same on a chosen port of 127.0.0.1 (0: a free one).
    pub async fn start_on(port: u16, replies: Vec<Reply>) -> std::io::Result<FakeUpstream> {
        let requests = Arc::new(Mutex::new(Vec::new()));
        let queue = Arc::new(Mutex::new(VecDeque::from(replies)));
        let recorded = requests.clone();
        let router = Router::new().fallback(move |request: Request| {
            let recorded = recorded.clone();
            let queue = queue.clone();
            async move {
                let (parts, body) = request.into_parts();
                let body = to_bytes(body, usize::MAX).await.unwrap().to_vec();
                let request = Recorded {
                    method: parts.method.to_string(),
                    path_and_query: parts
                        .uri
                        .path_and_query()
                        .map(|p| p.to_string())
                        .unwrap_or_default(),
                    headers: parts.headers,
                    body,
                };
                recorded.lock().unwrap().push(request.clone());
                let reply = {
                    let mut queue = queue.lock().unwrap();
                    if queue.len() > 1 {
                        queue.pop_front().unwrap()
                    } else {
                        queue.front().cloned().unwrap()
                    }
                };
                let reply = match reply {
                    Reply::Scenario => scenario::reply(&request),
                    Reply::Model(replies) => replies.reply(&request),
                    other => other,
                };
                respond(reply).await
            }
        });
        let listener = tokio::net::TcpListener::bind(("127.0.0.1", port)).await?;
        let addr = listener.local_addr()?;
        tokio::spawn(async move { axum::serve(listener, router).await.unwrap() });
        Ok(FakeUpstream { addr, requests })
    }

    pub fn url(&self) -> String {
        format!("http://{}", self.addr)
    }

    pub fn requests(&self) -> Vec<Recorded> {
        self.requests.lock().unwrap().clone()
    }
}

fn respond(reply: Reply) -> std::pin::Pin<Box<dyn Future<Output = Response> + Send>> {
    Box::pin(async move {
        match reply {
            Reply::Json { status, body, headers } => {
                let mut response = Response::builder()
                    .status(status)
                    .header("content-type", "application/json")
                    // Upstream internals that must never reach the client.
                    .header("x-upstream-internal", "trace-id-upstream-secret")
                    .header("set-cookie", "upstream_session=1")
                    .header("openai-organization", "org-upstream");
                for (name, value) in headers {
                    response = response.header(name, value);
                }
                response.body(Body::from(body.to_string())).unwrap()
            }
            Reply::Raw { status, content_type, body } => Response::builder()
                .status(status)
                .header("content-type", content_type)
                .body(Body::from(body))
                .unwrap(),
            Reply::Sse { pieces, delay } => {
                let stream = futures_util::stream::iter(pieces).then(move |piece| async move {
                    if !delay.is_zero() {
                        tokio::time::sleep(delay).await;
                    }
                    Ok::<_, std::io::Error>(piece)
                });
                Response::builder()
                    .header("content-type", "text/event-stream")
                    .header("x-upstream-internal", "trace-id-upstream-secret")
                    .body(Body::from_stream(stream))
                    .unwrap()
            }
            Reply::SseAbort { pieces } => {
                let items = pieces
                    .into_iter()
                    .map(Ok)
                    .chain(std::iter::once(Err(std::io::Error::other("cut"))));
                // Paced, so that the headers and the first events are on the wire before the cut.
                let stream = futures_util::stream::iter(items).then(|item| async move {
                    tokio::time::sleep(Duration::from_millis(20)).await;
                    item
                });
                Response::builder()
                    .header("content-type", "text/event-stream")
                    .body(Body::from_stream(stream))
                    .unwrap()
            }
            Reply::Slow { delay, then } => {
                tokio::time::sleep(delay).await;
                respond(*then).await
            }
            Reply::JsonCut { prefix } => {
                let items = [Ok(prefix), Err(std::io::Error::other("cut"))];
                let stream = futures_util::stream::iter(items).then(|item| async move {
                    tokio::time::sleep(Duration::from_millis(20)).await;
                    item
                });
                Response::builder()
                    .header("content-type", "application/json")
                    .body(Body::from_stream(stream))
                    .unwrap()
            }
            // Resolved against the request before `respond` is called.
            Reply::Scenario | Reply::Model(_) => {
                Response::builder().status(500).body(Body::empty()).unwrap()
            }
        }
    })
}

use futures_util::StreamExt;

/// Limits for tests: quick retries and timeouts, no rate limit to speak of.
pub fn test_limits() -> Limits {
    Limits {
        rate_burst: 10_000,
        rate_per_sec: 10_000.0,
        share_rate_burst: 10_000,
        share_rate_per_hour: 10_000.0,
        connect_timeout: Duration::from_secs(2),
        request_timeout: Duration::from_millis(1500),
        first_byte_timeout: Duration::from_millis(1500),
        stream_idle_timeout: Duration::from_millis(1500),
        retry: RetryPolicy {
            max_retries: 2,
            base_delay: Duration::from_millis(5),
            max_delay: Duration::from_millis(20),
            max_retry_after: Duration::from_secs(2),
        },
        ..Limits::default()
    }
}

pub fn endpoint(name: &str, kind: EndpointKind, base_url: String, key: Option<&str>) -> Endpoint {
    Endpoint { name: name.into(), kind, base_url, key: key.map(Secret::new), models: None }
}

/// The three providers, all pointed at `upstream`, with the fake keys.
pub fn config_for(upstream: &FakeUpstream) -> Config {
    Config {
        endpoints: vec![
            endpoint(
                "openai",
                EndpointKind::OpenAi,
                format!("{}/v1", upstream.url()),
                Some(OPENAI_KEY),
            ),
            endpoint("anthropic", EndpointKind::Anthropic, upstream.url(), Some(ANTHROPIC_KEY)),
            endpoint("gemini", EndpointKind::Gemini, upstream.url(), Some(GEMINI_KEY)),
        ],
        limits: test_limits(),
        ..Config::default()
    }
}

pub const APP_ORIGIN: &str = "http://127.0.0.1:8080";

pub fn state(config: Config) -> AppState {
    AppState::new(config, &[APP_ORIGIN.to_owned()]).unwrap()
}

/// A reply the proxy gave.
#[derive(Debug)]
pub struct Answer {
    pub status: StatusCode,
    pub headers: HeaderMap,
    pub body: String,
}

impl Answer {
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or_else(|_| panic!("not JSON: {}", self.body))
    }
    pub fn retries(&self) -> Option<u32> {
        self.headers.get("x-pddl-art-upstream-retries").and_then(|v| v.to_str().ok()?.parse().ok())
    }
    /// The `data:` payloads of an SSE body.
    pub fn events(&self) -> Vec<String> {
        self.body
            .split("\n\n")
            .filter(|e| !e.is_empty())
            .map(|e| {
                e.strip_prefix("data: ")
                    .unwrap_or_else(|| panic!("not a data event: {e:?}"))
                    .to_owned()
            })
            .collect()
    }
    /// Everything the client saw, for leak scans.
    pub fn everything(&self) -> String {
        let headers: Vec<String> = self
            .headers
            .iter()
            .map(|(k, v)| format!("{k}: {}", String::from_utf8_lossy(v.as_bytes())))
            .collect();
        format!("{}\n{}\n{}", self.status, headers.join("\n"), self.body)
    }
}

/// Sends one request through `app(state)` with `oneshot`.
pub async fn send(
    state: &AppState,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: Option<String>,
) -> Answer {
    let mut request = Request::builder().method(method).uri(path);
    for (name, value) in headers {
        request = request.header(*name, HeaderValue::from_str(value).unwrap());
    }
    let request = request.body(body.map(Body::from).unwrap_or_else(Body::empty)).unwrap();
    let response = app(state.clone()).oneshot(request).await.unwrap();
    let status = response.status();
    let headers = response.headers().clone();
    let bytes = response.into_body().collect().await.unwrap().to_bytes();
    Answer { status, headers, body: String::from_utf8(bytes.to_vec()).unwrap() }
}

/// POSTs a chat request (JSON).
pub async fn chat(state: &AppState, body: Value) -> Answer {
    send(
        state,
        "POST",
        "/v1/chat/completions",
        &[("content-type", "application/json")],
        Some(body.to_string()),
    )
    .await
}

/// Starts the proxy binary `command` (stdout piped) and reads the address it prints first.
pub async fn start_binary(mut command: std::process::Command) -> (std::process::Child, String) {
    use std::io::{BufRead, BufReader};
    let mut child = command.spawn().unwrap();
    let stdout = child.stdout.take().unwrap();
    let line = tokio::task::spawn_blocking(move || {
        let mut line = String::new();
        BufReader::new(stdout).read_line(&mut line).unwrap();
        line
    })
    .await
    .unwrap();
    let url = line
        .trim()
        .strip_prefix("pddl-art-proxy listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_owned();
    (child, url)
}

/// Kills a proxy binary (no clean shutdown) and returns what it logged.
pub fn stop_binary(mut child: std::process::Child) -> String {
    child.kill().unwrap();
    let output = child.wait_with_output().unwrap();
    String::from_utf8_lossy(&output.stderr).into_owned()
}
