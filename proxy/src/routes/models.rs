//! `GET /v1/models` (real model ids, OpenAI's list shape) and `GET /healthz`.

use axum::Json;
use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde_json::{Value, json};

use crate::app_state::AppState;

/// Lists the offered models as `endpoint/model`: an endpoint's configured `models`, or the
/// names its upstream lists (cached; see [`crate::model_catalog`]). Endpoints whose list
/// failed are named in `errors` (`{"endpoint", "code", "message"}`) and list nothing.
pub async fn models(State(state): State<AppState>) -> Response {
    let catalog = state.model_catalog().catalog(&state).await;
    let text = catalog.to_json().to_string();
    let text = state.redactor().redact(&text).into_owned();
    ([(header::CONTENT_TYPE, HeaderValue::from_static("application/json"))], text).into_response()
}

/// Liveness: `{"status": "ok"}`.
pub async fn healthz() -> Json<Value> {
    Json(json!({ "status": "ok" }))
}
