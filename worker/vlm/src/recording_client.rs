//! A client wrapper that records every exchange into a shared transcript.

use crate::vlm_client::BoxFuture;
use crate::{ChatRequest, ChatResponse, Clock, Exchange, TranscriptHandle, VlmClient, VlmError};

/// Forwards to `inner` and records each exchange (request, result, start and end times from
/// `clock`) into `transcript`. An exchange is appended when it ends, so concurrent calls
/// appear in the order they finish; a call whose future is dropped is not recorded.
#[derive(Debug)]
pub struct RecordingClient<C, K> {
    inner: C,
    clock: K,
    transcript: TranscriptHandle,
}

impl<C: VlmClient, K: Clock> RecordingClient<C, K> {
    /// A recorder around `inner`, writing into `transcript`.
    pub fn new(inner: C, clock: K, transcript: TranscriptHandle) -> RecordingClient<C, K> {
        RecordingClient { inner, clock, transcript }
    }

    /// The transcript it writes into.
    pub fn transcript(&self) -> &TranscriptHandle {
        &self.transcript
    }

    /// The wrapped client.
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<C: VlmClient, K: Clock> VlmClient for RecordingClient<C, K> {
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>> {
        Box::pin(async move {
            let started_ms = self.clock.now_ms();
            let result = self.inner.chat(req).await;
            let finished_ms = self.clock.now_ms();
            self.transcript.push(Exchange {
                request: req.clone(),
                result: result.clone(),
                started_ms,
                finished_ms,
            });
            result
        })
    }
}
