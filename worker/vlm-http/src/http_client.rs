//! The HTTP client for OpenAI Chat Completions: reqwest natively, fetch (gloo-net) in wasm.

use vlm::openai::{self, StreamAccumulator};
use vlm::{BoxFuture, ChatRequest, ChatResponse, VlmClient, VlmError};

/// The pddl-art proxy on loopback (`pddl-art-proxy`'s default listen address).
pub const DEFAULT_BASE_URL: &str = "http://127.0.0.1:8080/v1";

/// Ollama's OpenAI-compatible endpoint on loopback.
pub const OLLAMA_BASE_URL: &str = "http://127.0.0.1:11434/v1";

/// The environment variable that holds the proxy's bearer token (read by binaries, not here).
pub const PROXY_TOKEN_ENV: &str = "PDDL_ART_PROXY_TOKEN";

/// Where and how an [`HttpClient`] connects.
#[derive(Clone)]
pub struct HttpConfig {
    /// The API root, ending in `/v1` (the client POSTs to `{base_url}/chat/completions`).
    pub base_url: String,
    /// A bearer token: the proxy's `PDDL_ART_PROXY_TOKEN`, or a key when talking to a server
    /// directly. Sent only in the `Authorization` header, never shown by `Debug` or errors.
    pub api_key_or_token: Option<String>,
    /// Without streaming, the longest a whole exchange may take; with streaming, the longest
    /// wait for the reply's headers and then between two chunks. In seconds.
    pub timeout_secs: f64,
    /// Ask for a streamed (SSE) reply and assemble it (the result is the same response).
    pub stream: bool,
    /// A label to put in responses' `provider` instead of the server's.
    pub provider: Option<String>,
}

impl Default for HttpConfig {
    /// The proxy on loopback, no token, 120 s, not streamed.
    fn default() -> HttpConfig {
        HttpConfig {
            base_url: DEFAULT_BASE_URL.to_owned(),
            api_key_or_token: None,
            timeout_secs: 120.0,
            stream: false,
            provider: None,
        }
    }
}

impl std::fmt::Debug for HttpConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HttpConfig")
            .field("base_url", &self.base_url)
            .field("api_key_or_token", &self.api_key_or_token.as_ref().map(|_| "<redacted>"))
            .field("timeout_secs", &self.timeout_secs)
            .field("stream", &self.stream)
            .field("provider", &self.provider)
            .finish()
    }
}

/// A [`VlmClient`] that POSTs OpenAI Chat Completions JSON over HTTP.
///
/// Statuses map to errors: 429 is [`VlmError::RateLimited`] with the `Retry-After` seconds
/// (an HTTP-date is not read: `None`), other non-2xx [`VlmError::Http`] with the body's error
/// message; a timeout is [`VlmError::Timeout`], a body that is not a reply
/// [`VlmError::MalformedReply`], a stream that stops early [`VlmError::TruncatedStream`],
/// and a failed connection [`VlmError::Transport`]. It never retries (the proxy does).
/// The token never appears in an error, even if the server echoes it.
/// `latency_ms` is the time from sending to the whole reply. In the browser, streaming reads
/// the whole body first, and the timeout bounds the whole exchange.
#[derive(Debug)]
pub struct HttpClient {
    config: HttpConfig,
    endpoint: String,
    #[cfg(not(target_arch = "wasm32"))]
    http: reqwest::Client,
}

impl HttpClient {
    /// A client with this configuration; the base URL must be `http://` or `https://` and
    /// the timeout positive.
    pub fn new(config: HttpConfig) -> Result<HttpClient, VlmError> {
        let base = config.base_url.trim().trim_end_matches('/');
        if !(base.starts_with("http://") || base.starts_with("https://")) {
            return Err(VlmError::Transport(format!(
                "the base URL must start with http:// or https://, not `{base}`"
            )));
        }
        if !(config.timeout_secs.is_finite() && config.timeout_secs > 0.0) {
            return Err(VlmError::Transport(format!(
                "the timeout must be a positive number of seconds, not {}",
                config.timeout_secs
            )));
        }
        let endpoint = format!("{base}/chat/completions");
        #[cfg(not(target_arch = "wasm32"))]
        let http = reqwest::Client::builder()
            .build()
            .map_err(|e| VlmError::Transport(format!("cannot set up HTTP: {}", chain(&e))))?;
        Ok(HttpClient {
            config,
            endpoint,
            #[cfg(not(target_arch = "wasm32"))]
            http,
        })
    }

    /// A client for the pddl-art proxy on loopback, with this token (if the proxy needs one).
    pub fn proxy(token: Option<String>) -> Result<HttpClient, VlmError> {
        HttpClient::new(HttpConfig { api_key_or_token: token, ..HttpConfig::default() })
    }

    /// The configuration.
    pub fn config(&self) -> &HttpConfig {
        &self.config
    }

    /// The URL requests go to.
    pub fn endpoint(&self) -> &str {
        &self.endpoint
    }

    /// Applies the configured provider label.
    fn label(&self, mut response: ChatResponse) -> ChatResponse {
        if let Some(provider) = &self.config.provider {
            response.provider = provider.clone();
        }
        response
    }
}

impl VlmClient for HttpClient {
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>> {
        Box::pin(async move {
            let token = self.config.api_key_or_token.as_deref();
            self.exchange(req).await.map_err(|e| redact(e, token))
        })
    }
}

/// The error with every occurrence of the token replaced (a server may echo what it got).
fn redact(error: VlmError, token: Option<&str>) -> VlmError {
    let Some(token) = token.filter(|t| t.len() >= 4) else { return error };
    let clean = |text: String| text.replace(token, "<redacted>");
    match error {
        VlmError::Http { status, message } => VlmError::Http { status, message: clean(message) },
        VlmError::MalformedReply { detail } => VlmError::MalformedReply { detail: clean(detail) },
        VlmError::Transport(text) => VlmError::Transport(clean(text)),
        other => other,
    }
}

/// The `Retry-After` header as seconds (a non-negative number; HTTP-dates are not read).
fn retry_after_secs(value: Option<&str>) -> Option<f64> {
    let secs: f64 = value?.trim().parse().ok()?;
    (secs.is_finite() && secs >= 0.0).then_some(secs)
}

/// Whether a `Content-Type` is an SSE stream.
fn is_event_stream(content_type: Option<&str>) -> bool {
    content_type.is_some_and(|t| t.trim().to_ascii_lowercase().starts_with("text/event-stream"))
}

/// An error and its sources, as one line.
#[cfg(not(target_arch = "wasm32"))]
fn chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(e) = source {
        text.push_str(": ");
        text.push_str(&e.to_string());
        source = e.source();
    }
    text
}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::time::{Duration, Instant};

    use reqwest::header::{AUTHORIZATION, CONTENT_TYPE, RETRY_AFTER};

    use super::*;

    impl HttpClient {
        /// One exchange with reqwest.
        pub(super) async fn exchange(&self, req: &ChatRequest) -> Result<ChatResponse, VlmError> {
            let started = Instant::now();
            let stream = self.config.stream;
            let timeout = Duration::from_secs_f64(self.config.timeout_secs);
            let body = openai::encode_request(req, stream).to_string();
            let mut builder =
                self.http.post(&self.endpoint).header(CONTENT_TYPE, "application/json").body(body);
            if let Some(token) = &self.config.api_key_or_token {
                builder = builder.header(AUTHORIZATION, format!("Bearer {token}"));
            }
            if !stream {
                builder = builder.timeout(timeout);
            }
            let response = match tokio::time::timeout(timeout, builder.send()).await {
                Err(_) => return Err(VlmError::Timeout),
                Ok(result) => result.map_err(|e| self.transport_error(e))?,
            };
            let status = response.status().as_u16();
            let header = |name| response.headers().get(name).and_then(|v| v.to_str().ok());
            let retry_after = retry_after_secs(header(RETRY_AFTER));
            let event_stream = is_event_stream(header(CONTENT_TYPE));
            if !(200..300).contains(&status) {
                let body = match tokio::time::timeout(timeout, response.bytes()).await {
                    Ok(Ok(body)) => body.to_vec(),
                    _ => Vec::new(),
                };
                return Err(openai::decode_error(status, &body, retry_after));
            }
            let reply = if stream && event_stream {
                read_stream(response, timeout).await?
            } else {
                let body = match tokio::time::timeout(timeout, response.bytes()).await {
                    Err(_) => return Err(VlmError::Timeout),
                    Ok(result) => result.map_err(|e| self.transport_error(e))?,
                };
                openai::decode_response(&body)?
            };
            let latency_ms = started.elapsed().as_secs_f64() * 1000.0;
            Ok(self.label(ChatResponse { latency_ms, ..reply }))
        }

        fn transport_error(&self, error: reqwest::Error) -> VlmError {
            if error.is_timeout() {
                return VlmError::Timeout;
            }
            let connect = error.is_connect();
            let text = chain(&error.without_url());
            if connect {
                VlmError::Transport(format!("cannot connect to {}: {text}", self.endpoint))
            } else {
                VlmError::Transport(text)
            }
        }
    }

    /// Reads an SSE body chunk by chunk, each within `idle_timeout`.
    async fn read_stream(
        mut response: reqwest::Response,
        idle_timeout: Duration,
    ) -> Result<ChatResponse, VlmError> {
        let mut acc = StreamAccumulator::new();
        loop {
            match tokio::time::timeout(idle_timeout, response.chunk()).await {
                Err(_) => return Err(VlmError::Timeout),
                Ok(Err(e)) if e.is_timeout() => return Err(VlmError::Timeout),
                // The connection broke inside the body: what came is a truncated stream.
                Ok(Err(_)) => return Err(VlmError::TruncatedStream),
                Ok(Ok(None)) => break,
                Ok(Ok(Some(bytes))) => {
                    acc.feed(&bytes)?;
                    if acc.is_done() {
                        break;
                    }
                }
            }
        }
        acc.finish()
    }
}

#[cfg(target_arch = "wasm32")]
mod wasm {
    use gloo_net::http::Request;

    use super::*;

    impl HttpClient {
        /// One exchange with fetch; the timeout aborts it through an `AbortSignal`.
        pub(super) async fn exchange(&self, req: &ChatRequest) -> Result<ChatResponse, VlmError> {
            let started_ms = js_sys::Date::now();
            let stream = self.config.stream;
            let body = openai::encode_request(req, stream);
            let signal = web_sys::AbortSignal::timeout_with_f64(self.config.timeout_secs * 1000.0);
            let mut builder = Request::post(&self.endpoint).abort_signal(Some(&signal));
            if let Some(token) = &self.config.api_key_or_token {
                builder = builder.header("Authorization", &format!("Bearer {token}"));
            }
            let request = builder.json(&body).map_err(fetch_error)?;
            let response = request.send().await.map_err(fetch_error)?;
            let status = response.status();
            let headers = response.headers();
            let retry_after = retry_after_secs(headers.get("retry-after").as_deref());
            let event_stream = is_event_stream(headers.get("content-type").as_deref());
            let bytes = response.binary().await;
            if !(200..300).contains(&status) {
                return Err(openai::decode_error(status, &bytes.unwrap_or_default(), retry_after));
            }
            let bytes = match bytes {
                Ok(bytes) => bytes,
                Err(e) if stream && !is_timeout(&e) => return Err(VlmError::TruncatedStream),
                Err(e) => return Err(fetch_error(e)),
            };
            let reply = if stream && event_stream {
                let mut acc = StreamAccumulator::new();
                acc.feed(&bytes)?;
                acc.finish()?
            } else {
                openai::decode_response(&bytes)?
            };
            let latency_ms = js_sys::Date::now() - started_ms;
            Ok(self.label(ChatResponse { latency_ms, ..reply }))
        }
    }

    fn is_timeout(error: &gloo_net::Error) -> bool {
        matches!(error, gloo_net::Error::JsError(e) if e.name == "TimeoutError" || e.name == "AbortError")
    }

    fn fetch_error(error: gloo_net::Error) -> VlmError {
        if is_timeout(&error) {
            return VlmError::Timeout;
        }
        match error {
            gloo_net::Error::JsError(e) => {
                VlmError::Transport(format!("{}: {}", e.name, e.message))
            }
            other => VlmError::Transport(other.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn echoed_tokens_are_redacted_from_errors() {
        let echoed = VlmError::Http { status: 401, message: "bad key sk-secret-1".into() };
        assert_eq!(
            redact(echoed, Some("sk-secret-1")),
            VlmError::Http { status: 401, message: "bad key <redacted>".into() }
        );
    }

    #[test]
    fn retry_after_is_read_as_seconds() {
        assert_eq!(retry_after_secs(Some(" 7 ")), Some(7.0));
        assert_eq!(retry_after_secs(Some("0.5")), Some(0.5));
        assert_eq!(retry_after_secs(Some("Wed, 21 Oct 2015 07:28:00 GMT")), None);
        assert_eq!(retry_after_secs(Some("-1")), None);
        assert_eq!(retry_after_secs(None), None);
    }

    #[test]
    fn configuration_is_checked_and_the_token_is_never_shown() {
        let client = HttpClient::new(HttpConfig {
            base_url: "http://127.0.0.1:9/v1/".into(),
            api_key_or_token: Some("sk-secret".into()),
            ..HttpConfig::default()
        })
        .unwrap();
        assert_eq!(client.endpoint(), "http://127.0.0.1:9/v1/chat/completions");
        assert!(!format!("{client:?}").contains("sk-secret"));
        let bad_url = HttpConfig { base_url: "127.0.0.1:8080".into(), ..HttpConfig::default() };
        assert!(HttpClient::new(bad_url).is_err());
        let bad_timeout = HttpConfig { timeout_secs: 0.0, ..HttpConfig::default() };
        assert!(HttpClient::new(bad_timeout).is_err());
    }
}
