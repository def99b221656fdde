//! `POST /v1/chat/completions`: routes an OpenAI-shaped request upstream and translates the reply.

use std::convert::Infallible;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use axum::body::Body;
use axum::extract::State;
use axum::extract::rejection::BytesRejection;
use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use bytes::Bytes;
use futures_util::StreamExt;
use futures_util::stream::BoxStream;
use serde_json::Value;
use tokio::sync::OwnedSemaphorePermit;

use crate::app_state::AppState;
use crate::model_route::ModelRoute;
use crate::proxy_error::{ProxyError, StreamFailure};
use crate::upstream::upstream_request::UpstreamRequest;
use crate::wire;
use crate::wire::stream_translator::{StreamError, StreamTranslator};
use vlm::sse::SseParser;

/// The response header that says how many times the upstream call was retried (retried
/// calls may, in rare cases, have been billed more than once).
pub const RETRIES_HEADER: &str = "x-pddl-art-upstream-retries";

/// The top-level field of every reply and chunk that names the endpoint that served it
/// (`openai`, `anthropic`, `gemini` or a configured name); OpenAI clients ignore it.
pub const PROVIDER_FIELD: &str = "provider";

/// The longest upstream SSE line or event accepted.
const MAX_EVENT_BYTES: usize = 8 * 1024 * 1024;

/// Handles a chat completion, plain or streaming (`"stream": true`, answered as OpenAI
/// chunks ending with `data: [DONE]`, or with `data: {"error": ...}` when the upstream
/// stream breaks).
pub async fn chat_completions(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Response {
    let started = Instant::now();
    let (mut response, retries) = match handle(&state, &headers, body, started).await {
        Ok(done) => done,
        Err((error, retries)) => {
            let status = error.status().as_u16();
            tracing::warn!(
                status,
                retries,
                latency_ms = millis(started),
                code = error.code(),
                "chat completion failed"
            );
            (error.into_response(), retries)
        }
    };
    response
        .headers_mut()
        .insert(HeaderName::from_static(RETRIES_HEADER), HeaderValue::from(retries));
    response
}

type Failure = (ProxyError, u32);

async fn handle(
    state: &AppState,
    headers: &HeaderMap,
    body: Result<Bytes, BytesRejection>,
    started: Instant,
) -> Result<(Response, u32), Failure> {
    let first = |error: ProxyError| (error, 0);
    let is_json = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .is_some_and(|v| v.trim().eq_ignore_ascii_case("application/json"));
    if !is_json {
        return Err(first(ProxyError::UnsupportedMediaType));
    }
    let bytes = body.map_err(|rejection| {
        first(if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ProxyError::BodyTooLarge { limit_bytes: state.config().limits.body_limit_bytes }
        } else {
            ProxyError::BadRequest("the body could not be read".to_owned())
        })
    })?;
    let value: Value = serde_json::from_slice(&bytes)
        .map_err(|e| first(ProxyError::BadRequest(format!("the body is not JSON ({e})"))))?;
    drop(bytes);
    let model = value.get("model").and_then(Value::as_str).ok_or_else(|| {
        first(ProxyError::BadRequest("`model` (a string) is required".to_owned()))
    })?;
    let route = ModelRoute::resolve(state.config(), model).map_err(first)?;
    if !value.get("messages").is_some_and(Value::is_array) {
        return Err(first(ProxyError::BadRequest("`messages` (a list) is required".to_owned())));
    }
    let stream = value.get("stream").and_then(Value::as_bool).unwrap_or(false);
    let include_usage =
        value.pointer("/stream_options/include_usage").and_then(Value::as_bool).unwrap_or(false);
    let request = UpstreamRequest::build(&route, value, stream).map_err(first)?;
    let permit =
        state.permits().clone().try_acquire_owned().map_err(|_| first(ProxyError::Busy))?;

    let name = route.endpoint.name.as_str();
    let reply = state.upstream().send(name, &request).await.map_err(|f| (f.error, f.retries))?;
    let retries = reply.retries;
    let upstream_status = reply.response.status();
    if !upstream_status.is_success() {
        let error = state.upstream().status_error(name, reply.response, state.redactor()).await;
        return Err((error, retries));
    }
    let created = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let seed = format!("{:016x}", fastrand::u64(..));

    if !stream {
        let body =
            state.upstream().read_body(name, reply.response).await.map_err(|e| (e, retries))?;
        drop(permit);
        let malformed = |detail: String| {
            (ProxyError::UpstreamMalformed { endpoint: name.to_owned(), detail }, retries)
        };
        let upstream: Value = serde_json::from_slice(&body)
            .map_err(|_| malformed("the reply is not JSON".to_owned()))?;
        let mut completion =
            wire::translate_completion(&route, upstream, created, &seed).map_err(malformed)?;
        if let Some(map) = completion.as_object_mut() {
            map.insert(PROVIDER_FIELD.to_owned(), Value::from(name));
        }
        let text = completion.to_string();
        let text = state.redactor().redact(&text).into_owned();
        tracing::info!(endpoint = name, model = %route.upstream_model, retries, latency_ms = millis(started), "chat completion");
        let response =
            ([(header::CONTENT_TYPE, HeaderValue::from_static("application/json"))], text);
        return Ok((response.into_response(), retries));
    }

    tracing::info!(endpoint = name, model = %route.upstream_model, retries, latency_ms = millis(started), "chat stream started");
    let relay = Relay {
        upstream: reply.response.bytes_stream().boxed(),
        parser: SseParser::new(MAX_EVENT_BYTES),
        translator: wire::stream_translator(&route, include_usage, created, seed),
        state: state.clone(),
        endpoint: route.endpoint.name.clone(),
        idle: state.config().limits.stream_idle_timeout,
        done: false,
        started,
        _permit: permit,
    };
    let body = futures_util::stream::unfold(relay, |mut relay| async move {
        relay.next_piece().await.map(|piece| (Ok::<Bytes, Infallible>(piece), relay))
    });
    let response = (
        [
            (header::CONTENT_TYPE, HeaderValue::from_static("text/event-stream")),
            (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
            (HeaderName::from_static("x-accel-buffering"), HeaderValue::from_static("no")),
        ],
        Body::from_stream(body),
    );
    Ok((response.into_response(), retries))
}

fn millis(started: Instant) -> u64 {
    u64::try_from(started.elapsed().as_millis()).unwrap_or(u64::MAX)
}

/// Relays one upstream event stream to the client as OpenAI chunks.
struct Relay {
    upstream: BoxStream<'static, reqwest::Result<Bytes>>,
    parser: SseParser,
    translator: Box<dyn StreamTranslator>,
    state: AppState,
    endpoint: String,
    idle: Duration,
    done: bool,
    started: Instant,
    /// Held until the stream ends: it counts against the concurrency cap.
    _permit: OwnedSemaphorePermit,
}

impl Relay {
    /// The next bytes for the client, `None` once the stream is over.
    async fn next_piece(&mut self) -> Option<Bytes> {
        while !self.done {
            let mut events = Vec::new();
            let mut chunks = Vec::new();
            let outcome: Result<bool, ProxyError> =
                match tokio::time::timeout(self.idle, self.upstream.next()).await {
                    Err(_) => Err(self.stalled()),
                    Ok(None) => self
                        .translator
                        .on_end(&mut chunks)
                        .map(|()| true)
                        .map_err(|e| self.stream_error(e)),
                    Ok(Some(Err(err))) if err.is_timeout() => Err(self.stalled()),
                    Ok(Some(Err(_))) => Err(self.broken(
                        StreamFailure::Truncated,
                        "the upstream connection broke off before the reply was complete"
                            .to_owned(),
                    )),
                    Ok(Some(Ok(bytes))) => self.translate(&bytes, &mut events, &mut chunks),
                };
            let mut out = String::new();
            for mut chunk in chunks {
                if let Some(map) = chunk.as_object_mut() {
                    map.insert(PROVIDER_FIELD.to_owned(), Value::from(self.endpoint.as_str()));
                }
                push_event(&mut out, &chunk);
            }
            match outcome {
                Ok(true) => {
                    out.push_str("data: [DONE]\n\n");
                    self.done = true;
                    tracing::info!(endpoint = %self.endpoint, latency_ms = millis(self.started), "chat stream finished");
                }
                Ok(false) => {}
                Err(error) => {
                    push_event(&mut out, &error.body_json());
                    self.done = true;
                    tracing::warn!(endpoint = %self.endpoint, code = error.code(), latency_ms = millis(self.started), "chat stream broke off");
                }
            }
            if !out.is_empty() {
                let out = match self.state.redactor().redact(&out) {
                    std::borrow::Cow::Borrowed(_) => out,
                    std::borrow::Cow::Owned(redacted) => redacted,
                };
                return Some(Bytes::from(out));
            }
        }
        None
    }

    /// Feeds upstream bytes through the parser and translator; `Ok(true)` when complete.
    fn translate(
        &mut self,
        bytes: &[u8],
        events: &mut Vec<vlm::sse::SseEvent>,
        chunks: &mut Vec<Value>,
    ) -> Result<bool, ProxyError> {
        let parsed = self.parser.feed(bytes, events);
        for event in events.iter() {
            self.translator.on_event(event, chunks).map_err(|e| self.stream_error(e))?;
            if self.translator.is_complete() {
                self.translator.on_end(chunks).map_err(|e| self.stream_error(e))?;
                return Ok(true);
            }
        }
        parsed.map_err(|e| self.broken(StreamFailure::Malformed, e.to_string()))?;
        Ok(false)
    }

    fn broken(&self, failure: StreamFailure, detail: String) -> ProxyError {
        ProxyError::UpstreamStream { endpoint: self.endpoint.clone(), failure, detail }
    }

    fn stalled(&self) -> ProxyError {
        self.broken(StreamFailure::Stalled, format!("no data for {} s", self.idle.as_secs_f64()))
    }

    fn stream_error(&self, error: StreamError) -> ProxyError {
        let failure = match error {
            StreamError::Truncated => StreamFailure::Truncated,
            StreamError::Malformed(_) => StreamFailure::Malformed,
            StreamError::Upstream(_) => StreamFailure::Reported,
        };
        self.broken(failure, error.to_string())
    }
}

fn push_event(out: &mut String, value: &Value) {
    out.push_str("data: ");
    out.push_str(&value.to_string());
    out.push_str("\n\n");
}
