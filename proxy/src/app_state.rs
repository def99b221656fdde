//! `AppState`: what every request handler shares (configuration, upstream client, limits,
//! the shared runs database).

use std::net::SocketAddr;
use std::sync::Arc;

use axum::http::HeaderValue;
use tokio::sync::Semaphore;

use crate::app_files::{AppDirError, AppFiles};
use crate::config::Config;
use crate::guard::rate_limiter::RateLimiter;
use crate::model_catalog::ModelCatalog;
use crate::redactor::Redactor;
use crate::runs_store::{RunsStore, RunsStoreError};
use crate::upstream::upstream_client::UpstreamClient;

/// Why the state could not be built.
#[derive(Debug, thiserror::Error)]
pub enum StateError {
    /// An allowed origin is not a valid `Origin` value (`scheme://host[:port]`).
    #[error("allowed origin `{0}` is not of the form scheme://host[:port]")]
    BadOrigin(String),
    /// The HTTP client could not be built (TLS setup).
    #[error("the upstream HTTP client could not be built")]
    Http(#[source] reqwest::Error),
    /// `app_dir` is not a readable folder.
    #[error(transparent)]
    AppDir(#[from] AppDirError),
    /// `runs_db` cannot be opened as the shared runs database.
    #[error(transparent)]
    RunsDb(#[from] RunsStoreError),
}

struct Inner {
    config: Config,
    upstream: UpstreamClient,
    redactor: Redactor,
    rate_limiter: RateLimiter,
    share_limiter: RateLimiter,
    permits: Arc<Semaphore>,
    allowed_origins: Vec<HeaderValue>,
    app_files: Option<AppFiles>,
    runs: Option<RunsStore>,
    model_catalog: ModelCatalog,
}

/// Shared state of the proxy's routes; cheap to clone.
#[derive(Clone)]
pub struct AppState {
    inner: Arc<Inner>,
}

impl AppState {
    /// State for `config`, accepting browser requests from `allowed_origins` only. Opens (or
    /// creates) the shared runs database when `config.runs_db` is set; this blocks briefly,
    /// so call it before serving.
    pub fn new(config: Config, allowed_origins: &[String]) -> Result<AppState, StateError> {
        let allowed_origins = allowed_origins
            .iter()
            .map(|origin| {
                let trimmed = origin.trim().trim_end_matches('/');
                let valid = (trimmed.starts_with("http://") || trimmed.starts_with("https://"))
                    && !trimmed
                        .split_once("://")
                        .is_some_and(|(_, rest)| rest.is_empty() || rest.contains('/'));
                HeaderValue::from_str(trimmed)
                    .ok()
                    .filter(|_| valid)
                    .ok_or_else(|| StateError::BadOrigin(origin.clone()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let upstream = UpstreamClient::new(&config.limits).map_err(StateError::Http)?;
        let app_files = config.app_dir.as_deref().map(AppFiles::open).transpose()?;
        let runs = config.runs_db.as_deref().map(RunsStore::open).transpose()?;
        let limits = &config.limits;
        Ok(AppState {
            inner: Arc::new(Inner {
                redactor: Redactor::new(config.secrets()),
                rate_limiter: RateLimiter::new(limits.rate_burst, limits.rate_per_sec),
                share_limiter: RateLimiter::new(
                    limits.share_rate_burst,
                    limits.share_rate_per_hour / 3600.0,
                ),
                permits: Arc::new(Semaphore::new(limits.max_concurrent)),
                upstream,
                allowed_origins,
                app_files,
                runs,
                model_catalog: ModelCatalog::default(),
                config,
            }),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.inner.config
    }

    /// The upstream HTTP client.
    pub fn upstream(&self) -> &UpstreamClient {
        &self.inner.upstream
    }

    /// The secret scrubber for outgoing text.
    pub fn redactor(&self) -> &Redactor {
        &self.inner.redactor
    }

    /// The per-client rate limiter.
    pub fn rate_limiter(&self) -> &RateLimiter {
        &self.inner.rate_limiter
    }

    /// The per-client share limiter of `POST /api/runs`.
    pub fn share_limiter(&self) -> &RateLimiter {
        &self.inner.share_limiter
    }

    /// Permits for upstream calls in flight.
    pub fn permits(&self) -> &Arc<Semaphore> {
        &self.inner.permits
    }

    /// Origins browsers may call from.
    pub fn allowed_origins(&self) -> &[HeaderValue] {
        &self.inner.allowed_origins
    }

    /// The app's static files, when `config.app_dir` is set.
    pub fn app_files(&self) -> Option<&AppFiles> {
        self.inner.app_files.as_ref()
    }

    /// The shared runs, when sharing is on (`config.runs_db` is set).
    pub fn runs(&self) -> Option<&RunsStore> {
        self.inner.runs.as_ref()
    }

    /// The model lists of `GET /v1/models`.
    pub fn model_catalog(&self) -> &ModelCatalog {
        &self.inner.model_catalog
    }
}

/// The default allowed origins for a proxy bound to `addr`: its own origin, and for loopback
/// addresses the `localhost` spelling of it too.
pub fn default_origins(addr: SocketAddr) -> Vec<String> {
    let mut origins = vec![format!("http://{addr}")];
    if addr.ip().is_loopback() {
        origins.push(format!("http://localhost:{}", addr.port()));
    }
    origins
}
