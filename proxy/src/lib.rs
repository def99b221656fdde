//! The VLM proxy library: `app(state) -> Router`, holding the keys and speaking each provider's format.
//!
//! Clients (the app, the engine, the CLI) speak OpenAI Chat Completions to the proxy with
//! `model` = `openai/<name>`, `anthropic/<name>`, `gemini/<name>` or a configured endpoint
//! name; the proxy adds the key and translates to and from each provider's wire format.
//!
//! **Architecture invariant:** API keys exist only in this process. They are read from the
//! environment into [`Secret`]s, put only into upstream request headers, and never into a
//! response, an error, a log line or a header sent to a client (a [`Redactor`] scrubs all
//! outgoing text as a last defence). The upstream host comes only from the configuration.
//! A shared run (`POST /api/runs`, kept in [`runs_store`]) that holds a key or the bearer
//! token is refused, and a stored one that holds a secret configured later is not served.

pub mod app_files;
pub mod app_state;
pub mod body_deadline;
pub mod config;
pub mod guard;
pub mod model_catalog;
pub mod model_route;
pub mod proxy_error;
pub mod redactor;
pub mod routes;
pub mod run_id;
pub mod runs_store;
pub mod secret;
pub mod serve;
pub mod share_document;
pub mod share_error;
pub mod upstream;
pub mod wire;

use std::time::Duration;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderName, Method, header};
use axum::middleware::from_fn_with_state;
use axum::routing::{get, post};
use tower_http::cors::{AllowOrigin, CorsLayer};

pub use app_state::{AppState, default_origins};
pub use config::{Config, ConfigError, Endpoint, EndpointKind, Limits};
pub use proxy_error::{ProxyError, StreamFailure};
pub use redactor::Redactor;
pub use routes::chat_completions::{PROVIDER_FIELD, RETRIES_HEADER};
pub use secret::Secret;

/// The proxy's router: `POST /v1/chat/completions`, `GET /v1/models` (both behind the
/// bearer token when one is set, and the per-client rate limit), `GET /healthz`; shared
/// runs: `POST /api/runs` (no token: the share limit and the share body limit), `GET
/// /api/runs/{id}` and `GET /r/{id}` (no token, the rate limit; see [`routes::runs`]); with
/// an app folder (`config.app_dir`), every other `GET` serves its files (no token, no rate
/// limit; see [`app_files`]); CORS and the origin check for all. Add routes with
/// `Router::merge`.
pub fn app(state: AppState) -> Router {
    let limits = &state.config().limits;
    let api = Router::new()
        .route("/v1/chat/completions", post(routes::chat_completions::chat_completions))
        .route("/v1/models", get(routes::models::models))
        // Behind the guards: a method the API does not take is answered after them.
        .method_not_allowed_fallback(method_not_allowed)
        .layer(DefaultBodyLimit::max(limits.body_limit_bytes))
        .route_layer(from_fn_with_state(state.clone(), guard::auth_guard))
        .route_layer(from_fn_with_state(state.clone(), guard::rate_guard));
    let cors = CorsLayer::new()
        .allow_origin(AllowOrigin::list(state.allowed_origins().iter().cloned()))
        .allow_methods([Method::GET, Method::POST])
        .allow_headers([header::AUTHORIZATION, header::CONTENT_TYPE])
        .expose_headers([
            header::RETRY_AFTER,
            header::LOCATION,
            HeaderName::from_static(RETRIES_HEADER),
        ])
        .max_age(Duration::from_secs(600));
    // A method a route does not take gets the proxy's JSON error, not an empty 405.
    let mut router = Router::new()
        .route("/healthz", get(routes::models::healthz))
        .method_not_allowed_fallback(method_not_allowed)
        .merge(api)
        .merge(shared_runs(&state));
    if state.app_files().is_some() {
        // The fallback: every API route above keeps priority.
        router = router.fallback(get(routes::app_files::app_file).fallback(method_not_allowed));
    }
    router
        .layer(from_fn_with_state(state.clone(), body_deadline::body_deadline))
        .layer(cors)
        .layer(from_fn_with_state(state.clone(), guard::origin_guard))
        .with_state(state)
}

/// 405 with the proxy's JSON error: which method the path does not take.
async fn method_not_allowed(method: Method, uri: axum::http::Uri) -> axum::response::Response {
    use axum::response::IntoResponse;
    let message = format!("`{}` does not take {method}", uri.path());
    let body = proxy_error::error_json(&message, "invalid_request_error", "method_not_allowed");
    (axum::http::StatusCode::METHOD_NOT_ALLOWED, axum::Json(body)).into_response()
}

/// The shared runs' routes; with sharing off (no `config.runs_db`) they all answer 404
/// "sharing is disabled on this proxy".
fn shared_runs(state: &AppState) -> Router<AppState> {
    use routes::runs;
    if state.runs().is_none() {
        return Router::new()
            .route("/api/runs", post(runs::sharing_disabled))
            .route("/api/runs/{id}", get(runs::sharing_disabled))
            .route("/r/{id}", get(runs::sharing_disabled_page))
            .method_not_allowed_fallback(method_not_allowed);
    }
    let share = Router::new()
        .route("/api/runs", post(runs::share_run))
        .method_not_allowed_fallback(method_not_allowed)
        .layer(DefaultBodyLimit::max(state.config().limits.share_body_limit_bytes))
        .route_layer(from_fn_with_state(state.clone(), guard::share_rate_guard));
    let read = Router::new()
        .route("/api/runs/{id}", get(runs::shared_run))
        .route("/r/{id}", get(runs::shared_page))
        .method_not_allowed_fallback(method_not_allowed)
        .route_layer(from_fn_with_state(state.clone(), guard::rate_guard));
    share.merge(read)
}
