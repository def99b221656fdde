//! Test data: a client that serves a fixed list of replies and keeps the requests it got.

use std::collections::VecDeque;
use std::sync::{Mutex, PoisonError};

use crate::vlm_client::BoxFuture;
use crate::{
    ChatRequest, ChatResponse, Message, Role, StopReason, Usage, VlmClient, VlmError, openai,
};

/// The provider every scripted reply names.
pub const SCRIPTED_PROVIDER: &str = "scripted (test data)";

/// A client for tests that answers with fixture replies, in order, whatever is asked: it
/// talks to no model. Each served response names [`SCRIPTED_PROVIDER`]; the requests
/// received are kept for assertions. Past the last reply it answers [`VlmError::Replay`].
#[derive(Debug)]
pub struct ScriptedClient {
    replies: Mutex<VecDeque<Result<ChatResponse, VlmError>>>,
    requests: Mutex<Vec<ChatRequest>>,
}

impl ScriptedClient {
    /// A client serving `replies` in order.
    pub fn new(replies: Vec<Result<ChatResponse, VlmError>>) -> ScriptedClient {
        ScriptedClient { replies: Mutex::new(replies.into()), requests: Mutex::new(Vec::new()) }
    }

    /// A client serving fixture reply bodies in OpenAI's format (as read from files by the
    /// caller), decoded now.
    pub fn from_openai_bodies<B: AsRef<[u8]>>(bodies: &[B]) -> Result<ScriptedClient, VlmError> {
        let replies = bodies
            .iter()
            .map(|body| openai::decode_response(body.as_ref()).map(Ok))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ScriptedClient::new(replies))
    }

    /// A fixture response: an assistant message, its stop reason, and fixed small usage.
    pub fn response(message: Message, stop_reason: StopReason) -> ChatResponse {
        ChatResponse {
            message: Message { role: Role::Assistant, ..message },
            stop_reason,
            usage: Usage { input_tokens: 10, output_tokens: 5 },
            provider: SCRIPTED_PROVIDER.to_owned(),
            model: "scripted".to_owned(),
            latency_ms: 0.0,
        }
    }

    /// A fixture text response.
    pub fn text_response(text: &str) -> ChatResponse {
        ScriptedClient::response(Message::assistant_text(text), StopReason::EndTurn)
    }

    /// The requests received so far.
    pub fn requests(&self) -> Vec<ChatRequest> {
        self.requests.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// How many replies are left.
    pub fn remaining(&self) -> usize {
        self.replies.lock().unwrap_or_else(PoisonError::into_inner).len()
    }

    fn serve(&self, req: &ChatRequest) -> Result<ChatResponse, VlmError> {
        let mut requests = self.requests.lock().unwrap_or_else(PoisonError::into_inner);
        requests.push(req.clone());
        let exchange_idx = requests.len() - 1;
        let reply = self.replies.lock().unwrap_or_else(PoisonError::into_inner).pop_front();
        match reply {
            Some(Ok(response)) => {
                Ok(ChatResponse { provider: SCRIPTED_PROVIDER.to_owned(), ..response })
            }
            Some(Err(error)) => Err(error),
            None => Err(VlmError::Replay {
                exchange_idx,
                detail: "the scripted client has no reply left".to_owned(),
            }),
        }
    }
}

impl VlmClient for ScriptedClient {
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>> {
        let result = self.serve(req);
        Box::pin(async move { result })
    }
}
