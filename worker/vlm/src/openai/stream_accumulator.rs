//! Assembling a streamed (SSE) Chat Completions reply from its chunks.

use std::collections::BTreeMap;

use serde_json::Value;

use super::decode::decode_usage;
use super::{DEFAULT_PROVIDER, error_from_event, parse_arguments, stop_reason};
use crate::sse::{Field, LineTooLong, Lines, field};
use crate::{ChatResponse, Message, Part, Role, StopReason, Usage, VlmError};

/// A tool call being assembled from deltas.
#[derive(Debug, Default)]
struct PartialToolCall {
    id: String,
    name: String,
    arguments: String,
}

/// Builds a [`ChatResponse`] from the bytes of an SSE reply, fed in pieces of any size.
///
/// It joins text deltas, assembles tool calls from deltas by their `index` (id and name
/// from the first delta, arguments concatenated), keeps the last usage chunk, and counts the
/// reply finished on a `finish_reason` or `data: [DONE]`. An error event ends the stream
/// with its error. Bytes that end before a finish are [`VlmError::TruncatedStream`].
///
/// ```
/// let mut acc = vlm::openai::StreamAccumulator::new();
/// acc.feed(b"data: {\"choices\":[{\"index\":0,\"delta\":{\"content\":\"Hel\"}}]}\n\n").unwrap();
/// acc.feed(b"data: {\"choices\":[{\"index\":0,\"delta\":{\"content\":\"lo\"},\"finish_reason\":\"stop\"}]}\n\ndata: [DONE]\n\n").unwrap();
/// assert_eq!(acc.finish().unwrap().message.text(), "Hello");
/// ```
#[derive(Debug)]
pub struct StreamAccumulator {
    /// The stream cut into lines (no length limit: a reply is as long as the model makes it).
    lines: Lines,
    /// The data of the current event, while it is not yet a complete value.
    data: String,
    /// The current event's `event:` name.
    event: Option<String>,
    text: String,
    refusal: String,
    tool_calls: BTreeMap<u64, PartialToolCall>,
    finish_reason: Option<String>,
    done: bool,
    usage: Usage,
    model: String,
    provider: Option<String>,
}

impl Default for StreamAccumulator {
    fn default() -> StreamAccumulator {
        StreamAccumulator::new()
    }
}

/// Never made: the accumulator's lines have no limit.
impl From<LineTooLong> for VlmError {
    fn from(LineTooLong(max): LineTooLong) -> VlmError {
        VlmError::MalformedReply { detail: format!("a stream line is longer than {max} bytes") }
    }
}

impl StreamAccumulator {
    /// An empty accumulator.
    pub fn new() -> StreamAccumulator {
        StreamAccumulator {
            lines: Lines::new(usize::MAX),
            data: String::new(),
            event: None,
            text: String::new(),
            refusal: String::new(),
            tool_calls: BTreeMap::new(),
            finish_reason: None,
            done: false,
            usage: Usage::default(),
            model: String::new(),
            provider: None,
        }
    }

    /// Feeds bytes of the stream (any split, even inside a line or a UTF-8 character).
    pub fn feed(&mut self, bytes: &[u8]) -> Result<(), VlmError> {
        let mut lines = std::mem::replace(&mut self.lines, Lines::new(0));
        let fed = lines.feed(bytes, |line| self.feed_line_bytes(line));
        self.lines = lines;
        fed
    }

    /// Feeds one line of the stream (without its line break): `data: ...`, `event: ...`, a
    /// comment or a blank line.
    pub fn feed_line(&mut self, line: &str) -> Result<(), VlmError> {
        let line = line.strip_suffix('\r').unwrap_or(line);
        if self.done {
            return Ok(());
        }
        match field(line) {
            Field::Blank => self.end_event(),
            Field::Data(value) => {
                if !self.data.is_empty() {
                    self.data.push('\n');
                }
                self.data.push_str(value);
                self.try_dispatch()
            }
            Field::Event(value) => {
                self.event = Some(value.to_owned());
                Ok(())
            }
            Field::Comment | Field::Other => Ok(()),
        }
    }

    /// Whether the model has finished (a `finish_reason` or `[DONE]` arrived).
    pub fn is_finished(&self) -> bool {
        self.done || self.finish_reason.is_some()
    }

    /// Whether `[DONE]` arrived: nothing more will be read.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The text received so far.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The assembled response, or [`VlmError::TruncatedStream`] if the model had not finished.
    pub fn finish(mut self) -> Result<ChatResponse, VlmError> {
        // A last line without its line break is read if it is complete; if it is cut (not
        // UTF-8, or data that is not yet JSON), the stream was truncated.
        let line = self.lines.take_rest();
        if !line.is_empty() {
            match self.feed_line_bytes(&line) {
                Ok(()) | Err(VlmError::MalformedReply { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        if !self.is_finished() {
            return Err(VlmError::TruncatedStream);
        }
        let mut parts = Vec::new();
        if !self.text.is_empty() {
            parts.push(Part::Text(std::mem::take(&mut self.text)));
        } else if !self.refusal.is_empty() {
            parts.push(Part::Text(self.refusal.clone()));
        }
        for (call_idx, call) in std::mem::take(&mut self.tool_calls) {
            let id = if call.id.is_empty() { format!("call_{call_idx}") } else { call.id };
            let arguments = parse_arguments(&Value::String(call.arguments));
            parts.push(Part::ToolCall { id, name: call.name, arguments });
        }
        let has_tool_calls = parts.iter().any(|p| matches!(p, Part::ToolCall { .. }));
        let mut stop = stop_reason(self.finish_reason.as_deref(), has_tool_calls);
        if !self.refusal.is_empty() && stop == StopReason::EndTurn {
            stop = StopReason::ContentFilter;
        }
        Ok(ChatResponse {
            message: Message::new(Role::Assistant, parts),
            stop_reason: stop,
            usage: self.usage,
            provider: self.provider.unwrap_or_else(|| DEFAULT_PROVIDER.to_owned()),
            model: self.model,
            latency_ms: 0.0,
        })
    }

    fn feed_line_bytes(&mut self, line: &[u8]) -> Result<(), VlmError> {
        match std::str::from_utf8(line) {
            Ok(line) => self.feed_line(line),
            Err(_) => Err(VlmError::MalformedReply { detail: "a stream line is not UTF-8".into() }),
        }
    }

    /// Handles the current event's data if it is complete (`[DONE]` or a JSON value); a
    /// multi-line value waits for more lines or the blank line that ends the event.
    fn try_dispatch(&mut self) -> Result<(), VlmError> {
        if self.data.trim() == "[DONE]" {
            self.data.clear();
            self.done = true;
            return Ok(());
        }
        match serde_json::from_str::<Value>(&self.data) {
            Ok(value) => {
                self.data.clear();
                let is_error_event = self.event.take().is_some_and(|e| e == "error");
                self.chunk(&value, is_error_event)
            }
            Err(_) => Ok(()),
        }
    }

    /// Ends an event (a blank line): its data must have been complete.
    fn end_event(&mut self) -> Result<(), VlmError> {
        let is_error_event = self.event.take().is_some_and(|e| e == "error");
        if self.data.is_empty() {
            return Ok(());
        }
        let data = std::mem::take(&mut self.data);
        if is_error_event {
            return Err(error_from_event(&Value::String(data)));
        }
        let mut shown: String = data.chars().take(200).collect();
        if shown.len() < data.len() {
            shown.push('…');
        }
        Err(VlmError::MalformedReply { detail: format!("a stream event is not JSON: {shown}") })
    }

    /// Applies one chunk.
    fn chunk(&mut self, value: &Value, is_error_event: bool) -> Result<(), VlmError> {
        if is_error_event || value.get("error").is_some_and(|e| !e.is_null()) {
            return Err(error_from_event(value));
        }
        if let (true, Some(model)) =
            (self.model.is_empty(), value.get("model").and_then(Value::as_str))
        {
            self.model = model.to_owned();
        }
        if let Some(provider) = value.get("provider").and_then(Value::as_str) {
            self.provider = Some(provider.to_owned());
        }
        if let Some(usage) = value.get("usage").filter(|u| u.is_object()) {
            self.usage = decode_usage(Some(usage));
        }
        let Some(choices) = value.get("choices").and_then(Value::as_array) else {
            return Ok(());
        };
        for choice in choices {
            if choice.get("index").and_then(Value::as_u64).unwrap_or(0) != 0 {
                continue;
            }
            if let Some(delta) = choice.get("delta").or_else(|| choice.get("message")) {
                self.delta(delta);
            }
            if let Some(reason) = choice.get("finish_reason").and_then(Value::as_str) {
                self.finish_reason = Some(reason.to_owned());
            }
        }
        Ok(())
    }

    /// Applies the delta of the first choice.
    fn delta(&mut self, delta: &Value) {
        if let Some(text) = delta.get("content").and_then(Value::as_str) {
            self.text.push_str(text);
        }
        if let Some(text) = delta.get("refusal").and_then(Value::as_str) {
            self.refusal.push_str(text);
        }
        let Some(calls) = delta.get("tool_calls").and_then(Value::as_array) else {
            return;
        };
        for call in calls {
            let id = call.get("id").and_then(Value::as_str).filter(|id| !id.is_empty());
            let call_idx = match call.get("index").and_then(Value::as_u64) {
                Some(idx) => idx,
                // Without an index, a new id starts a new call; other deltas extend the last.
                None => {
                    let last = self.tool_calls.keys().next_back().copied();
                    match (last, id) {
                        (Some(last), Some(id))
                            if self.tool_calls.get(&last).is_some_and(|c| c.id != id) =>
                        {
                            last + 1
                        }
                        (Some(last), _) => last,
                        (None, _) => 0,
                    }
                }
            };
            let entry = self.tool_calls.entry(call_idx).or_default();
            if let (Some(id), true) = (id, entry.id.is_empty()) {
                entry.id = id.to_owned();
            }
            let function = call.get("function");
            let name = function.and_then(|f| f.get("name")).and_then(Value::as_str);
            if let Some(name) = name.filter(|name| entry.name != *name) {
                entry.name.push_str(name);
            }
            match function.and_then(|f| f.get("arguments")) {
                Some(Value::String(piece)) => entry.arguments.push_str(piece),
                Some(Value::Null) | None => {}
                Some(other) => entry.arguments = other.to_string(),
            }
        }
    }
}
