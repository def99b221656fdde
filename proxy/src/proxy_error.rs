//! `ProxyError`: every way a request can fail, and the OpenAI-shaped error the client sees.

use axum::Json;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde_json::{Value, json};

/// A failed request. The client sees a status and `{"error": {"message", "type", "code"}}`
/// (OpenAI's error shape); messages never hold keys, upstream headers or internals. (The
/// shared runs' routes have their own, [`crate::share_error::ShareError`], in the same shape.)
#[derive(Debug, thiserror::Error)]
pub enum ProxyError {
    /// The request body is not a valid chat request.
    #[error("invalid request: {0}")]
    BadRequest(String),
    /// `model` does not name an offered endpoint and model.
    #[error("model `{model}` is not offered by this proxy; offered: {}", offered_list(.offered))]
    UnknownModel {
        /// The requested model (shortened).
        model: String,
        /// What is offered (`name/model`, `name/*` for any model of an endpoint).
        offered: Vec<String>,
    },
    /// The body is not declared as JSON.
    #[error("the request body must be JSON (content-type: application/json)")]
    UnsupportedMediaType,
    /// The body is larger than the limit.
    #[error("the request body is larger than {limit_bytes} bytes")]
    BodyTooLarge {
        /// The limit.
        limit_bytes: usize,
    },
    /// The client did not send its whole body in time.
    #[error("the request body did not arrive within {secs} s")]
    BodyTimeout {
        /// The limit, in seconds.
        secs: f64,
    },
    /// The bearer token is missing or wrong.
    #[error("a valid bearer token is required (Authorization: Bearer <PDDL_ART_PROXY_TOKEN>)")]
    Unauthorized,
    /// The request came from a web origin that is not allowed.
    #[error("requests from this origin are not allowed")]
    ForbiddenOrigin,
    /// This client sent too many requests.
    #[error("too many requests from this client; retry after {retry_after_secs} s")]
    RateLimited {
        /// When the client's bucket has a token again.
        retry_after_secs: u64,
    },
    /// The proxy's concurrency cap is reached.
    #[error("the proxy is at its concurrency limit; retry shortly")]
    Busy,
    /// The upstream answered with an error status.
    #[error("{endpoint} returned HTTP {status}{}", provider_message(.message.as_deref()))]
    UpstreamStatus {
        /// The endpoint name.
        endpoint: String,
        /// The upstream status.
        status: u16,
        /// The provider's own error message (its `error.message`), redacted and shortened.
        message: Option<String>,
        /// The wait the upstream asked for, on 429 and 503.
        retry_after_secs: Option<u64>,
    },
    /// The upstream did not answer in time; not retried, since it may have been billed.
    #[error("{endpoint} did not answer in time (not retried: the call may have been billed)")]
    UpstreamTimeout {
        /// The endpoint name.
        endpoint: String,
    },
    /// No connection to the upstream could be made.
    #[error("{endpoint} could not be reached")]
    UpstreamUnreachable {
        /// The endpoint name.
        endpoint: String,
    },
    /// The upstream stream broke off, stalled, sent garbage or reported an error after it
    /// began (sent as the last event of the client's stream).
    #[error("{endpoint}'s stream broke off: {detail}")]
    UpstreamStream {
        /// The endpoint name.
        endpoint: String,
        /// What kind of failure it was (it chooses the error code).
        failure: StreamFailure,
        /// What happened, in our words (or the provider's error message).
        detail: String,
    },
    /// The upstream's reply could not be understood.
    #[error("{endpoint} sent a malformed reply: {detail}")]
    UpstreamMalformed {
        /// The endpoint name.
        endpoint: String,
        /// What was wrong, in our words.
        detail: String,
    },
}

/// How an upstream stream failed after it began; each has its own error code, so that a
/// client can tell a truncated reply (`upstream_stream_truncated`) from a stall
/// (`upstream_timeout`), garbage (`upstream_malformed`) or the provider's own error event
/// (`upstream_stream_error`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StreamFailure {
    /// The stream ended, or its connection broke, before the reply was complete.
    Truncated,
    /// No data arrived for longer than the idle timeout.
    Stalled,
    /// An event could not be understood (not JSON, not UTF-8, too long, out of order).
    Malformed,
    /// The provider reported an error inside the stream.
    Reported,
}

fn offered_list(offered: &[String]) -> String {
    if offered.is_empty() {
        "nothing (no provider key is set)".to_owned()
    } else {
        offered.join(", ")
    }
}

fn provider_message(message: Option<&str>) -> String {
    message.map(|m| format!(": {m}")).unwrap_or_default()
}

impl ProxyError {
    /// The status the client gets.
    pub fn status(&self) -> StatusCode {
        match self {
            Self::BadRequest(_) | Self::UnknownModel { .. } => StatusCode::BAD_REQUEST,
            Self::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            Self::BodyTooLarge { .. } => StatusCode::PAYLOAD_TOO_LARGE,
            Self::BodyTimeout { .. } => StatusCode::REQUEST_TIMEOUT,
            Self::Unauthorized => StatusCode::UNAUTHORIZED,
            Self::ForbiddenOrigin => StatusCode::FORBIDDEN,
            Self::RateLimited { .. } => StatusCode::TOO_MANY_REQUESTS,
            Self::Busy => StatusCode::SERVICE_UNAVAILABLE,
            Self::UpstreamStatus { status, .. } => match *status {
                // The upstream judged the request itself: pass the verdict on.
                400 | 404 | 409 | 413 | 422 => {
                    StatusCode::from_u16(*status).unwrap_or(StatusCode::BAD_GATEWAY)
                }
                429 => StatusCode::TOO_MANY_REQUESTS,
                503 | 529 => StatusCode::SERVICE_UNAVAILABLE,
                504 => StatusCode::GATEWAY_TIMEOUT,
                // 401/403 are the proxy's credentials, not the client's: a gateway problem.
                _ => StatusCode::BAD_GATEWAY,
            },
            Self::UpstreamTimeout { .. }
            | Self::UpstreamStream { failure: StreamFailure::Stalled, .. } => {
                StatusCode::GATEWAY_TIMEOUT
            }
            Self::UpstreamUnreachable { .. }
            | Self::UpstreamMalformed { .. }
            | Self::UpstreamStream { .. } => StatusCode::BAD_GATEWAY,
        }
    }

    /// The machine-readable error code.
    pub fn code(&self) -> &'static str {
        match self {
            Self::BadRequest(_) => "invalid_request",
            Self::UnknownModel { .. } => "model_not_offered",
            Self::UnsupportedMediaType => "unsupported_media_type",
            Self::BodyTooLarge { .. } => "body_too_large",
            Self::BodyTimeout { .. } => "body_timeout",
            Self::Unauthorized => "unauthorized",
            Self::ForbiddenOrigin => "forbidden_origin",
            Self::RateLimited { .. } => "rate_limited",
            Self::Busy => "busy",
            Self::UpstreamStatus { status: 401 | 403, .. } => "upstream_auth_failed",
            Self::UpstreamStatus { status: 429, .. } => "upstream_rate_limited",
            Self::UpstreamStatus { .. } => "upstream_error",
            Self::UpstreamTimeout { .. } => "upstream_timeout",
            Self::UpstreamUnreachable { .. } => "upstream_unreachable",
            Self::UpstreamMalformed { .. } => "upstream_malformed",
            Self::UpstreamStream { failure, .. } => match failure {
                StreamFailure::Truncated => "upstream_stream_truncated",
                StreamFailure::Stalled => "upstream_timeout",
                StreamFailure::Malformed => "upstream_malformed",
                StreamFailure::Reported => "upstream_stream_error",
            },
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Self::BadRequest(_)
            | Self::UnknownModel { .. }
            | Self::UnsupportedMediaType
            | Self::BodyTooLarge { .. }
            | Self::BodyTimeout { .. } => "invalid_request_error",
            Self::Unauthorized | Self::ForbiddenOrigin => "authentication_error",
            Self::RateLimited { .. } | Self::UpstreamStatus { status: 429, .. } => {
                "rate_limit_error"
            }
            Self::Busy => "overloaded_error",
            Self::UpstreamStatus { .. }
            | Self::UpstreamTimeout { .. }
            | Self::UpstreamUnreachable { .. }
            | Self::UpstreamMalformed { .. }
            | Self::UpstreamStream { .. } => "upstream_error",
        }
    }

    /// Seconds the client should wait before retrying, when that is known.
    pub fn retry_after_secs(&self) -> Option<u64> {
        match self {
            Self::RateLimited { retry_after_secs } => Some(*retry_after_secs),
            Self::Busy => Some(1),
            Self::UpstreamStatus { retry_after_secs, .. } => *retry_after_secs,
            _ => None,
        }
    }

    /// The error object, `{"error": {...}}`, also sent as the last event of a broken stream.
    pub fn body_json(&self) -> Value {
        error_json(&self.to_string(), self.kind(), self.code())
    }
}

/// The error object every JSON error of the proxy has: `{"error": {"message", "type",
/// "code"}}` (OpenAI's shape).
pub fn error_json(message: &str, kind: &str, code: &str) -> Value {
    json!({ "error": { "message": message, "type": kind, "code": code } })
}

impl IntoResponse for ProxyError {
    fn into_response(self) -> Response {
        let mut response = (self.status(), Json(self.body_json())).into_response();
        let headers = response.headers_mut();
        if let Some(secs) = self.retry_after_secs() {
            headers.insert(header::RETRY_AFTER, HeaderValue::from(secs));
        }
        if matches!(self, Self::Unauthorized) {
            headers.insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        response
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upstream_statuses_map_to_gateway_statuses() {
        let upstream = |status| ProxyError::UpstreamStatus {
            endpoint: "anthropic".into(),
            status,
            message: Some("overloaded".into()),
            retry_after_secs: None,
        };
        assert_eq!(upstream(400).status(), StatusCode::BAD_REQUEST);
        assert_eq!(upstream(401).status(), StatusCode::BAD_GATEWAY);
        assert_eq!(upstream(401).code(), "upstream_auth_failed");
        assert_eq!(upstream(429).status(), StatusCode::TOO_MANY_REQUESTS);
        assert_eq!(upstream(500).status(), StatusCode::BAD_GATEWAY);
        assert_eq!(upstream(529).status(), StatusCode::SERVICE_UNAVAILABLE);
        assert_eq!(upstream(529).to_string(), "anthropic returned HTTP 529: overloaded");
    }

    #[test]
    fn unknown_model_lists_offers() {
        let err = ProxyError::UnknownModel {
            model: "evil/x".into(),
            offered: vec!["openai/*".into(), "ollama/llava".into()],
        };
        assert_eq!(
            err.body_json()["error"]["message"],
            "model `evil/x` is not offered by this proxy; offered: openai/*, ollama/llava"
        );
    }
}
