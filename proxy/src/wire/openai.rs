//! `OpenAiStream` and the OpenAI pass-through: the body goes upstream with only `model` renamed.

use serde_json::Value;

use crate::wire::stream_translator::{ModelNamer, StreamError, StreamTranslator, event_json};
use vlm::sse::SseEvent;

/// The upstream request body: the client's own, with `model` set to the upstream name.
pub fn request_body(mut body: Value, upstream_model: &str) -> Value {
    body["model"] = Value::from(upstream_model);
    body
}

/// Checks an upstream completion and renames its model with `rename` (which prefixes the
/// endpoint name); everything else passes through.
pub fn completion(
    mut body: Value,
    rename: impl Fn(Option<&str>) -> String,
) -> Result<Value, String> {
    if !body.get("choices").is_some_and(Value::is_array) {
        return Err("the reply has no `choices` list".to_owned());
    }
    let model = rename(body.get("model").and_then(Value::as_str));
    body["model"] = Value::from(model);
    Ok(body)
}

/// Passes OpenAI chunks through with the model renamed, watching for the end.
///
/// The stream is complete once `data: [DONE]` or a chunk with a `finish_reason` arrived
/// (some compatible servers omit `[DONE]`); the proxy writes its own `[DONE]`.
pub struct OpenAiStream {
    client_model: ModelNamer,
    done: bool,
    finished: bool,
}

impl OpenAiStream {
    /// A pass-through stream; `client_model` renames each chunk's model.
    pub fn new(client_model: impl Fn(Option<&str>) -> String + Send + 'static) -> Self {
        Self { client_model: Box::new(client_model), done: false, finished: false }
    }
}

impl StreamTranslator for OpenAiStream {
    fn on_event(&mut self, event: &SseEvent, out: &mut Vec<Value>) -> Result<(), StreamError> {
        if self.done {
            return Ok(());
        }
        if event.data.trim() == "[DONE]" {
            self.done = true;
            return Ok(());
        }
        let mut chunk = event_json(event)?;
        if let Some(error) = chunk.get("error") {
            let message = error.get("message").and_then(Value::as_str).unwrap_or("unknown error");
            return Err(StreamError::Upstream(message.chars().take(500).collect()));
        }
        let Some(choices) = chunk.get("choices").and_then(Value::as_array) else {
            return Err(StreamError::Malformed("a chunk has no `choices` list".to_owned()));
        };
        if choices.iter().any(|c| c.get("finish_reason").is_some_and(|f| !f.is_null())) {
            self.finished = true;
        }
        let model = (self.client_model)(chunk.get("model").and_then(Value::as_str));
        chunk["model"] = Value::from(model);
        out.push(chunk);
        Ok(())
    }

    fn is_complete(&self) -> bool {
        self.done
    }

    fn on_end(&mut self, _out: &mut Vec<Value>) -> Result<(), StreamError> {
        if self.done || self.finished { Ok(()) } else { Err(StreamError::Truncated) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn data(text: &str) -> SseEvent {
        SseEvent { event: String::new(), data: text.into() }
    }

    #[test]
    fn renames_and_detects_the_end() {
        let mut stream = OpenAiStream::new(|m| format!("openai/{}", m.unwrap_or("?")));
        let mut out = Vec::new();
        stream
            .on_event(
                &data(r#"{"model":"gpt-x","choices":[{"delta":{"content":"hi"}}]}"#),
                &mut out,
            )
            .unwrap();
        assert_eq!(out[0]["model"], "openai/gpt-x");
        assert_eq!(stream.on_end(&mut out), Err(StreamError::Truncated));
        stream.on_event(&data("[DONE]"), &mut out).unwrap();
        assert_eq!(stream.on_end(&mut out), Ok(()));
    }

    #[test]
    fn errors_and_garbage() {
        let mut out = Vec::new();
        let mut stream = OpenAiStream::new(|_| String::new());
        assert!(matches!(
            stream.on_event(&data("<html>"), &mut out),
            Err(StreamError::Malformed(_))
        ));
        assert_eq!(
            stream.on_event(&data(r#"{"error":{"message":"overloaded"}}"#), &mut out),
            Err(StreamError::Upstream("overloaded".into()))
        );
        assert!(completion(json!({"nope": 1}), |_| String::new()).is_err());
        let body =
            completion(json!({"model": "m", "choices": []}), |m| format!("x/{}", m.unwrap_or("")))
                .unwrap();
        assert_eq!(body["model"], "x/m");
    }
}
