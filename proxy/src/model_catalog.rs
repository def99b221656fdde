//! `ModelCatalog`: the model ids `GET /v1/models` lists, from the configuration or from each
//! upstream's own model list, cached.
//!
//! An endpoint with a configured `models` list offers exactly those (no upstream call). One
//! without asks its upstream (`wire::model_list`) through the proxy's [`UpstreamClient`]
//! (same key headers, no redirects, retries of calls that did not start), within
//! [`LIST_TIMEOUT`]; the list is kept for `limits.models_cache_ttl` (10 minutes by default), a
//! failure for at most [`FAILURE_TTL`]. Only names a chat request could use are listed
//! ([`is_acceptable_model`]). A failed list contributes no model, only an entry in the
//! response's `errors` (a field OpenAI clients ignore) with the endpoint, a code and a
//! message in the proxy's words or the provider's `error.message`, redacted.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::app_state::AppState;
use crate::config::Endpoint;
use crate::model_route::is_acceptable_model;
use crate::proxy_error::ProxyError;
use crate::upstream::upstream_request::UpstreamRequest;
use crate::wire::model_list::{self, ListedModel};

/// The longest wait for one upstream's list (shorter still when `request_timeout` is).
pub const LIST_TIMEOUT: Duration = Duration::from_secs(20);

/// How long a failed list is remembered before the upstream is asked again.
pub const FAILURE_TTL: Duration = Duration::from_secs(30);

/// The most models listed for one endpoint.
const MAX_MODELS: usize = 5000;

/// The longest display name kept.
const MAX_DISPLAY_NAME: usize = 200;

/// Why an endpoint contributes no models.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ListFailure {
    /// The endpoint's name.
    pub endpoint: String,
    /// The error code (as in the API's errors: `upstream_error`, `upstream_timeout`, ...).
    pub code: &'static str,
    /// What happened, redacted.
    pub message: String,
}

/// What `GET /v1/models` answers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Catalog {
    /// `(endpoint, model)` in configuration order, each endpoint's in its upstream's order.
    pub models: Vec<(String, ListedModel)>,
    /// The endpoints whose list failed.
    pub failures: Vec<ListFailure>,
}

impl Catalog {
    /// OpenAI's list shape, `{"object": "list", "data": [...]}`, with `errors` beside it.
    pub fn to_json(&self) -> Value {
        let data: Vec<Value> = self
            .models
            .iter()
            .map(|(endpoint, model)| {
                let mut entry = json!({
                    "id": format!("{endpoint}/{}", model.id),
                    "object": "model",
                    "created": model.created,
                    "owned_by": endpoint,
                });
                if let Some(name) = &model.display_name {
                    entry["display_name"] = Value::from(name.as_str());
                }
                entry
            })
            .collect();
        let errors: Vec<Value> = self
            .failures
            .iter()
            .map(|f| json!({ "endpoint": f.endpoint, "code": f.code, "message": f.message }))
            .collect();
        json!({ "object": "list", "data": data, "errors": errors })
    }
}

struct Entry {
    fetched: Instant,
    result: Result<Arc<[ListedModel]>, ListFailure>,
}

impl Entry {
    fn is_fresh(&self, now: Instant, ttl: Duration) -> bool {
        let ttl = if self.result.is_ok() { ttl } else { ttl.min(FAILURE_TTL) };
        now.saturating_duration_since(self.fetched) < ttl
    }
}

/// The cached upstream lists, by endpoint name.
#[derive(Default)]
pub struct ModelCatalog {
    /// Held while stale lists are fetched, so that concurrent callers wait for one fetch
    /// rather than each asking the upstreams.
    entries: tokio::sync::Mutex<HashMap<String, Entry>>,
}

impl ModelCatalog {
    /// The models of every configured endpoint, asking the upstreams whose list is stale (all
    /// at once).
    pub async fn catalog(&self, state: &AppState) -> Catalog {
        let config = state.config();
        let ttl = config.limits.models_cache_ttl;
        let mut entries = self.entries.lock().await;
        let now = Instant::now();
        let stale: Vec<&Endpoint> = config
            .endpoints
            .iter()
            .filter(|e| e.models.is_none())
            .filter(|e| entries.get(&e.name).is_none_or(|entry| !entry.is_fresh(now, ttl)))
            .collect();
        let fetched = futures_util::future::join_all(stale.iter().map(|e| fetch(state, e))).await;
        let now = Instant::now();
        for (endpoint, result) in stale.iter().zip(fetched) {
            entries.insert(endpoint.name.clone(), Entry { fetched: now, result });
        }

        let mut catalog = Catalog::default();
        for endpoint in &config.endpoints {
            let name = &endpoint.name;
            if let Some(models) = &endpoint.models {
                catalog.models.extend(models.iter().map(|id| {
                    let model = ListedModel { id: id.clone(), created: 0, display_name: None };
                    (name.clone(), model)
                }));
                continue;
            }
            match entries.get(name).map(|entry| &entry.result) {
                Some(Ok(models)) => {
                    catalog.models.extend(models.iter().map(|m| (name.clone(), m.clone())));
                }
                Some(Err(failure)) => catalog.failures.push(failure.clone()),
                None => {}
            }
        }
        catalog
    }
}

/// One endpoint's list from its upstream: usable names only, each once.
async fn fetch(state: &AppState, endpoint: &Endpoint) -> Result<Arc<[ListedModel]>, ListFailure> {
    let name = endpoint.name.as_str();
    let limit = state.config().limits.request_timeout.min(LIST_TIMEOUT);
    let failure = |code, message: String| ListFailure {
        endpoint: name.to_owned(),
        code,
        message: state.redactor().redact(&message).into_owned(),
    };
    let listed = match tokio::time::timeout(limit, ask(state, endpoint)).await {
        Ok(Ok(listed)) => listed,
        Ok(Err(error)) => {
            tracing::warn!(endpoint = name, code = error.code(), "model list failed");
            return Err(failure(error.code(), error.to_string()));
        }
        Err(_) => {
            tracing::warn!(endpoint = name, "model list timed out");
            let message =
                format!("{name} did not list its models within {} s", limit.as_secs_f64());
            return Err(failure("upstream_timeout", message));
        }
    };
    let mut seen = std::collections::HashSet::new();
    let models: Arc<[ListedModel]> = listed
        .into_iter()
        .filter(|m| is_acceptable_model(endpoint.kind, &m.id) && seen.insert(m.id.clone()))
        .take(MAX_MODELS)
        .map(|mut m| {
            m.display_name = m.display_name.map(|d| d.chars().take(MAX_DISPLAY_NAME).collect());
            m
        })
        .collect();
    tracing::info!(endpoint = name, models = models.len(), "model list");
    Ok(models)
}

async fn ask(state: &AppState, endpoint: &Endpoint) -> Result<Vec<ListedModel>, ProxyError> {
    let name = endpoint.name.as_str();
    let upstream = state.upstream();
    let request = UpstreamRequest::model_list(endpoint)?;
    let reply = upstream.send(name, &request).await.map_err(|f| f.error)?;
    if !reply.response.status().is_success() {
        return Err(upstream.status_error(name, reply.response, state.redactor()).await);
    }
    let body = upstream.read_body(name, reply.response).await?;
    let malformed =
        |detail: String| ProxyError::UpstreamMalformed { endpoint: name.to_owned(), detail };
    let value: Value = serde_json::from_slice(&body)
        .map_err(|_| malformed("the model list is not JSON".to_owned()))?;
    model_list::parse(endpoint.kind, &value).map_err(malformed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_stay_fresh_for_the_ttl_failures_for_less() {
        let t0 = Instant::now();
        let ok = Entry { fetched: t0, result: Ok(Arc::from(Vec::new())) };
        let failed = Entry {
            fetched: t0,
            result: Err(ListFailure {
                endpoint: "x".into(),
                code: "upstream_error",
                message: String::new(),
            }),
        };
        let ttl = Duration::from_secs(600);
        assert!(ok.is_fresh(t0 + Duration::from_secs(599), ttl));
        assert!(!ok.is_fresh(t0 + Duration::from_secs(600), ttl));
        assert!(failed.is_fresh(t0 + Duration::from_secs(29), ttl));
        assert!(!failed.is_fresh(t0 + Duration::from_secs(30), ttl));
        assert!(!ok.is_fresh(t0, Duration::ZERO));
        assert!(!failed.is_fresh(t0, Duration::ZERO));
    }
}
