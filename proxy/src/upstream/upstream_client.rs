//! `UpstreamClient`: sends provider calls with timeouts and billing-safe retries.

use std::time::Duration;

use axum::http::{HeaderMap, StatusCode};
use bytes::{Bytes, BytesMut};

use crate::config::Limits;
use crate::proxy_error::ProxyError;
use crate::redactor::Redactor;
use crate::upstream::retry_policy::{RetryPolicy, retry_after};
use crate::upstream::upstream_request::UpstreamRequest;
use crate::wire;

/// The most of an upstream error body that is read (only its message is kept).
const ERROR_BODY_LIMIT_BYTES: usize = 64 * 1024;

/// A reply whose status and headers arrived.
#[derive(Debug)]
pub struct UpstreamReply {
    /// The response; its body is not read yet.
    pub response: reqwest::Response,
    /// How many times the call was retried before this reply.
    pub retries: u32,
}

/// A call that failed, with the retries it took.
#[derive(Debug)]
pub struct UpstreamFailure {
    /// What the client is told.
    pub error: ProxyError,
    /// How many times the call was retried.
    pub retries: u32,
}

/// The HTTP client for provider calls.
///
/// Redirects are not followed (a redirect could carry a key header to another host), and
/// the retry rules of [`RetryPolicy`] apply: only calls the upstream did not start answering
/// are retried.
#[derive(Clone, Debug)]
pub struct UpstreamClient {
    http: reqwest::Client,
    limits: Limits,
}

impl UpstreamClient {
    /// A client with the connect timeout of `limits`. Each other timeout is its own clock:
    /// the whole-request one bounds a plain call (set per request), the first-byte one a
    /// stream's headers (around `send`), and the idle one the silence between a stream's
    /// pieces (the relay's). None is a client-wide read timeout, which would bound every
    /// wait, headers included, by the shortest of them.
    pub fn new(limits: &Limits) -> Result<UpstreamClient, reqwest::Error> {
        let http = reqwest::Client::builder()
            .connect_timeout(limits.connect_timeout)
            .redirect(reqwest::redirect::Policy::none())
            .pool_idle_timeout(Duration::from_secs(60))
            .user_agent(concat!("pddl-art-proxy/", env!("CARGO_PKG_VERSION")))
            .build()?;
        Ok(UpstreamClient { http, limits: limits.clone() })
    }

    /// Sends `request` to the endpoint named `endpoint`, retrying connection failures and
    /// "nothing produced" statuses (see [`RetryPolicy`]). Any status that is final is
    /// returned as a reply, successful or not.
    pub async fn send(
        &self,
        endpoint: &str,
        request: &UpstreamRequest,
    ) -> Result<UpstreamReply, UpstreamFailure> {
        let policy = &self.limits.retry;
        let mut retries = 0;
        loop {
            let mut builder = self
                .http
                .request(request.method.clone(), &request.url)
                .headers(request.headers.clone());
            if !request.body.is_empty() {
                builder = builder.body(request.body.clone());
            }
            if !request.stream {
                builder = builder.timeout(self.limits.request_timeout);
            }
            let sent = if request.stream {
                match tokio::time::timeout(self.limits.first_byte_timeout, builder.send()).await {
                    Ok(result) => result,
                    Err(_) => {
                        tracing::warn!(
                            endpoint,
                            retries,
                            "upstream sent no response headers in time"
                        );
                        return Err(timeout(endpoint, retries));
                    }
                }
            } else {
                builder.send().await
            };
            match sent {
                Ok(response) => {
                    let status = response.status();
                    if RetryPolicy::is_retryable_status(status)
                        && retries < policy.max_retries
                        && let Some(delay) =
                            policy.delay_for(response.headers(), retries, fastrand::f64())
                    {
                        drop(response);
                        tracing::warn!(
                            endpoint,
                            status = status.as_u16(),
                            retries,
                            delay_ms = delay.as_millis() as u64,
                            "retrying upstream"
                        );
                        tokio::time::sleep(delay).await;
                        retries += 1;
                        continue;
                    }
                    return Ok(UpstreamReply { response, retries });
                }
                // Nothing was sent: safe to retry.
                Err(err) if err.is_connect() => {
                    if retries >= policy.max_retries {
                        tracing::warn!(endpoint, retries, "upstream unreachable");
                        return Err(UpstreamFailure {
                            error: ProxyError::UpstreamUnreachable {
                                endpoint: endpoint.to_owned(),
                            },
                            retries,
                        });
                    }
                    let delay = policy.backoff(retries, fastrand::f64());
                    tracing::warn!(
                        endpoint,
                        retries,
                        delay_ms = delay.as_millis() as u64,
                        "upstream connection failed; retrying"
                    );
                    tokio::time::sleep(delay).await;
                    retries += 1;
                }
                // The request may have been received: never retried.
                Err(err) if err.is_timeout() => {
                    tracing::warn!(endpoint, retries, "upstream timed out");
                    return Err(timeout(endpoint, retries));
                }
                Err(_) => {
                    tracing::warn!(endpoint, retries, "upstream connection broke before a reply");
                    return Err(UpstreamFailure {
                        error: ProxyError::UpstreamUnreachable { endpoint: endpoint.to_owned() },
                        retries,
                    });
                }
            }
        }
    }

    /// Reads a whole successful body, up to the configured limit.
    pub async fn read_body(
        &self,
        endpoint: &str,
        response: reqwest::Response,
    ) -> Result<Bytes, ProxyError> {
        read_limited(endpoint, response, self.limits.upstream_body_limit_bytes).await
    }

    /// The client error for a final non-success reply: the status, the provider's message
    /// (redacted), and for 429/503 the wait the upstream asked for.
    pub async fn status_error(
        &self,
        endpoint: &str,
        response: reqwest::Response,
        redactor: &Redactor,
    ) -> ProxyError {
        let status = response.status();
        let wait = retry_wait(status, response.headers());
        let message = read_limited(endpoint, response, ERROR_BODY_LIMIT_BYTES)
            .await
            .ok()
            .and_then(|body| wire::error_message(&body))
            .map(|m| redactor.redact(&m).into_owned());
        ProxyError::UpstreamStatus {
            endpoint: endpoint.to_owned(),
            status: status.as_u16(),
            message,
            retry_after_secs: wait,
        }
    }
}

fn timeout(endpoint: &str, retries: u32) -> UpstreamFailure {
    UpstreamFailure {
        error: ProxyError::UpstreamTimeout { endpoint: endpoint.to_owned() },
        retries,
    }
}

fn retry_wait(status: StatusCode, headers: &HeaderMap) -> Option<u64> {
    if !matches!(status.as_u16(), 429 | 503 | 529) {
        return None;
    }
    let wait = retry_after(headers, std::time::SystemTime::now()).unwrap_or(Duration::from_secs(1));
    Some(wait.as_secs_f64().ceil().max(1.0) as u64)
}

async fn read_limited(
    endpoint: &str,
    mut response: reqwest::Response,
    limit: usize,
) -> Result<Bytes, ProxyError> {
    let mut body = BytesMut::new();
    loop {
        match response.chunk().await {
            Ok(Some(chunk)) => {
                if body.len() + chunk.len() > limit {
                    return Err(ProxyError::UpstreamMalformed {
                        endpoint: endpoint.to_owned(),
                        detail: format!("the reply is larger than {limit} bytes"),
                    });
                }
                body.extend_from_slice(&chunk);
            }
            Ok(None) => return Ok(body.freeze()),
            Err(err) if err.is_timeout() => {
                return Err(ProxyError::UpstreamTimeout { endpoint: endpoint.to_owned() });
            }
            Err(_) => {
                return Err(ProxyError::UpstreamMalformed {
                    endpoint: endpoint.to_owned(),
                    detail: "the reply broke off".to_owned(),
                });
            }
        }
    }
}
