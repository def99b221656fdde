//! The record of every exchange with a model: request, response or error, and timing.

use std::sync::{Arc, Mutex, PoisonError};

use serde::{Deserialize, Serialize};

use crate::{ChatRequest, ChatResponse, VlmError};

/// One exchange: what was asked, what came back, and when (in the injected clock's ms).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exchange {
    /// The request sent.
    pub request: ChatRequest,
    /// The reply, or why there was none.
    pub result: Result<ChatResponse, VlmError>,
    /// When it was sent.
    pub started_ms: f64,
    /// When it ended.
    pub finished_ms: f64,
}

/// Every exchange of a run, in order (serialisable: JSON round-trips exactly).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transcript {
    /// The exchanges, in the order they started.
    pub exchanges: Vec<Exchange>,
}

impl Transcript {
    /// An empty transcript.
    pub fn new() -> Transcript {
        Transcript::default()
    }

    /// The transcript as pretty JSON.
    pub fn to_json(&self) -> String {
        // Serialising these types cannot fail: all map keys are strings.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// A transcript from JSON.
    pub fn from_json(text: &str) -> Result<Transcript, serde_json::Error> {
        serde_json::from_str(text)
    }
}

/// A transcript shared between recorders and readers (cheap to clone).
#[derive(Clone, Debug, Default)]
pub struct TranscriptHandle {
    inner: Arc<Mutex<Transcript>>,
}

impl TranscriptHandle {
    /// A handle on a new, empty transcript.
    pub fn new() -> TranscriptHandle {
        TranscriptHandle::default()
    }

    /// Appends an exchange.
    pub fn push(&self, exchange: Exchange) {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner).exchanges.push(exchange);
    }

    /// A copy of the transcript so far.
    pub fn snapshot(&self) -> Transcript {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// The number of exchanges so far.
    pub fn len(&self) -> usize {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner).exchanges.len()
    }

    /// Whether no exchange was recorded yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
