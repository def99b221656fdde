//! Shared runs: `POST /api/runs` stores one, `GET /api/runs/{id}` gives its bytes back, and
//! `GET /r/{id}` opens the app on it.

use axum::Json;
use axum::extract::rejection::{BytesRejection, PathRejection};
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use bytes::Bytes;
use serde_json::json;

use crate::app_files::{IMMUTABLE, accepted_encodings, respond};
use crate::app_state::AppState;
use crate::run_id::RunId;
use crate::runs_store::RunsStoreError;
use crate::share_document;
use crate::share_error::ShareError;

/// Stores a share document (see [`crate::share_document`]) under a new random id: 201 with
/// `{"id", "url": "/r/<id>"}` and `Location: /r/<id>`. No bearer token (the page has none);
/// the share bucket ([`crate::guard::share_rate_guard`]) and the share body limit apply.
pub async fn share_run(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Response {
    match share(&state, &headers, body).await {
        Ok(id) => {
            let url = format!("/r/{id}");
            let mut response =
                (StatusCode::CREATED, Json(json!({ "id": id.to_string(), "url": url })))
                    .into_response();
            if let Ok(location) = HeaderValue::try_from(url) {
                response.headers_mut().insert(header::LOCATION, location);
            }
            response
        }
        Err(error) => {
            tracing::warn!(status = error.status().as_u16(), code = error.code(), "share refused");
            error.into_response()
        }
    }
}

async fn share(
    state: &AppState,
    headers: &HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<RunId, ShareError> {
    let runs = state.runs().ok_or(ShareError::Disabled)?;
    let is_json = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .is_some_and(|v| v.trim().eq_ignore_ascii_case("application/json"));
    if !is_json {
        return Err(ShareError::UnsupportedMediaType);
    }
    let bytes = body.map_err(|rejection| {
        if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ShareError::TooLarge { limit_bytes: state.config().limits.share_body_limit_bytes }
        } else {
            ShareError::Unreadable
        }
    })?;
    // Parsing tens of megabytes is too long for an async worker.
    let redactor = state.redactor().clone();
    let (bytes, checked) = tokio::task::spawn_blocking(move || {
        let checked = share_document::check(&bytes, &redactor);
        (bytes, checked)
    })
    .await
    .map_err(|_| ShareError::Internal)?;
    let version = checked?;
    let len = bytes.len();
    let id = runs.insert(Vec::from(bytes)).await.map_err(storage_failed)?;
    tracing::info!(%id, bytes = len, schema_version = %version, "run shared");
    Ok(id)
}

/// The bytes of a shared run, exactly as they were posted (`application/json`, cached for
/// a year: they never change); 404 for an unknown id, 400 for text that is not an id.
pub async fn shared_run(
    State(state): State<AppState>,
    id: Result<Path<String>, PathRejection>,
) -> Response {
    let found = async {
        let runs = state.runs().ok_or(ShareError::Disabled)?;
        let id = parse_id(id)?;
        let bytes = runs.get(id).await.map_err(storage_failed)?.ok_or(ShareError::UnknownRun)?;
        // Refused at storage; a secret configured later is not served either.
        if state.redactor().finds_secret(&bytes) {
            tracing::warn!(%id, "a shared run holds a secret of this proxy; not served");
            return Err(ShareError::Withheld);
        }
        Ok(bytes)
    };
    match found.await {
        Ok(bytes) => {
            let mut response = bytes.into_response();
            let headers = response.headers_mut();
            headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("application/json"));
            headers.insert(header::CACHE_CONTROL, HeaderValue::from_static(IMMUTABLE));
            headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
            response
        }
        Err(error) => error.into_response(),
    }
}

/// The app's `index.html` (with the headers the app's files give it: `no-cache`, `ETag`,
/// precompressed variants) for a stored run; the page reads the id from its location and
/// replays the run read-only. Plain-text 404 for an unknown id or a proxy without an app.
pub async fn shared_page(
    State(state): State<AppState>,
    id: Result<Path<String>, PathRejection>,
    headers: HeaderMap,
) -> Response {
    let page = async {
        let runs = state.runs().ok_or(ShareError::Disabled)?;
        let files = state.app_files().ok_or(ShareError::NoApp)?;
        let id = parse_id(id)?;
        if !runs.contains(id).await.map_err(storage_failed)? {
            return Err(ShareError::UnknownRun);
        }
        Ok(files)
    };
    let files = match page.await {
        Ok(files) => files,
        Err(error) => return error.into_page(),
    };
    let text = |name| headers.get(name).and_then(|v| v.to_str().ok());
    let accepted = accepted_encodings(text(header::ACCEPT_ENCODING));
    let found = match files.lookup("/", &accepted).await {
        Ok(found) => found,
        Err(error) => return error.into_response(),
    };
    match respond(&found, text(header::IF_NONE_MATCH)).await {
        Ok(response) => response,
        Err(error) => error.into_response(),
    }
}

/// `/api/runs` and `/api/runs/{id}` on a proxy started with `--no-share`.
pub async fn sharing_disabled() -> Response {
    ShareError::Disabled.into_response()
}

/// `/r/{id}` on a proxy started with `--no-share`.
pub async fn sharing_disabled_page() -> Response {
    ShareError::Disabled.into_page()
}

fn parse_id(id: Result<Path<String>, PathRejection>) -> Result<RunId, ShareError> {
    let Path(text) = id.map_err(|_| ShareError::BadId)?;
    RunId::parse(&text).map_err(|_| ShareError::BadId)
}

fn storage_failed(error: RunsStoreError) -> ShareError {
    // SQLite's messages name no value of the request (queries take parameters).
    tracing::error!(error = %error, source = ?std::error::Error::source(&error), "shared runs database");
    ShareError::Storage
}
