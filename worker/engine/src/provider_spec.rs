//! Who answers a run's questions, as the command line's `--provider` or the page's picker
//! names it: the built-in offline provider, the oracle (it reads the annotations), the
//! simulated-mistakes mode, a replayed run
//! record, scripted fixtures (test data), or a model.

/// A provider, by name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProviderSpec {
    /// `builtin`: offline, deterministic, answers from the demonstration's data; finds the
    /// demonstrated steps itself (the default).
    Builtin,
    /// `oracle`: the built-in provider handed the demo's annotated action segments (grading
    /// data): an upper bound, labelled so in every output, never a method to compare.
    Oracle,
    /// `builtin-mistakes`: the built-in (recognising) provider with seeded, simulated
    /// VLM-typical mistakes in its drafts, repaired only from the pipeline's feedback.
    BuiltinMistakes,
    /// `replay:PATH`: the replies of a recorded run, in order.
    Replay {
        /// The run record's path (the edge reads it).
        path: String,
    },
    /// `scripted:PATH`: fixture replies (test data, labelled so everywhere).
    Scripted {
        /// The fixture file's path (the edge reads it).
        path: String,
    },
    /// A model, such as `openai/gpt-4o` through the proxy, or any model name a custom
    /// OpenAI-compatible server knows.
    Model {
        /// The model's name as the server knows it.
        model: String,
    },
}

/// Why a provider spec names no provider.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SpecError {
    /// Not a provider name, and not a model either.
    #[error(
        "unknown provider `{0}`: use builtin, oracle, builtin-mistakes, replay:RUN.json, scripted:FIXTURES.json, or a model such as openai/gpt-4o (through the proxy) or any model name with --base-url"
    )]
    Unknown(String),
}

impl ProviderSpec {
    /// The provider `spec` names; `custom_server` says that a model server other than the
    /// proxy is configured, which knows models by any name (the proxy's names are
    /// `provider/model`).
    pub fn parse(spec: &str, custom_server: bool) -> Result<ProviderSpec, SpecError> {
        if spec == "builtin" {
            return Ok(ProviderSpec::Builtin);
        }
        if spec == "oracle" {
            return Ok(ProviderSpec::Oracle);
        }
        if spec == "builtin-mistakes" {
            return Ok(ProviderSpec::BuiltinMistakes);
        }
        if let Some(path) = spec.strip_prefix("replay:") {
            return Ok(ProviderSpec::Replay { path: path.to_string() });
        }
        if let Some(path) = spec.strip_prefix("scripted:") {
            return Ok(ProviderSpec::Scripted { path: path.to_string() });
        }
        if spec.contains('/') || custom_server {
            return Ok(ProviderSpec::Model { model: spec.to_string() });
        }
        Err(SpecError::Unknown(spec.to_string()))
    }

    /// Whether it is the built-in provider (plain or with mistakes), which answers from the
    /// demonstration's data.
    pub fn is_builtin(&self) -> bool {
        matches!(self, ProviderSpec::Builtin | ProviderSpec::Oracle | ProviderSpec::BuiltinMistakes)
    }

    /// Whether it reads the demo's annotated action segments (grading data): the oracle.
    /// Its numbers are an upper bound, not a method's.
    pub fn reads_annotations(&self) -> bool {
        matches!(self, ProviderSpec::Oracle)
    }

    /// Whether it looks at images (a model): its frames must be rendered.
    pub fn needs_images(&self) -> bool {
        matches!(self, ProviderSpec::Model { .. })
    }

    /// The file the edge must read for it, if any.
    pub fn file(&self) -> Option<&str> {
        match self {
            ProviderSpec::Replay { path } | ProviderSpec::Scripted { path } => Some(path),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_name_providers() {
        assert_eq!(ProviderSpec::parse("builtin", false), Ok(ProviderSpec::Builtin));
        assert_eq!(ProviderSpec::parse("oracle", false), Ok(ProviderSpec::Oracle));
        assert_eq!(
            ProviderSpec::parse("builtin-mistakes", false),
            Ok(ProviderSpec::BuiltinMistakes)
        );
        assert_eq!(
            ProviderSpec::parse("replay:run.json", false),
            Ok(ProviderSpec::Replay { path: "run.json".into() })
        );
        assert_eq!(
            ProviderSpec::parse("openai/gpt-4o", false),
            Ok(ProviderSpec::Model { model: "openai/gpt-4o".into() })
        );
        assert_eq!(
            ProviderSpec::parse("llama3", true),
            Ok(ProviderSpec::Model { model: "llama3".into() })
        );
        let e = ProviderSpec::parse("nonsense", false).unwrap_err();
        assert!(e.to_string().starts_with("unknown provider `nonsense`"), "{e}");
    }
}
