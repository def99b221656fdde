//! `ModelRoute`: which configured endpoint and upstream model a request's `model` names.

use crate::config::{Config, Endpoint, EndpointKind};
use crate::proxy_error::ProxyError;

/// The longest upstream model name accepted.
const MAX_MODEL_LEN: usize = 256;

/// A resolved `model`: `openai/gpt-4o` is endpoint `openai`, upstream model `gpt-4o`.
///
/// **Invariant (no open relay):** the endpoint, and so the upstream host, comes only from the
/// configuration; the request picks one of the configured names and the model name, which is
/// checked so that it cannot change the upstream URL (for Gemini it is a path segment).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelRoute {
    /// The configured endpoint.
    pub endpoint: Endpoint,
    /// The model name sent upstream.
    pub upstream_model: String,
}

impl ModelRoute {
    /// Resolves `requested` against the configuration.
    pub fn resolve(config: &Config, requested: &str) -> Result<ModelRoute, ProxyError> {
        let unknown = || ProxyError::UnknownModel {
            model: requested.chars().take(120).collect(),
            offered: offered_models(config),
        };
        let (name, model) = requested.split_once('/').ok_or_else(unknown)?;
        let endpoint = config.endpoint(name).ok_or_else(unknown)?;
        if !is_acceptable_model(endpoint.kind, model) {
            return Err(unknown());
        }
        if let Some(models) = &endpoint.models
            && !models.iter().any(|m| m == model)
        {
            return Err(unknown());
        }
        Ok(ModelRoute { endpoint: endpoint.clone(), upstream_model: model.to_owned() })
    }

    /// The model name clients see in replies: `endpoint/upstream-reported-name`.
    pub fn client_model(&self, reported: Option<&str>) -> String {
        format!("{}/{}", self.endpoint.name, reported.unwrap_or(&self.upstream_model))
    }
}

/// Whether `model` may be sent to an endpoint of `kind`: not empty, at most 256 bytes, and
/// unable to change the upstream URL.
pub fn is_acceptable_model(kind: EndpointKind, model: &str) -> bool {
    let acceptable = match kind {
        // The name becomes a URL path segment: keep it to a plain identifier.
        EndpointKind::Gemini => {
            model.bytes().all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'))
        }
        // The name only travels in the JSON body (vLLM names such as `Qwen/Qwen2-VL-7B`).
        EndpointKind::OpenAi | EndpointKind::Anthropic => {
            model.chars().all(|c| !c.is_control() && !c.is_whitespace())
        }
    };
    !model.is_empty() && model.len() <= MAX_MODEL_LEN && acceptable
}

/// What the proxy offers (in errors and the startup log): `name/model` for endpoints with a model list, `name/*` (any model)
/// for the others.
pub fn offered_models(config: &Config) -> Vec<String> {
    let mut offered = Vec::new();
    for endpoint in &config.endpoints {
        match &endpoint.models {
            Some(models) => offered.extend(models.iter().map(|m| format!("{}/{m}", endpoint.name))),
            None => offered.push(format!("{}/*", endpoint.name)),
        }
    }
    offered
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> Config {
        let endpoint = |name: &str, kind, models: Option<Vec<&str>>| Endpoint {
            name: name.into(),
            kind,
            base_url: "http://127.0.0.1:9".into(),
            key: None,
            models: models.map(|m| m.into_iter().map(String::from).collect()),
        };
        Config {
            endpoints: vec![
                endpoint("openai", EndpointKind::OpenAi, None),
                endpoint("gemini", EndpointKind::Gemini, None),
                endpoint("ollama", EndpointKind::OpenAi, Some(vec!["llava:13b"])),
            ],
            ..Config::default()
        }
    }

    fn check(requested: &str, expected: Option<(&str, &str)>) {
        let got = ModelRoute::resolve(&config(), requested)
            .ok()
            .map(|r| (r.endpoint.name, r.upstream_model));
        let expected = expected.map(|(e, m)| (e.to_owned(), m.to_owned()));
        assert_eq!(got, expected, "{requested}");
    }

    #[test]
    fn resolves_configured_names_only() {
        check("openai/gpt-4o", Some(("openai", "gpt-4o")));
        check("openai/Qwen/Qwen2-VL-7B", Some(("openai", "Qwen/Qwen2-VL-7B")));
        check("gemini/gemini-2.5-flash", Some(("gemini", "gemini-2.5-flash")));
        check("ollama/llava:13b", Some(("ollama", "llava:13b")));
        check("ollama/llama3", None);
        check("anthropic/claude", None);
        check("gpt-4o", None);
        check("openai/", None);
        check("openai/a b", None);
        check("https://evil.example/v1/x", None);
        check("evil.example/x", None);
        check("gemini/x:generateContent?key=1", None);
        check("gemini/../../x", None);
        check("gemini/a/b", None);
    }

    #[test]
    fn unknown_models_list_the_offer() {
        let err = ModelRoute::resolve(&config(), "evil/x").unwrap_err();
        match err {
            ProxyError::UnknownModel { offered, .. } => {
                assert_eq!(offered, ["openai/*", "gemini/*", "ollama/llava:13b"]);
            }
            other => panic!("{other:?}"),
        }
    }
}
