//! `ShareError`: every way sharing a run or opening a shared run can fail, as the JSON error
//! the API answers (`/api/runs`) or the plain-text page `/r/<id>` answers.

use axum::Json;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde_json::Value;

use crate::app_files::NO_CACHE;
use crate::proxy_error::error_json;
use crate::run_id::RUN_ID_LEN;
use crate::share_document::DocumentError;

/// A refused share or lookup. Messages hold nothing taken from the request (no secret can
/// be echoed) and nothing of the database's internals.
#[derive(Debug, thiserror::Error)]
pub enum ShareError {
    /// The proxy was started with `--no-share`.
    #[error("sharing is disabled on this proxy")]
    Disabled,
    /// The body is not declared as JSON.
    #[error("a shared run must be sent as JSON (content-type: application/json)")]
    UnsupportedMediaType,
    /// The body is larger than the share limit.
    #[error(
        "the shared run is larger than this proxy's limit of {}; it was not stored",
        size_text(*.limit_bytes)
    )]
    TooLarge {
        /// The limit.
        limit_bytes: usize,
    },
    /// The body could not be read (the connection broke).
    #[error("the shared run could not be read")]
    Unreadable,
    /// This client shared too many runs lately.
    #[error(
        "too many runs shared from this address (at most {per_hour} an hour, {burst} at once); retry after {retry_after_secs} s"
    )]
    RateLimited {
        /// When the client's bucket has a token again.
        retry_after_secs: u64,
        /// The bucket's refill, shares an hour.
        per_hour: f64,
        /// The bucket's size.
        burst: u32,
    },
    /// The share document was refused.
    #[error(transparent)]
    Document(#[from] DocumentError),
    /// The id in the path is not a run id.
    #[error("`/r/` and `/api/runs/` take a run id: {RUN_ID_LEN} hex digits")]
    BadId,
    /// No run is stored under the id.
    #[error("no run is shared under this id on this proxy")]
    UnknownRun,
    /// The stored run holds a secret this proxy was configured with after it was stored.
    #[error("this run holds a secret of this proxy, so it is not served")]
    Withheld,
    /// `/r/<id>` was asked of a proxy without `--app-dir`.
    #[error(
        "this proxy serves no app (it was started without --app-dir), so it cannot show the run; its record is at /api/runs/<id>"
    )]
    NoApp,
    /// The database failed (the details are logged, not sent).
    #[error("the shared runs database failed; try again later")]
    Storage,
    /// The task checking the run failed.
    #[error("the proxy failed while checking the run; try again later")]
    Internal,
}

/// A byte count for messages: `32 MiB (33554432 bytes)`, `4 KiB (4096 bytes)`, `100 bytes`.
pub fn size_text(bytes: usize) -> String {
    const KIB: usize = 1024;
    const MIB: usize = 1024 * 1024;
    if bytes >= MIB && bytes.is_multiple_of(MIB) {
        format!("{} MiB ({bytes} bytes)", bytes / MIB)
    } else if bytes >= KIB && bytes.is_multiple_of(KIB) {
        format!("{} KiB ({bytes} bytes)", bytes / KIB)
    } else {
        format!("{bytes} bytes")
    }
}

impl ShareError {
    /// The status the client gets.
    pub fn status(&self) -> StatusCode {
        match self {
            Self::Disabled | Self::UnknownRun | Self::NoApp => StatusCode::NOT_FOUND,
            Self::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            Self::TooLarge { .. } => StatusCode::PAYLOAD_TOO_LARGE,
            Self::Unreadable | Self::BadId => StatusCode::BAD_REQUEST,
            Self::RateLimited { .. } => StatusCode::TOO_MANY_REQUESTS,
            Self::Document(DocumentError::NotJson { .. } | DocumentError::NotAnObject(_)) => {
                StatusCode::BAD_REQUEST
            }
            Self::Document(_) => StatusCode::UNPROCESSABLE_ENTITY,
            Self::Withheld => StatusCode::FORBIDDEN,
            Self::Storage | Self::Internal => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The machine-readable error code.
    pub fn code(&self) -> &'static str {
        match self {
            Self::Disabled => "sharing_disabled",
            Self::UnsupportedMediaType => "unsupported_media_type",
            Self::TooLarge { .. } => "body_too_large",
            Self::Unreadable => "invalid_request",
            Self::RateLimited { .. } => "rate_limited",
            Self::Document(DocumentError::NotJson { .. }) => "invalid_json",
            Self::Document(DocumentError::NotAnObject(_)) => "invalid_request",
            Self::Document(DocumentError::BadSchemaVersion(_)) => "invalid_schema_version",
            Self::Document(DocumentError::UnsupportedSchemaVersion(_)) => {
                "unsupported_schema_version"
            }
            Self::Document(DocumentError::NotARunRecord(_)) => "not_a_run_record",
            Self::Document(DocumentError::HoldsSecret) => "holds_secret",
            Self::BadId => "invalid_run_id",
            Self::UnknownRun | Self::NoApp => "not_found",
            Self::Withheld => "withheld",
            Self::Storage => "storage_error",
            Self::Internal => "internal_error",
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Self::RateLimited { .. } => "rate_limit_error",
            Self::Disabled | Self::UnknownRun | Self::NoApp => "not_found_error",
            Self::Storage | Self::Internal => "server_error",
            _ => "invalid_request_error",
        }
    }

    /// The error object, `{"error": {"message", "type", "code"}}`.
    pub fn body_json(&self) -> Value {
        error_json(&self.to_string(), self.kind(), self.code())
    }

    /// The same error as a plain-text page (for `/r/<id>`, which a browser opens).
    pub fn into_page(self) -> Response {
        let mut response = (self.status(), format!("{self}\n")).into_response();
        let headers = response.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("text/plain; charset=utf-8"));
        headers.insert(header::CACHE_CONTROL, HeaderValue::from_static(NO_CACHE));
        headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
        response
    }
}

impl IntoResponse for ShareError {
    fn into_response(self) -> Response {
        let mut response = (self.status(), Json(self.body_json())).into_response();
        if let Self::RateLimited { retry_after_secs, .. } = self {
            response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(retry_after_secs));
        }
        response
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_well() {
        assert_eq!(size_text(32 * 1024 * 1024), "32 MiB (33554432 bytes)");
        assert_eq!(size_text(4096), "4 KiB (4096 bytes)");
        assert_eq!(size_text(1000), "1000 bytes");
        assert_eq!(size_text(0), "0 bytes");
    }

    #[test]
    fn statuses_and_messages() {
        let too_large = ShareError::TooLarge { limit_bytes: 32 * 1024 * 1024 };
        assert_eq!(too_large.status(), StatusCode::PAYLOAD_TOO_LARGE);
        assert_eq!(
            too_large.to_string(),
            "the shared run is larger than this proxy's limit of 32 MiB (33554432 bytes); it was not stored"
        );
        let limited = ShareError::RateLimited { retry_after_secs: 120, per_hour: 30.0, burst: 10 };
        assert_eq!(
            limited.to_string(),
            "too many runs shared from this address (at most 30 an hour, 10 at once); retry after 120 s"
        );
        let secret = ShareError::from(DocumentError::HoldsSecret);
        assert_eq!(secret.status(), StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(
            secret.body_json(),
            serde_json::json!({"error": {
                "message": "the run holds a secret of this proxy; it was not stored",
                "type": "invalid_request_error",
                "code": "holds_secret"
            }})
        );
        let not_json =
            ShareError::from(DocumentError::NotJson { detail: "x".into(), line: 1, column: 2 });
        assert_eq!(not_json.status(), StatusCode::BAD_REQUEST);
    }
}
