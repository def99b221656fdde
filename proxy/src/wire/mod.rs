//! Wire formats: OpenAI's (what clients speak) and the translations to Anthropic and Gemini.

pub mod anthropic;
pub mod anthropic_stream;
pub mod chat_request;
pub mod completion;
pub mod gemini;
pub mod gemini_stream;
pub mod model_list;
pub mod openai;
pub mod stream_translator;
pub mod turns;

use serde_json::Value;

use crate::config::EndpointKind;
use crate::model_route::ModelRoute;
use crate::wire::stream_translator::StreamTranslator;

/// A function naming the model for the client (`endpoint/reported-or-requested-name`).
fn client_model_fn(route: &ModelRoute) -> impl Fn(Option<&str>) -> String + Send + 'static {
    let name = route.endpoint.name.clone();
    let requested = route.upstream_model.clone();
    move |reported| format!("{name}/{}", reported.unwrap_or(&requested))
}

/// Translates a non-streaming upstream reply into an OpenAI `chat.completion`.
/// `created` is Unix seconds; `seed` names Gemini tool calls when the reply has no id.
pub fn translate_completion(
    route: &ModelRoute,
    body: Value,
    created: u64,
    seed: &str,
) -> Result<Value, String> {
    let client_model = client_model_fn(route);
    match route.endpoint.kind {
        EndpointKind::OpenAi => openai::completion(body, client_model),
        EndpointKind::Anthropic => {
            anthropic::completion(&body, client_model, created).map(|c| c.to_json())
        }
        EndpointKind::Gemini => {
            gemini::completion(&body, client_model, created, seed).map(|c| c.to_json())
        }
    }
}

/// The stream translator for a route.
pub fn stream_translator(
    route: &ModelRoute,
    include_usage: bool,
    created: u64,
    seed: String,
) -> Box<dyn StreamTranslator> {
    let client_model = client_model_fn(route);
    match route.endpoint.kind {
        EndpointKind::OpenAi => Box::new(openai::OpenAiStream::new(client_model)),
        EndpointKind::Anthropic => {
            Box::new(anthropic_stream::AnthropicStream::new(client_model, created, include_usage))
        }
        EndpointKind::Gemini => {
            Box::new(gemini_stream::GeminiStream::new(client_model, created, include_usage, seed))
        }
    }
}

/// The provider's own error message from an error body: `error.message` in OpenAI's,
/// Anthropic's and Gemini's shapes (Gemini sometimes wraps it in a list). Nothing else of the
/// body is kept, and of the message only its first line (a local server may put a stack
/// trace after it), cut to 300 characters.
pub fn error_message(body: &[u8]) -> Option<String> {
    let value: Value = serde_json::from_slice(body).ok()?;
    let error = match &value {
        Value::Array(items) => items.first()?.get("error")?,
        other => other.get("error")?,
    };
    let message = error.get("message").and_then(Value::as_str).or_else(|| error.as_str())?;
    let first_line = message.lines().map(str::trim).find(|l| !l.is_empty())?;
    Some(first_line.chars().take(300).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_messages_of_each_provider() {
        let cases = [
            (
                r#"{"error":{"message":"bad model","type":"invalid_request_error"}}"#,
                Some("bad model"),
            ),
            (
                r#"{"type":"error","error":{"type":"overloaded_error","message":"Overloaded"}}"#,
                Some("Overloaded"),
            ),
            (
                r#"[{"error":{"code":429,"message":"Quota","status":"RESOURCE_EXHAUSTED"}}]"#,
                Some("Quota"),
            ),
            (r#"{"error":"plain"}"#, Some("plain")),
            (
                r#"{"error":{"message":"model crashed\nTraceback (most recent call last):\n  File \"/srv/x.py\""}}"#,
                Some("model crashed"),
            ),
            ("<html>stack trace</html>", None),
        ];
        for (body, expected) in cases {
            assert_eq!(error_message(body.as_bytes()).as_deref(), expected, "{body}");
        }
    }
}
