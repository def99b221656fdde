//! `GET /v1/models` (what is configured, OpenAI's list shape) and `GET /healthz`.

use axum::Json;
use axum::extract::State;
use serde_json::{Value, json};

use crate::app_state::AppState;
use crate::model_route::offered_models;

/// Lists the offered models: `name/model` for endpoints with a model list, `name/*` for
/// endpoints that take any model name.
pub async fn models(State(state): State<AppState>) -> Json<Value> {
    let config = state.config();
    let data: Vec<Value> = offered_models(config)
        .into_iter()
        .map(|id| {
            let owner = id.split('/').next().unwrap_or_default().to_owned();
            json!({ "id": id, "object": "model", "created": 0, "owned_by": owner })
        })
        .collect();
    Json(json!({ "object": "list", "data": data }))
}

/// Liveness: `{"status": "ok"}`.
pub async fn healthz() -> Json<Value> {
    Json(json!({ "status": "ok" }))
}
