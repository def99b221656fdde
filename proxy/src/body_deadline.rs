//! A deadline on reading a request's body: a client that has not sent its whole body within
//! `limits.body_read_timeout` of its headers gets 408 (`body_timeout`), and its connection is
//! closed, so a body sent at a byte a second cannot hold a connection (the headers have
//! their own limit, in [`crate::serve`]). The deadline ends with the body: a handler's own
//! work after reading it (an upstream call, a database write) is not bounded by it.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use axum::body::Body;
use axum::extract::{Request, State};
use axum::http::{HeaderValue, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use futures_util::StreamExt;

use crate::app_state::AppState;
use crate::proxy_error::ProxyError;

/// The body did not arrive in time (what the handler's body read fails with).
#[derive(Debug, thiserror::Error)]
#[error("the request body did not arrive within {0:?}")]
struct TimedOut(Duration);

/// Middleware: the request's body, read within the deadline; past it, 408 and the
/// connection closed.
pub async fn body_deadline(
    State(state): State<AppState>,
    request: Request,
    next: Next,
) -> Response {
    let timeout = state.config().limits.body_read_timeout;
    let expired = Arc::new(AtomicBool::new(false));
    let flag = expired.clone();
    let deadline = tokio::time::Instant::now() + timeout;
    let (parts, body) = request.into_parts();
    let timed = futures_util::stream::unfold(Some(body.into_data_stream()), move |data| {
        let flag = flag.clone();
        async move {
            let mut data = data?;
            match tokio::time::timeout_at(deadline, data.next()).await {
                Ok(Some(chunk)) => Some((chunk, Some(data))),
                Ok(None) => None,
                Err(_) => {
                    flag.store(true, Ordering::SeqCst);
                    Some((Err(axum::Error::new(TimedOut(timeout))), None))
                }
            }
        }
    });
    let response = next.run(Request::from_parts(parts, Body::from_stream(timed))).await;
    if !expired.load(Ordering::SeqCst) {
        return response;
    }
    tracing::warn!(?timeout, "a request body did not arrive in time");
    let mut response = ProxyError::BodyTimeout { secs: timeout.as_secs_f64() }.into_response();
    response.headers_mut().insert(header::CONNECTION, HeaderValue::from_static("close"));
    response
}
