//! `GeminiStream`: Gemini `streamGenerateContent?alt=sse` responses translated into OpenAI chunks.

use serde_json::{Value, json};

use crate::wire::completion::{ChunkBuilder, Usage};
use crate::wire::gemini::{candidate_parts, finish_reason, usage};
use crate::wire::stream_translator::{
    ModelNamer, StreamError, StreamTranslator, event_json, short,
};
use vlm::sse::SseEvent;

/// Each Gemini event is a partial `GenerateContentResponse`: its text parts become `content`
/// deltas, each `functionCall` one whole tool call, its `finishReason` the finish chunk; the
/// reply is complete once a finish reason (or a prompt block) arrived.
pub struct GeminiStream {
    chunks: ChunkBuilder,
    client_model: ModelNamer,
    include_usage: bool,
    seed: String,
    n_tools: usize,
    usage: Usage,
    started: bool,
    finished: bool,
}

impl GeminiStream {
    /// A translator; `fallback_seed` names tool calls when the upstream sends no `responseId`.
    pub fn new(
        client_model: impl Fn(Option<&str>) -> String + Send + 'static,
        created: u64,
        include_usage: bool,
        fallback_seed: String,
    ) -> Self {
        Self {
            chunks: ChunkBuilder { created, ..ChunkBuilder::default() },
            client_model: Box::new(client_model),
            include_usage,
            seed: fallback_seed,
            n_tools: 0,
            usage: Usage::default(),
            started: false,
            finished: false,
        }
    }
}

impl StreamTranslator for GeminiStream {
    fn on_event(&mut self, event: &SseEvent, out: &mut Vec<Value>) -> Result<(), StreamError> {
        if self.finished {
            return Ok(());
        }
        let data = event_json(event)?;
        if let Some(error) = data.get("error") {
            let message = error.get("message").and_then(Value::as_str).unwrap_or("unknown error");
            return Err(StreamError::Upstream(short(message, 500)));
        }
        if !data.is_object() {
            return Err(StreamError::Malformed("an event is not a response object".into()));
        }
        if !self.started {
            if let Some(id) = data.get("responseId").and_then(Value::as_str) {
                self.seed = id.to_owned();
            }
            self.chunks.id = format!("chatcmpl-{}", self.seed);
            self.chunks.model =
                (self.client_model)(data.get("modelVersion").and_then(Value::as_str));
            self.started = true;
            out.push(self.chunks.chunk(json!({ "role": "assistant", "content": "" }), None));
        }
        if let Some(metadata) = data.get("usageMetadata") {
            self.usage = usage(metadata);
        }
        let (text, calls) = candidate_parts(&data, &self.seed, &mut self.n_tools);
        if !text.is_empty() {
            out.push(self.chunks.chunk(json!({ "content": text }), None));
        }
        for (k, call) in calls.iter().enumerate() {
            let tool_idx = self.n_tools - calls.len() + k;
            out.push(self.chunks.chunk(
                json!({ "tool_calls": [{
                    "index": tool_idx,
                    "id": call.id,
                    "type": "function",
                    "function": { "name": call.name, "arguments": call.arguments },
                }]}),
                None,
            ));
        }
        let reason = data.pointer("/candidates/0/finishReason").and_then(Value::as_str);
        let blocked = data.get("candidates").is_none()
            && data.pointer("/promptFeedback/blockReason").is_some();
        if let Some(reason) = reason {
            out.push(self.chunks.chunk(json!({}), Some(finish_reason(reason, self.n_tools > 0))));
            self.finished = true;
        } else if blocked {
            out.push(self.chunks.chunk(json!({}), Some("content_filter")));
            self.finished = true;
        }
        Ok(())
    }

    fn on_end(&mut self, out: &mut Vec<Value>) -> Result<(), StreamError> {
        if !self.finished {
            return Err(StreamError::Truncated);
        }
        if self.include_usage {
            out.push(self.chunks.usage_chunk(self.usage));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(value: Value) -> SseEvent {
        SseEvent { event: String::new(), data: value.to_string() }
    }

    #[test]
    fn text_tool_calls_finish_and_usage() {
        let mut stream =
            GeminiStream::new(|m| format!("gemini/{}", m.unwrap_or("")), 5, true, "seed".into());
        let mut out = Vec::new();
        let events = [
            data(
                json!({"candidates": [{"content": {"role": "model", "parts": [{"text": "Hel"}]}}], "modelVersion": "g-1", "responseId": "r9"}),
            ),
            data(
                json!({"candidates": [{"content": {"role": "model", "parts": [{"text": "lo"}, {"functionCall": {"name": "near", "args": {"a": 1}}}]}}]}),
            ),
            data(
                json!({"candidates": [{"content": {"role": "model", "parts": []}, "finishReason": "STOP"}],
                "usageMetadata": {"promptTokenCount": 3, "candidatesTokenCount": 4}}),
            ),
        ];
        for e in &events {
            stream.on_event(e, &mut out).unwrap();
        }
        stream.on_end(&mut out).unwrap();
        let deltas: Vec<Value> = out.iter().map(|c| c["choices"][0].clone()).collect();
        assert_eq!(out[0]["id"], "chatcmpl-r9");
        assert_eq!(out[0]["model"], "gemini/g-1");
        assert_eq!(deltas[0]["delta"], json!({"role": "assistant", "content": ""}));
        assert_eq!(deltas[1]["delta"], json!({"content": "Hel"}));
        assert_eq!(deltas[2]["delta"], json!({"content": "lo"}));
        assert_eq!(
            deltas[3]["delta"],
            json!({"tool_calls": [{"index": 0, "id": "call_r9_0", "type": "function", "function": {"name": "near", "arguments": "{\"a\":1}"}}]})
        );
        assert_eq!(deltas[4]["finish_reason"], "tool_calls");
        assert_eq!(
            out[5]["usage"],
            json!({"prompt_tokens": 3, "completion_tokens": 4, "total_tokens": 7})
        );
    }

    #[test]
    fn truncation_and_errors() {
        let mut out = Vec::new();
        let mut stream = GeminiStream::new(|_| String::new(), 0, false, "s".into());
        stream
            .on_event(
                &data(json!({"candidates": [{"content": {"parts": [{"text": "a"}]}}]})),
                &mut out,
            )
            .unwrap();
        assert_eq!(stream.on_end(&mut out), Err(StreamError::Truncated));
        let mut stream = GeminiStream::new(|_| String::new(), 0, false, "s".into());
        assert_eq!(
            stream.on_event(&data(json!({"error": {"code": 503, "message": "busy"}})), &mut out),
            Err(StreamError::Upstream("busy".into()))
        );
        assert!(matches!(
            stream.on_event(&SseEvent { event: String::new(), data: "[1,2]".into() }, &mut out),
            Err(StreamError::Malformed(_))
        ));
    }
}
