//! The providers' own model lists, read into model names.
//!
//! - OpenAI (and compatible servers: Ollama, vLLM, llama.cpp): `GET {base}/models`,
//!   `{"object": "list", "data": [{"id", "created", ...}]}`.
//! - Anthropic: `GET /v1/models?limit=1000`, `{"data": [{"id", "display_name", ...}],
//!   "has_more", ...}`.
//! - Gemini: `GET /v1beta/models?pageSize=1000`, `{"models": [{"name": "models/<id>",
//!   "displayName", "supportedGenerationMethods": [...]}], "nextPageToken"}`; only models that
//!   support `generateContent` are kept (embedding models cannot chat).
//!
//! One page is read, of the largest size the providers allow; a later page is not fetched.

use serde_json::Value;

use crate::config::EndpointKind;

/// The page size asked of Anthropic (`limit`) and Gemini (`pageSize`): their maximum.
pub const PAGE_SIZE: u32 = 1000;

/// One model of an upstream's list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ListedModel {
    /// The model name the upstream takes (`gpt-4o`, `claude-sonnet-4-5`, `gemini-2.5-flash`).
    pub id: String,
    /// Unix seconds when the upstream gives them (OpenAI's `created`), else 0.
    pub created: u64,
    /// A readable name when the upstream gives one.
    pub display_name: Option<String>,
}

/// The path and query of the list call, after the endpoint's base URL.
pub fn list_path(kind: EndpointKind) -> String {
    match kind {
        EndpointKind::OpenAi => "/models".to_owned(),
        EndpointKind::Anthropic => format!("/v1/models?limit={PAGE_SIZE}"),
        EndpointKind::Gemini => format!("/v1beta/models?pageSize={PAGE_SIZE}"),
    }
}

/// The models of a list reply of `kind`, in the upstream's order; `Err` says what is wrong
/// with the reply (entries without a name are skipped, not errors).
pub fn parse(kind: EndpointKind, body: &Value) -> Result<Vec<ListedModel>, String> {
    let text = |entry: &Value, key: &str| entry.get(key).and_then(Value::as_str).map(str::to_owned);
    match kind {
        EndpointKind::OpenAi | EndpointKind::Anthropic => {
            let data = body
                .get("data")
                .and_then(Value::as_array)
                .ok_or("the model list has no `data` array")?;
            Ok(data
                .iter()
                .filter_map(|entry| {
                    Some(ListedModel {
                        id: text(entry, "id")?,
                        created: entry.get("created").and_then(Value::as_u64).unwrap_or(0),
                        display_name: text(entry, "display_name"),
                    })
                })
                .collect())
        }
        EndpointKind::Gemini => {
            let models = body
                .get("models")
                .and_then(Value::as_array)
                .ok_or("the model list has no `models` array")?;
            Ok(models
                .iter()
                .filter(|entry| {
                    entry.get("supportedGenerationMethods").and_then(Value::as_array).is_none_or(
                        |methods| methods.iter().any(|m| m.as_str() == Some("generateContent")),
                    )
                })
                .filter_map(|entry| {
                    let name = text(entry, "name")?;
                    let id = name.strip_prefix("models/").unwrap_or(&name).to_owned();
                    Some(ListedModel { id, created: 0, display_name: text(entry, "displayName") })
                })
                .collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn ids(models: &[ListedModel]) -> Vec<&str> {
        models.iter().map(|m| m.id.as_str()).collect()
    }

    #[test]
    fn reads_each_providers_list() {
        let openai = json!({"object": "list", "data": [
            {"id": "gpt-4o", "object": "model", "created": 1715367049, "owned_by": "system"},
            {"object": "model"},
            {"id": "llava:13b", "object": "model"}]});
        let models = parse(EndpointKind::OpenAi, &openai).unwrap();
        assert_eq!(ids(&models), ["gpt-4o", "llava:13b"]);
        assert_eq!(models[0].created, 1715367049);

        let anthropic = json!({"data": [{"type": "model", "id": "claude-sonnet-4-5-20250929",
            "display_name": "Claude Sonnet 4.5", "created_at": "2025-09-29T00:00:00Z"}],
            "has_more": false, "first_id": "claude-sonnet-4-5-20250929"});
        let models = parse(EndpointKind::Anthropic, &anthropic).unwrap();
        assert_eq!(ids(&models), ["claude-sonnet-4-5-20250929"]);
        assert_eq!(models[0].display_name.as_deref(), Some("Claude Sonnet 4.5"));

        let gemini = json!({"models": [
            {"name": "models/gemini-2.5-flash", "displayName": "Gemini 2.5 Flash",
             "supportedGenerationMethods": ["generateContent", "countTokens"]},
            {"name": "models/text-embedding-004", "supportedGenerationMethods": ["embedContent"]},
            {"name": "models/gemini-old"}], "nextPageToken": "x"});
        let models = parse(EndpointKind::Gemini, &gemini).unwrap();
        assert_eq!(ids(&models), ["gemini-2.5-flash", "gemini-old"]);
        assert_eq!(models[0].display_name.as_deref(), Some("Gemini 2.5 Flash"));
    }

    #[test]
    fn other_shapes_are_errors() {
        assert!(parse(EndpointKind::OpenAi, &json!({"models": []})).is_err());
        assert!(parse(EndpointKind::Anthropic, &json!([])).is_err());
        assert!(parse(EndpointKind::Gemini, &json!({"data": []})).is_err());
        assert_eq!(parse(EndpointKind::OpenAi, &json!({"data": []})), Ok(vec![]));
    }

    #[test]
    fn list_paths() {
        assert_eq!(list_path(EndpointKind::OpenAi), "/models");
        assert_eq!(list_path(EndpointKind::Anthropic), "/v1/models?limit=1000");
        assert_eq!(list_path(EndpointKind::Gemini), "/v1beta/models?pageSize=1000");
    }
}
