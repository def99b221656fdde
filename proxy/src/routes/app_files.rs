//! The browser app's static files (`--app-dir`): the router's fallback, after every API route.

use axum::extract::State;
use axum::http::{HeaderMap, Uri, header};
use axum::response::{IntoResponse, Response};

use crate::app_files::{AppFileError, accepted_encodings, respond};
use crate::app_state::AppState;

/// Serves a file of the app folder (`GET` and `HEAD`; see [`crate::app_files`] for the
/// rules). No bearer token and no rate limit: the files hold no secret, and a page load
/// fetches several at once.
pub async fn app_file(State(state): State<AppState>, uri: Uri, headers: HeaderMap) -> Response {
    let Some(files) = state.app_files() else {
        return AppFileError::NotFound.into_response();
    };
    let text = |name| headers.get(name).and_then(|v| v.to_str().ok());
    let accepted = accepted_encodings(text(header::ACCEPT_ENCODING));
    let found = match files.lookup(uri.path(), &accepted).await {
        Ok(found) => found,
        Err(error) => {
            tracing::debug!(path = uri.path(), "app file not found");
            return error.into_response();
        }
    };
    match respond(&found, text(header::IF_NONE_MATCH)).await {
        Ok(response) => response,
        Err(error) => error.into_response(),
    }
}
