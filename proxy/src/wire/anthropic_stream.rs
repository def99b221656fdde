//! `AnthropicStream`: Anthropic Messages stream events translated into OpenAI chunks.

use std::collections::HashMap;

use serde_json::{Value, json};

use crate::wire::anthropic::{finish_reason, usage};
use crate::wire::completion::{ChunkBuilder, Usage};
use crate::wire::stream_translator::{
    ModelNamer, StreamError, StreamTranslator, event_json, short,
};
use vlm::sse::SseEvent;

/// Translates `message_start`, `content_block_start`/`_delta`/`_stop`, `message_delta`,
/// `message_stop`, `ping` and `error` events.
///
/// Text deltas become `content` deltas; a `tool_use` block becomes a tool call (id and name
/// first, then its `input_json_delta` pieces as `arguments`), numbered by its position among
/// the reply's tool calls; `message_delta` gives the finish reason; `message_stop` ends the
/// reply (with a usage chunk when asked). Thinking blocks are skipped.
pub struct AnthropicStream {
    chunks: ChunkBuilder,
    client_model: ModelNamer,
    include_usage: bool,
    tool_idx_of_block: HashMap<u64, usize>,
    n_tools: usize,
    usage: Usage,
    started: bool,
    stopped: bool,
}

impl AnthropicStream {
    /// A translator; `client_model` names the model for the client, `created` is Unix seconds.
    pub fn new(
        client_model: impl Fn(Option<&str>) -> String + Send + 'static,
        created: u64,
        include_usage: bool,
    ) -> Self {
        Self {
            chunks: ChunkBuilder { created, ..ChunkBuilder::default() },
            client_model: Box::new(client_model),
            include_usage,
            tool_idx_of_block: HashMap::new(),
            n_tools: 0,
            usage: Usage::default(),
            started: false,
            stopped: false,
        }
    }
}

impl StreamTranslator for AnthropicStream {
    fn on_event(&mut self, event: &SseEvent, out: &mut Vec<Value>) -> Result<(), StreamError> {
        if self.stopped || event.event == "ping" {
            return Ok(());
        }
        let data = event_json(event)?;
        let kind = data.get("type").and_then(Value::as_str).unwrap_or(event.event.as_str());
        if kind == "error" {
            let message =
                data.pointer("/error/message").and_then(Value::as_str).unwrap_or("unknown error");
            return Err(StreamError::Upstream(short(message, 500)));
        }
        if !self.started {
            if kind != "message_start" {
                return Err(StreamError::Malformed(format!(
                    "`{}` before message_start",
                    short(kind, 40)
                )));
            }
            let message = data.get("message").unwrap_or(&Value::Null);
            self.chunks.id = message.get("id").and_then(Value::as_str).unwrap_or("msg").to_owned();
            self.chunks.model = (self.client_model)(message.get("model").and_then(Value::as_str));
            if let Some(u) = message.get("usage") {
                self.usage = usage(u);
            }
            self.started = true;
            out.push(self.chunks.chunk(json!({ "role": "assistant", "content": "" }), None));
            return Ok(());
        }
        match kind {
            "content_block_start" => {
                let block = data.get("content_block").unwrap_or(&Value::Null);
                match block.get("type").and_then(Value::as_str) {
                    Some("text") => {
                        let text = block.get("text").and_then(Value::as_str).unwrap_or("");
                        if !text.is_empty() {
                            out.push(self.chunks.chunk(json!({ "content": text }), None));
                        }
                    }
                    Some("tool_use") => {
                        let block_idx = data.get("index").and_then(Value::as_u64).unwrap_or(0);
                        let tool_idx = self.n_tools;
                        self.n_tools += 1;
                        self.tool_idx_of_block.insert(block_idx, tool_idx);
                        // The input arrives as `input_json_delta` pieces; a non-empty start
                        // input (not sent today) would be lost otherwise.
                        let arguments = match block.get("input") {
                            Some(Value::Object(map)) if !map.is_empty() => {
                                Value::Object(map.clone()).to_string()
                            }
                            _ => String::new(),
                        };
                        out.push(self.chunks.chunk(
                            json!({ "tool_calls": [{
                                "index": tool_idx,
                                "id": block.get("id").and_then(Value::as_str).unwrap_or(""),
                                "type": "function",
                                "function": {
                                    "name": block.get("name").and_then(Value::as_str).unwrap_or(""),
                                    "arguments": arguments,
                                },
                            }]}),
                            None,
                        ));
                    }
                    _ => {}
                }
            }
            "content_block_delta" => {
                let delta = data.get("delta").unwrap_or(&Value::Null);
                match delta.get("type").and_then(Value::as_str) {
                    Some("text_delta") => {
                        let text = delta.get("text").and_then(Value::as_str).unwrap_or("");
                        out.push(self.chunks.chunk(json!({ "content": text }), None));
                    }
                    Some("input_json_delta") => {
                        let block_idx = data.get("index").and_then(Value::as_u64).unwrap_or(0);
                        let Some(&tool_idx) = self.tool_idx_of_block.get(&block_idx) else {
                            return Err(StreamError::Malformed(
                                "input_json_delta outside a tool_use block".into(),
                            ));
                        };
                        let piece = delta.get("partial_json").and_then(Value::as_str).unwrap_or("");
                        out.push(self.chunks.chunk(
                            json!({ "tool_calls": [{ "index": tool_idx, "function": { "arguments": piece } }] }),
                            None,
                        ));
                    }
                    _ => {}
                }
            }
            "message_delta" => {
                if let Some(output) = data.pointer("/usage/output_tokens").and_then(Value::as_u64) {
                    self.usage.completion_tokens = output;
                }
                if let Some(input) = data.pointer("/usage/input_tokens").and_then(Value::as_u64) {
                    let cached = |k: &str| data.pointer(k).and_then(Value::as_u64).unwrap_or(0);
                    self.usage.prompt_tokens = input
                        + cached("/usage/cache_creation_input_tokens")
                        + cached("/usage/cache_read_input_tokens");
                }
                let stop_reason = data.pointer("/delta/stop_reason").and_then(Value::as_str);
                out.push(self.chunks.chunk(json!({}), Some(finish_reason(stop_reason))));
            }
            "message_stop" => {
                self.stopped = true;
                if self.include_usage {
                    out.push(self.chunks.usage_chunk(self.usage));
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn is_complete(&self) -> bool {
        self.stopped
    }

    fn on_end(&mut self, _out: &mut Vec<Value>) -> Result<(), StreamError> {
        if self.stopped { Ok(()) } else { Err(StreamError::Truncated) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(name: &str, data: Value) -> SseEvent {
        SseEvent { event: name.into(), data: data.to_string() }
    }

    fn translate(events: &[SseEvent]) -> (Vec<Value>, Result<(), StreamError>) {
        let mut stream =
            AnthropicStream::new(|m| format!("anthropic/{}", m.unwrap_or("")), 7, true);
        let mut out = Vec::new();
        for e in events {
            if let Err(err) = stream.on_event(e, &mut out) {
                return (out, Err(err));
            }
        }
        let end = stream.on_end(&mut out);
        (out, end)
    }

    fn start() -> SseEvent {
        event(
            "message_start",
            json!({"type": "message_start", "message": {
            "id": "msg_1", "model": "claude-x", "usage": {"input_tokens": 12, "output_tokens": 1}}}),
        )
    }

    #[test]
    fn text_and_tool_calls() {
        let events = [
            start(),
            event("ping", json!({"type": "ping"})),
            event(
                "content_block_start",
                json!({"type": "content_block_start", "index": 0, "content_block": {"type": "text", "text": ""}}),
            ),
            event(
                "content_block_delta",
                json!({"type": "content_block_delta", "index": 0, "delta": {"type": "text_delta", "text": "Hi"}}),
            ),
            event("content_block_stop", json!({"type": "content_block_stop", "index": 0})),
            event(
                "content_block_start",
                json!({"type": "content_block_start", "index": 1, "content_block": {"type": "tool_use", "id": "toolu_1", "name": "near", "input": {}}}),
            ),
            event(
                "content_block_delta",
                json!({"type": "content_block_delta", "index": 1, "delta": {"type": "input_json_delta", "partial_json": "{\"a\":"}}),
            ),
            event(
                "content_block_delta",
                json!({"type": "content_block_delta", "index": 1, "delta": {"type": "input_json_delta", "partial_json": "1}"}}),
            ),
            event("content_block_stop", json!({"type": "content_block_stop", "index": 1})),
            event(
                "message_delta",
                json!({"type": "message_delta", "delta": {"stop_reason": "tool_use"}, "usage": {"output_tokens": 9}}),
            ),
            event("message_stop", json!({"type": "message_stop"})),
        ];
        let (out, end) = translate(&events);
        assert_eq!(end, Ok(()));
        let deltas: Vec<Value> = out.iter().map(|c| c["choices"][0].clone()).collect();
        assert_eq!(out[0]["id"], "msg_1");
        assert_eq!(out[0]["model"], "anthropic/claude-x");
        assert_eq!(out[0]["object"], "chat.completion.chunk");
        assert_eq!(deltas[0]["delta"], json!({"role": "assistant", "content": ""}));
        assert_eq!(deltas[1]["delta"], json!({"content": "Hi"}));
        assert_eq!(
            deltas[2]["delta"],
            json!({"tool_calls": [{"index": 0, "id": "toolu_1", "type": "function", "function": {"name": "near", "arguments": ""}}]})
        );
        assert_eq!(
            deltas[3]["delta"],
            json!({"tool_calls": [{"index": 0, "function": {"arguments": "{\"a\":"}}]})
        );
        assert_eq!(
            deltas[4]["delta"],
            json!({"tool_calls": [{"index": 0, "function": {"arguments": "1}"}}]})
        );
        assert_eq!(deltas[5]["finish_reason"], "tool_calls");
        assert_eq!(out[6]["choices"], json!([]));
        assert_eq!(
            out[6]["usage"],
            json!({"prompt_tokens": 12, "completion_tokens": 9, "total_tokens": 21})
        );
        assert_eq!(out.len(), 7);
    }

    #[test]
    fn truncation_errors_and_garbage() {
        let (_, end) = translate(&[
            start(),
            event(
                "content_block_delta",
                json!({"type": "content_block_delta", "index": 0, "delta": {"type": "text_delta", "text": "Hi"}}),
            ),
        ]);
        assert_eq!(end, Err(StreamError::Truncated));
        let (_, end) = translate(&[
            start(),
            event(
                "error",
                json!({"type": "error", "error": {"type": "overloaded_error", "message": "Overloaded"}}),
            ),
        ]);
        assert_eq!(end, Err(StreamError::Upstream("Overloaded".into())));
        let (_, end) =
            translate(&[SseEvent { event: "message_start".into(), data: "{not json".into() }]);
        assert!(matches!(end, Err(StreamError::Malformed(_))));
        let (_, end) =
            translate(&[event("content_block_delta", json!({"type": "content_block_delta"}))]);
        assert!(matches!(end, Err(StreamError::Malformed(_))));
    }
}
