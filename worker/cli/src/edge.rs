//! What the CLI supplies the engine: a headless wgpu renderer, the text of the files a
//! provider spec names, the model's HTTP transport, and the wording and exit code of each
//! engine error.

use std::sync::Mutex;

use engine::{EngineError, ProviderInputs, ProviderSpec, Renderer};
use vlm::BoxFuture;
use vlm_http::{DEFAULT_BASE_URL, HttpClient, HttpConfig, PROXY_TOKEN_ENV};

use crate::check::plural;
use crate::exit;
use crate::output::{errln, outln};

/// The headless GPU renderer (wgpu; Mesa's lavapipe without a GPU).
pub struct CliRenderer(Mutex<render::Renderer>);

impl CliRenderer {
    /// A renderer, or the exit code after saying why there is none.
    pub fn new() -> Result<CliRenderer, u8> {
        render::Renderer::new_headless()
            .map(|r| CliRenderer(Mutex::new(r)))
            .map_err(|e| crate::render_frame::render_error(&e))
    }
}

impl Renderer for CliRenderer {
    fn png<'a>(&'a self, picture: &'a scene::Scene) -> BoxFuture<'a, Result<Vec<u8>, String>> {
        let result = match self.0.lock() {
            Ok(mut r) => r.render(picture).and_then(|i| i.to_png()).map_err(|e| e.to_string()),
            Err(_) => Err("the renderer failed earlier".to_string()),
        };
        Box::pin(async move { result })
    }
}

/// The provider `spec` names, and what it needs from the edge (files read, the model's
/// transport), or the exit code after saying what is wrong.
pub fn provider_inputs(
    spec: &str,
    base_url: Option<&str>,
) -> Result<(ProviderSpec, ProviderInputs), u8> {
    let parsed = ProviderSpec::parse(spec, base_url.is_some()).map_err(|e| {
        errln!("error: {e}");
        exit::USAGE
    })?;
    let mut inputs = ProviderInputs::default();
    if let Some(path) = parsed.file() {
        inputs.file_text = Some(std::fs::read_to_string(path).map_err(|e| {
            errln!("error: cannot read `{path}`: {e}");
            exit::INPUT_IO
        })?);
    }
    if let ProviderSpec::Model { .. } = parsed {
        let base = base_url.unwrap_or(DEFAULT_BASE_URL).to_string();
        let config = HttpConfig {
            base_url: base.clone(),
            api_key_or_token: std::env::var(PROXY_TOKEN_ENV).ok().filter(|t| !t.is_empty()),
            ..HttpConfig::default()
        };
        let client = HttpClient::new(config).map_err(|e| {
            errln!("error: {e}");
            exit::USAGE
        })?;
        inputs.client = Some(Box::new(client));
        inputs.endpoint = base;
    }
    Ok((parsed, inputs))
}

/// Lists a demo's defects (`shown` names the demo: a path, or a task's recording) and
/// returns the exit code.
pub fn demo_defects(e: &demo::DemoError, shown: &str) -> u8 {
    for d in &e.defects {
        outln!("{shown}/{d}");
    }
    if e.more > 0 {
        outln!("... and {} more", e.more);
    }
    outln!("invalid demo: {} in `{shown}`", plural(e.defects.len() + e.more, "defect"));
    exit::DEMO_INVALID
}

/// Says what went wrong (`shown` names the demo the run read, if any) and returns the exit
/// code.
pub fn engine_error(e: &EngineError, shown: &str) -> u8 {
    match e {
        EngineError::Usage(m) => {
            errln!("error: {m}");
            exit::USAGE
        }
        EngineError::BadInput(m) => {
            errln!("error: {m}");
            exit::INPUT_ERRORS
        }
        EngineError::Demo(e) => demo_defects(e, shown),
        EngineError::Archive(m) => {
            outln!("invalid demo: {m}");
            exit::DEMO_INVALID
        }
        EngineError::Render(m) => {
            errln!("error: cannot render: {m}");
            exit::RENDER_FAILED
        }
        // The CLI never cancels a run.
        EngineError::Record(_) | EngineError::Cancelled => {
            errln!("error: {e}");
            exit::INTERNAL
        }
    }
}
