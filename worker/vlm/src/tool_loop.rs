//! The tool-call loop: ask, run the tools the model calls, send the results, until it stops.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::{ChatRequest, ChatResponse, Message, Part, Role, ToolSet, Usage, VlmClient, VlmError};

/// How a tool loop ended.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The model replied without calling tools: its last message is the answer.
    Finished,
    /// The model still called tools after `max_rounds` replies; those calls were not run.
    MaxRounds {
        /// The cap that was reached.
        max_rounds: usize,
        /// How many calls the last reply made that were not run.
        unanswered_calls: usize,
    },
}

/// A finished tool loop: the whole conversation and every reply.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Conversation {
    /// The request's messages, then each reply and the tool results sent after it.
    pub messages: Vec<Message>,
    /// Every reply, in order.
    pub responses: Vec<ChatResponse>,
    /// How the loop ended.
    pub outcome: Outcome,
    /// Tokens used by all replies.
    pub usage: Usage,
}

impl Conversation {
    /// The last reply, if any was made.
    pub fn last_response(&self) -> Option<&ChatResponse> {
        self.responses.last()
    }

    /// The text of the last reply (empty if none).
    pub fn final_text(&self) -> String {
        self.last_response().map(|r| r.message.text()).unwrap_or_default()
    }

    /// The number of tool calls that were run (including those answered with an error).
    pub fn n_tool_calls(&self) -> usize {
        self.messages
            .iter()
            .flat_map(|m| &m.parts)
            .filter(|p| matches!(p, Part::ToolResult { .. }))
            .count()
    }
}

/// Runs `request` through `client`, running the tools the model calls, for at most
/// `max_rounds` model calls.
///
/// After each reply with tool calls, the reply and one `Tool` message with a result for
/// every call (in order) are appended and the conversation is sent again. An unknown tool,
/// arguments that are not a JSON object (or were not valid JSON), and a tool's own error go
/// back to the model as `ToolResult { is_error: true }` with a message saying what was wrong,
/// so that it can correct itself. A reply without tool calls ends the loop
/// ([`Outcome::Finished`]). When the `max_rounds`-th reply still calls tools, those calls
/// are not run and the loop ends with [`Outcome::MaxRounds`] (with `max_rounds == 0` no
/// call is made). A failed exchange ends the loop with its error.
pub async fn run_tools<C: VlmClient + ?Sized>(
    client: &C,
    request: &ChatRequest,
    tools: &mut dyn ToolSet,
    max_rounds: usize,
) -> Result<Conversation, VlmError> {
    let mut req = request.clone();
    let mut responses: Vec<ChatResponse> = Vec::new();
    let mut usage = Usage::default();
    while responses.len() < max_rounds {
        let response = client.chat(&req).await?;
        usage = usage + response.usage;
        req.messages.push(response.message.clone());
        let n_calls = response.message.tool_calls().count();
        let results = if n_calls > 0 && responses.len() + 1 < max_rounds {
            run_calls(&response.message, tools)
        } else {
            Vec::new()
        };
        responses.push(response);
        if n_calls == 0 {
            return Ok(Conversation {
                messages: req.messages,
                responses,
                outcome: Outcome::Finished,
                usage,
            });
        }
        if !results.is_empty() {
            req.messages.push(Message::new(Role::Tool, results));
        }
    }
    let unanswered_calls = responses.last().map_or(0, |r| r.message.tool_calls().count());
    Ok(Conversation {
        messages: req.messages,
        responses,
        outcome: Outcome::MaxRounds { max_rounds, unanswered_calls },
        usage,
    })
}

/// The results of the tool calls in `message`, in order.
fn run_calls(message: &Message, tools: &mut dyn ToolSet) -> Vec<Part> {
    message
        .tool_calls()
        .map(|(id, name, arguments)| {
            let result = if !arguments.is_object() {
                Err(malformed_arguments_message(name, arguments))
            } else {
                match tools.call(name, arguments) {
                    Some(result) => result,
                    None => Err(unknown_tool_message(name, &tools.names())),
                }
            };
            match result {
                Ok(content) => {
                    Part::ToolResult { call_id: id.to_owned(), content, is_error: false }
                }
                Err(text) => Part::ToolResult {
                    call_id: id.to_owned(),
                    content: Value::String(text),
                    is_error: true,
                },
            }
        })
        .collect()
}

fn unknown_tool_message(name: &str, names: &[String]) -> String {
    let available = if names.is_empty() { "none".to_owned() } else { names.join(", ") };
    format!("unknown tool `{name}`; the available tools are: {available}")
}

fn malformed_arguments_message(name: &str, arguments: &Value) -> String {
    let shown = match arguments {
        Value::String(raw) => raw.clone(),
        other => other.to_string(),
    };
    let shown: String = shown.chars().take(500).collect();
    format!(
        "the arguments of `{name}` must be a JSON object matching its parameters schema; \
         received: {shown}"
    )
}
