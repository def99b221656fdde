//! Errors of a VLM exchange, as values (serialisable, so transcripts keep them).

use serde::{Deserialize, Serialize};

/// Why an exchange with a model failed. Messages never hold keys or tokens.
#[derive(Clone, Debug, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VlmError {
    /// No (complete) reply arrived in time.
    #[error("the model did not reply in time")]
    Timeout,
    /// The server answered with an error status.
    #[error("HTTP {status}: {message}")]
    Http {
        /// The HTTP status.
        status: u16,
        /// The provider's error message.
        message: String,
    },
    /// The server asked us to slow down (HTTP 429).
    #[error("rate limited{}", retry_after_text(.retry_after_secs))]
    RateLimited {
        /// How long to wait before retrying, when the server said.
        retry_after_secs: Option<f64>,
    },
    /// The reply is not what the wire format allows.
    #[error("malformed reply: {detail}")]
    MalformedReply {
        /// What was wrong.
        detail: String,
    },
    /// The reply stream ended before the model finished.
    #[error("the reply stream ended before the model finished")]
    TruncatedStream,
    /// The exchange was cancelled.
    #[error("cancelled")]
    Cancelled,
    /// The request could not be sent or the reply not received (connection, TLS, I/O).
    #[error("transport error: {0}")]
    Transport(String),
    /// A replay or scripted client could not serve the request (no exchange left, or the
    /// request differs from the recorded one).
    #[error("replay: exchange {exchange_idx}: {detail}")]
    Replay {
        /// The index of the exchange that was asked for.
        exchange_idx: usize,
        /// What differs or is missing.
        detail: String,
    },
}

fn retry_after_text(retry_after_secs: &Option<f64>) -> String {
    match retry_after_secs {
        Some(secs) => format!(", retry after {secs} s"),
        None => String::new(),
    }
}
