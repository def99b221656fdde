//! Choosing who answers a run's questions from `--provider`: the built-in offline provider,
//! a replayed run record, scripted fixtures (test data, labelled so), or a model through the
//! proxy or any OpenAI-compatible server.

use std::path::Path;

use pipeline::{
    BuiltinProvider, MistakesProvider, Provider, ReplayProvider, RunRecord, ScriptedProvider,
    VlmProvider,
};
use vlm_http::{DEFAULT_BASE_URL, HttpClient, HttpConfig, PROXY_TOKEN_ENV};

use crate::exit;

/// The provider `--provider` names, ready but for the demo: the built-in providers learn from
/// the demo's annotations, which they are given explicitly once the demo is read.
pub enum Chosen {
    /// `builtin`.
    Builtin,
    /// `builtin-mistakes`, with its seed.
    Mistakes(u64),
    /// Any other provider (it does not read annotations).
    Ready(Box<dyn Provider>),
}

impl Chosen {
    /// The provider, for a demo with `annotations`.
    pub fn with_annotations(self, annotations: &demo::Annotations) -> Box<dyn Provider> {
        match self {
            Chosen::Builtin => Box::new(BuiltinProvider::new(annotations.clone())),
            // Simulated VLM-typical mistakes, seeded; labelled as simulated in every output.
            Chosen::Mistakes(seed) => Box::new(MistakesProvider::new(seed, annotations.clone())),
            Chosen::Ready(p) => p,
        }
    }
}

/// The provider `spec` names.
pub fn provider(spec: &str, base_url: Option<&str>, seed: u64) -> Result<Chosen, (u8, String)> {
    if spec == "builtin" {
        return Ok(Chosen::Builtin);
    }
    if spec == "builtin-mistakes" {
        return Ok(Chosen::Mistakes(seed));
    }
    if let Some(path) = spec.strip_prefix("replay:") {
        let text = std::fs::read_to_string(path)
            .map_err(|e| (exit::INPUT_IO, format!("cannot read `{path}`: {e}")))?;
        let record: RunRecord = serde_json::from_str(&text)
            .map_err(|e| (exit::INPUT_ERRORS, format!("`{path}` is not a run record: {e}")))?;
        return Ok(Chosen::Ready(Box::new(ReplayProvider::new(&record))));
    }
    if let Some(path) = spec.strip_prefix("scripted:") {
        return scripted(Path::new(path)).map(|p| Chosen::Ready(Box::new(p)));
    }
    if !spec.contains('/') && base_url.is_none() {
        return Err((
            exit::USAGE,
            format!(
                "unknown provider `{spec}`: use builtin, builtin-mistakes, replay:RUN.json, scripted:FIXTURES.json, or a model such as openai/gpt-4o (through the proxy) or any model name with --base-url"
            ),
        ));
    }
    let base = base_url.unwrap_or(DEFAULT_BASE_URL).to_string();
    let config = HttpConfig {
        base_url: base.clone(),
        api_key_or_token: std::env::var(PROXY_TOKEN_ENV).ok().filter(|t| !t.is_empty()),
        ..HttpConfig::default()
    };
    let client = HttpClient::new(config).map_err(|e| (exit::USAGE, e.to_string()))?;
    Ok(Chosen::Ready(Box::new(VlmProvider::new(client, spec, format!("{spec} via {base}")))))
}

/// Whether `provider` can work with a demo with `annotations`: the built-in one learns from
/// annotated segments.
pub fn check_demo(spec: &str, annotations: &demo::Annotations) -> Result<(), (u8, String)> {
    if spec.starts_with("builtin") && annotations.is_empty() {
        return Err((
            exit::USAGE,
            "the built-in provider learns from the demo's annotated action segments (`source.steps`), which this demo does not have: annotate it, or use a VLM provider".into(),
        ));
    }
    Ok(())
}

/// Fixture replies from a JSON file: `[{"stage": "generate", "reply": "..."}, ...]`.
fn scripted(path: &Path) -> Result<ScriptedProvider, (u8, String)> {
    let shown = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| (exit::INPUT_IO, format!("cannot read `{shown}`: {e}")))?;
    let items: Vec<serde_json::Value> =
        serde_json::from_str(&text).map_err(|e| (exit::INPUT_ERRORS, format!("`{shown}`: {e}")))?;
    let mut replies = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        let stage = item.get("stage").and_then(|v| v.as_str());
        let reply = item.get("reply").and_then(|v| v.as_str());
        match (stage, reply) {
            (Some(s), Some(r)) => replies.push((s.to_string(), r.to_string())),
            _ => {
                return Err((
                    exit::INPUT_ERRORS,
                    format!("`{shown}`: $[{k}] needs string fields `stage` and `reply`"),
                ));
            }
        }
    }
    Ok(ScriptedProvider::new(replies.iter().map(|(s, r)| (s.as_str(), r.clone())).collect()))
}
