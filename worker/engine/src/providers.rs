//! Building the provider a spec names, from what the edge supplies: the text of the file a
//! replay or scripted spec names, and the model's transport.

use pipeline::{
    BuiltinProvider, MistakesProvider, Provider, ReplayProvider, RunRecord, ScriptedProvider,
    VlmProvider,
};

use demo::Annotations;

use crate::error::EngineError;
use crate::provider_spec::ProviderSpec;

/// What the edge supplies for building a provider.
#[derive(Default)]
pub struct ProviderInputs {
    /// The text of the file the spec names (replay, scripted).
    pub file_text: Option<String>,
    /// The model's transport (the proxy, or any OpenAI-compatible server).
    pub client: Option<Box<dyn vlm::VlmClient>>,
    /// Where the transport goes, for the provider's label (`http://127.0.0.1:8080/v1`).
    pub endpoint: String,
}

/// A provider ready to be built once the demonstration is known: its inputs read and
/// checked (so that a bad file is reported before any recording or model call).
pub enum Prepared {
    /// The built-in provider.
    Builtin,
    /// The oracle (the built-in provider reading the annotations).
    Oracle,
    /// The built-in provider with simulated mistakes seeded by `seed`.
    Mistakes {
        /// The seed.
        seed: u64,
    },
    /// A recorded run's replies.
    Replay(Box<RunRecord>),
    /// Scripted fixture replies, `(stage, reply)`.
    Scripted(Vec<(String, String)>),
    /// A model through a transport.
    Model {
        /// The transport.
        client: Box<dyn vlm::VlmClient>,
        /// The model's name.
        model: String,
        /// The label every output shows.
        label: String,
    },
}

/// Reads and checks what `spec` needs from `inputs`; `seed` seeds the simulated mistakes.
pub fn prepare_provider(
    spec: &ProviderSpec,
    seed: u64,
    inputs: ProviderInputs,
) -> Result<Prepared, EngineError> {
    match spec {
        ProviderSpec::Builtin => Ok(Prepared::Builtin),
        ProviderSpec::Oracle => Ok(Prepared::Oracle),
        ProviderSpec::BuiltinMistakes => Ok(Prepared::Mistakes { seed }),
        ProviderSpec::Replay { path } => {
            let text = inputs.file_text.ok_or_else(|| missing(path))?;
            let record: RunRecord = serde_json::from_str(&text)
                .map_err(|e| EngineError::BadInput(format!("`{path}` is not a run record: {e}")))?;
            Ok(Prepared::Replay(Box::new(record)))
        }
        ProviderSpec::Scripted { path } => {
            let text = inputs.file_text.ok_or_else(|| missing(path))?;
            Ok(Prepared::Scripted(scripted_fixtures(path, &text)?))
        }
        ProviderSpec::Model { model } => {
            let client = inputs.client.ok_or_else(|| {
                EngineError::Usage(format!("the model `{model}` needs a connection to a server"))
            })?;
            let label = format!("{model} via {}", inputs.endpoint);
            Ok(Prepared::Model { client, model: model.clone(), label })
        }
    }
}

impl Prepared {
    /// The provider, for a demonstration annotated with `annotations` (only the oracle reads
    /// them, and its label says so).
    pub fn build(self, annotations: &Annotations) -> Box<dyn Provider> {
        match self {
            Prepared::Builtin => Box::new(BuiltinProvider::recognizing()),
            Prepared::Oracle => Box::new(BuiltinProvider::oracle(annotations.clone())),
            Prepared::Mistakes { seed } => {
                let inner = std::sync::Arc::new(BuiltinProvider::recognizing());
                Box::new(MistakesProvider::new(seed, inner))
            }
            Prepared::Replay(record) => Box::new(ReplayProvider::new(&record)),
            Prepared::Scripted(replies) => Box::new(ScriptedProvider::new(
                replies.iter().map(|(s, r)| (s.as_str(), r.clone())).collect(),
            )),
            Prepared::Model { client, model, label } => {
                Box::new(VlmProvider::new(client, model, label))
            }
        }
    }
}

fn missing(path: &str) -> EngineError {
    EngineError::BadInput(format!("the text of `{path}` was not supplied"))
}

/// Fixture replies from a scripted provider's file (`[{"stage": "generate", "reply":
/// "..."}, ...]`), as `(stage, reply)` pairs; `shown` names the file in errors.
pub fn scripted_fixtures(shown: &str, text: &str) -> Result<Vec<(String, String)>, EngineError> {
    let items: Vec<serde_json::Value> =
        serde_json::from_str(text).map_err(|e| EngineError::BadInput(format!("`{shown}`: {e}")))?;
    let mut replies = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        let stage = item.get("stage").and_then(|v| v.as_str());
        let reply = item.get("reply").and_then(|v| v.as_str());
        match (stage, reply) {
            (Some(s), Some(r)) => replies.push((s.to_string(), r.to_string())),
            _ => {
                return Err(EngineError::BadInput(format!(
                    "`{shown}`: $[{k}] needs string fields `stage` and `reply`"
                )));
            }
        }
    }
    Ok(replies)
}
