//! Request guards: allowed origins, the bearer token, the per-client rate limit and the
//! per-client share limit.

pub mod rate_limiter;

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::time::Instant;

use axum::extract::{ConnectInfo, Request, State};
use axum::http::header;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::app_state::AppState;
use crate::proxy_error::ProxyError;
use crate::share_error::ShareError;

/// Rejects (403) any request whose `Origin` header is not an allowed origin, so that other
/// web pages (and DNS-rebinding pages) cannot use the proxy from a browser even when CORS
/// would only have hidden the answer. Requests without `Origin` (non-browser clients and
/// same-origin GETs) pass.
pub async fn origin_guard(State(state): State<AppState>, request: Request, next: Next) -> Response {
    if let Some(origin) = request.headers().get(header::ORIGIN)
        && !state.allowed_origins().iter().any(|allowed| allowed == origin)
    {
        tracing::warn!("request from a disallowed origin refused");
        return ProxyError::ForbiddenOrigin.into_response();
    }
    next.run(request).await
}

/// Requires `Authorization: Bearer <PDDL_ART_PROXY_TOKEN>` when a token is configured (it
/// must be when the proxy listens beyond loopback).
pub async fn auth_guard(State(state): State<AppState>, request: Request, next: Next) -> Response {
    if let Some(token) = &state.config().token {
        let presented = request
            .headers()
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.split_once(' '))
            .filter(|(scheme, _)| scheme.eq_ignore_ascii_case("bearer"))
            .map(|(_, token)| token.trim());
        if !presented.is_some_and(|p| token.matches(p.as_bytes())) {
            tracing::warn!("request without a valid bearer token refused");
            return ProxyError::Unauthorized.into_response();
        }
    }
    next.run(request).await
}

/// Applies the per-client token bucket (429 with `Retry-After`).
pub async fn rate_guard(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let client = client_ip(&request);
    if let Err(retry_after_secs) = state.rate_limiter().check(client, Instant::now()) {
        tracing::warn!(%client, "client rate limit reached");
        return ProxyError::RateLimited { retry_after_secs }.into_response();
    }
    next.run(request).await
}

/// Applies the per-client share bucket to `POST /api/runs` (429 with `Retry-After`), before
/// the body is read. Every attempt counts, refused ones too.
pub async fn share_rate_guard(
    State(state): State<AppState>,
    request: Request,
    next: Next,
) -> Response {
    let client = client_ip(&request);
    if let Err(retry_after_secs) = state.share_limiter().check(client, Instant::now()) {
        tracing::warn!(%client, "client share limit reached");
        let limits = &state.config().limits;
        return ShareError::RateLimited {
            retry_after_secs,
            per_hour: limits.share_rate_per_hour,
            burst: limits.share_rate_burst,
        }
        .into_response();
    }
    next.run(request).await
}

/// The client's address (unspecified when the server gave none, as in `oneshot` tests).
fn client_ip(request: &Request) -> IpAddr {
    request
        .extensions()
        .get::<ConnectInfo<SocketAddr>>()
        .map_or(IpAddr::V4(Ipv4Addr::UNSPECIFIED), |info| info.0.ip())
}
