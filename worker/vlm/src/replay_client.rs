//! A client that serves a recorded transcript again, in order, checking each request.

use std::sync::{Mutex, PoisonError};

use serde_json::Value;

use crate::vlm_client::BoxFuture;
use crate::{ChatRequest, ChatResponse, Transcript, VlmClient, VlmError};

/// Serves the exchanges of a transcript in order: the n-th call gets the n-th recorded
/// result (response or error), exactly, provided its request equals the recorded one.
/// A different request, or a call past the end, is [`VlmError::Replay`] saying where the
/// requests first differ; the position does not advance then.
#[derive(Debug)]
pub struct ReplayClient {
    transcript: Transcript,
    next_idx: Mutex<usize>,
}

impl ReplayClient {
    /// A client replaying `transcript` from its first exchange.
    pub fn new(transcript: Transcript) -> ReplayClient {
        ReplayClient { transcript, next_idx: Mutex::new(0) }
    }

    /// How many recorded exchanges have not been served yet.
    pub fn remaining(&self) -> usize {
        let next = *self.next_idx.lock().unwrap_or_else(PoisonError::into_inner);
        self.transcript.exchanges.len().saturating_sub(next)
    }

    fn serve(&self, req: &ChatRequest) -> Result<ChatResponse, VlmError> {
        let mut next = self.next_idx.lock().unwrap_or_else(PoisonError::into_inner);
        let exchange_idx = *next;
        let Some(exchange) = self.transcript.exchanges.get(exchange_idx) else {
            return Err(VlmError::Replay {
                exchange_idx,
                detail: format!(
                    "the transcript has only {} exchanges",
                    self.transcript.exchanges.len()
                ),
            });
        };
        if exchange.request != *req {
            let detail = request_difference(&exchange.request, req);
            return Err(VlmError::Replay { exchange_idx, detail });
        }
        *next += 1;
        exchange.result.clone()
    }
}

impl VlmClient for ReplayClient {
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>> {
        let result = self.serve(req);
        Box::pin(async move { result })
    }
}

/// Where two requests first differ, as `at PATH: recorded X, got Y`.
fn request_difference(recorded: &ChatRequest, got: &ChatRequest) -> String {
    let recorded = serde_json::to_value(recorded).unwrap_or(Value::Null);
    let got = serde_json::to_value(got).unwrap_or(Value::Null);
    match first_difference(&recorded, &got, "$") {
        Some(detail) => format!("the request differs from the recorded one at {detail}"),
        None => "the request differs from the recorded one".to_owned(),
    }
}

/// The first path at which two JSON values differ, with both values (shortened).
fn first_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|key| {
                let sub = format!("{path}.{key}");
                match (x.get(key), y.get(key)) {
                    (Some(u), Some(v)) => first_difference(u, v, &sub),
                    (u, v) => Some(describe(&sub, u, v)),
                }
            })
        }
        (Value::Array(x), Value::Array(y)) => {
            let common = x
                .iter()
                .zip(y)
                .enumerate()
                .find_map(|(idx, (u, v))| first_difference(u, v, &format!("{path}[{idx}]")));
            common.or_else(|| {
                (x.len() != y.len())
                    .then(|| format!("{path}: recorded {} items, got {}", x.len(), y.len()))
            })
        }
        _ if a == b => None,
        _ => Some(describe(path, Some(a), Some(b))),
    }
}

fn describe(path: &str, recorded: Option<&Value>, got: Option<&Value>) -> String {
    let show = |v: Option<&Value>| match v {
        None => "nothing".to_owned(),
        Some(v) => {
            let text = v.to_string();
            if text.chars().count() > 80 {
                format!("{}…", text.chars().take(80).collect::<String>())
            } else {
                text
            }
        }
    };
    format!("{path}: recorded {}, got {}", show(recorded), show(got))
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::first_difference;

    #[test]
    fn the_first_difference_is_named_by_its_path() {
        let check = |a, b, expected: Option<&str>| {
            assert_eq!(first_difference(&a, &b, "$").as_deref(), expected);
        };
        check(json!({ "a": [1, 2] }), json!({ "a": [1, 2] }), None);
        check(json!({ "a": [1, 2] }), json!({ "a": [1, 3] }), Some("$.a[1]: recorded 2, got 3"));
        check(json!({ "a": [1] }), json!({ "a": [1, 2] }), Some("$.a: recorded 1 items, got 2"));
        check(json!({ "a": 1 }), json!({ "b": 1 }), Some("$.a: recorded 1, got nothing"));
    }
}
