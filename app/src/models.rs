//! The models the proxy offers, for the provider picker: `GET /v1/models` read into options
//! beside the offline providers, and the endpoints whose list failed, in words.

use serde_json::Value;

/// One model the picker offers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Offered {
    /// The provider spec the worker runs (`anthropic/claude-sonnet-4-5`).
    pub id: String,
    /// What the picker shows.
    pub label: String,
}

/// What the proxy's model list gives the picker.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Catalog {
    /// The models, in the proxy's order.
    pub models: Vec<Offered>,
    /// Why some endpoint offers nothing, or why there is no list at all.
    pub notes: Vec<String>,
}

/// The most models offered (a proxy in front of a large gateway lists thousands).
const MAX_OFFERED: usize = 500;

/// Reads `GET /v1/models`'s body: OpenAI's list shape, with the proxy's `errors` beside it.
/// Ids that could not be run as a provider spec (no `endpoint/model`, blanks, the offline
/// providers' names) are left out.
pub fn read(body: &str) -> Catalog {
    let value: Value = match serde_json::from_str(body) {
        Ok(value) => value,
        Err(e) => {
            return Catalog {
                models: Vec::new(),
                notes: vec![format!("the proxy's model list is not JSON: {e}")],
            };
        }
    };
    let mut catalog = Catalog::default();
    for entry in value["data"].as_array().into_iter().flatten() {
        let Some(id) = entry["id"].as_str().map(str::trim) else { continue };
        let usable = id.split_once('/').is_some_and(|(endpoint, model)| {
            !endpoint.is_empty() && !model.is_empty() && !model.contains('*')
        }) && !id.chars().any(char::is_whitespace);
        if !usable || catalog.models.iter().any(|m| m.id == id) {
            continue;
        }
        if catalog.models.len() == MAX_OFFERED {
            catalog.notes.push(format!("only the first {MAX_OFFERED} models are offered"));
            break;
        }
        let label = match entry["display_name"].as_str().map(str::trim) {
            Some(name) if !name.is_empty() && name != id => format!("{id} ({name})"),
            _ => id.to_owned(),
        };
        catalog.models.push(Offered { id: id.to_owned(), label });
    }
    for error in value["errors"].as_array().into_iter().flatten() {
        let endpoint = error["endpoint"].as_str().unwrap_or("an endpoint");
        let message = error["message"].as_str().unwrap_or("its model list failed");
        catalog.notes.push(format!("{endpoint}: {message}"));
    }
    catalog
}

/// The proxy's model list, from the page.
#[cfg(target_arch = "wasm32")]
pub mod browser {
    use wasm_bindgen::JsCast;
    use wasm_bindgen_futures::JsFuture;
    use web_sys::{Request, Response};

    use super::{Catalog, read};
    use crate::link::describe;

    /// `GET /v1/models` of the proxy that served the page; its notes say why when there is
    /// no list (a page served by another server has no proxy behind it).
    pub async fn fetch() -> Catalog {
        match body().await {
            Ok(body) => read(&body),
            Err(e) => Catalog { models: Vec::new(), notes: vec![e] },
        }
    }

    async fn body() -> Result<String, String> {
        let window = web_sys::window().ok_or("no window")?;
        let request = Request::new_with_str("/v1/models").map_err(|e| describe(&e))?;
        let response = JsFuture::from(window.fetch_with_request(&request))
            .await
            .map_err(|e| format!("the proxy cannot be reached for its models: {}", describe(&e)))?;
        let response: Response = response.unchecked_into();
        let status = response.status();
        let text = JsFuture::from(response.text().map_err(|e| describe(&e))?)
            .await
            .map_err(|e| describe(&e))?
            .as_string()
            .unwrap_or_default();
        if status != 200 {
            let shown: String = text.chars().take(200).collect();
            return Err(format!("the proxy's model list answered {status}: {shown}"));
        }
        Ok(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runnable_ids_are_offered_and_failures_said() {
        let body = r#"{"object": "list", "data": [
            {"id": "anthropic/claude-sonnet-4-5", "display_name": "Claude Sonnet 4.5"},
            {"id": "openai/gpt-4o", "display_name": "openai/gpt-4o"},
            {"id": "openai/gpt-4o"},
            {"id": "openai/*"},
            {"id": "builtin"},
            {"id": "ollama/"},
            {"id": "a b/c"},
            {"object": "model"}
        ], "errors": [{"endpoint": "gemini", "code": "upstream_error", "message": "401: bad key"}]}"#;
        let catalog = read(body);
        let ids: Vec<&str> = catalog.models.iter().map(|m| m.id.as_str()).collect();
        assert_eq!(ids, ["anthropic/claude-sonnet-4-5", "openai/gpt-4o"]);
        assert_eq!(catalog.models[0].label, "anthropic/claude-sonnet-4-5 (Claude Sonnet 4.5)");
        assert_eq!(catalog.models[1].label, "openai/gpt-4o");
        assert_eq!(catalog.notes, ["gemini: 401: bad key"]);
    }

    #[test]
    fn garbage_and_huge_lists_are_bounded_and_said() {
        assert!(read("<html>").notes[0].starts_with("the proxy's model list is not JSON"));
        assert_eq!(read("[]"), Catalog::default());
        let many: Vec<String> =
            (0..MAX_OFFERED + 5).map(|k| format!(r#"{{"id": "e/m{k}"}}"#)).collect();
        let catalog = read(&format!(r#"{{"data": [{}]}}"#, many.join(",")));
        assert_eq!(catalog.models.len(), MAX_OFFERED);
        assert_eq!(catalog.notes.len(), 1);
    }
}
