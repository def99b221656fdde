//! The model exchanges of a live run, for the page: a transport that passes every request
//! on and posts what was sent (text, images, tool calls and results) and what came back
//! ([`FromWorker::Exchange`]). The run record keeps the questions and replies only.

use std::sync::atomic::{AtomicU64, Ordering};

use protocol::{Exchange, FromWorker, RunProgress, ShownMessage, ShownPart};
use vlm::{BoxFuture, ChatRequest, ChatResponse, Message, Part, VlmClient, VlmError};

use crate::session::Post;

/// How the progress line of a model call starts (the page keeps one such line, the latest).
pub const ASKING: &str = "Model calls: ";

/// A transport that shows the page each exchange of run `run`, and a progress line when
/// each call starts.
pub struct PostingClient {
    inner: Box<dyn VlmClient>,
    run: u64,
    post: Post,
    calls: AtomicU64,
}

impl PostingClient {
    /// `inner`, with each of its exchanges posted for `run`.
    pub fn new(inner: Box<dyn VlmClient>, run: u64, post: Post) -> PostingClient {
        PostingClient { inner, run, post, calls: AtomicU64::new(0) }
    }
}

impl VlmClient for PostingClient {
    fn chat<'a>(&'a self, req: &'a ChatRequest) -> BoxFuture<'a, Result<ChatResponse, VlmError>> {
        Box::pin(async move {
            let call = self.calls.fetch_add(1, Ordering::Relaxed) + 1;
            let text = format!("{ASKING}{call}, the latest asks: {}", stage_of(req));
            (self.post)(FromWorker::Progress {
                run: self.run,
                progress: RunProgress::Note { text },
            });
            let reply = self.inner.chat(req).await;
            (self.post)(FromWorker::Exchange {
                run: self.run,
                exchange: Box::new(shown(req, &reply)),
            });
            reply
        })
    }
}

/// The question a request asks, in words (`initial state`), from its prompt's stage.
fn stage_of(req: &ChatRequest) -> String {
    prompt_stage(req).map_or_else(|| "a question".to_owned(), |s| s.replace('_', " "))
}

/// The stage of a request's prompt: the id on its `pddl-art prompt: STAGE, version N` line
/// (not the system prompt's).
pub(crate) fn prompt_stage(req: &ChatRequest) -> Option<&str> {
    let texts = req.messages.iter().flat_map(|m| &m.parts).filter_map(|p| match p {
        Part::Text(text) => Some(text.as_str()),
        _ => None,
    });
    texts
        .flat_map(|t| t.split("pddl-art prompt: ").skip(1))
        .filter_map(|rest| rest.split([',', ' ']).next())
        .find(|stage| *stage != "system" && !stage.is_empty())
}

/// The exchange as the page shows it.
pub fn shown(req: &ChatRequest, reply: &Result<ChatResponse, VlmError>) -> Exchange {
    Exchange {
        system: req.system.clone(),
        messages: req.messages.iter().map(message).collect(),
        reply: match reply {
            Ok(response) => Ok(message(&response.message)),
            Err(e) => Err(e.to_string()),
        },
    }
}

fn message(m: &Message) -> ShownMessage {
    let role = serde_json::to_value(m.role)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default();
    let parts = m
        .parts
        .iter()
        .map(|p| match p {
            Part::Text(text) => ShownPart::Text { text: text.clone() },
            Part::Image { media_type, data } => {
                ShownPart::Image { media_type: media_type.mime().to_owned(), bytes: data.clone() }
            }
            Part::ToolCall { name, arguments, .. } => {
                ShownPart::ToolCall { name: name.clone(), arguments: arguments.to_string() }
            }
            Part::ToolResult { content, is_error, .. } => {
                ShownPart::ToolResult { content: content.to_string(), is_error: *is_error }
            }
        })
        .collect();
    ShownMessage { role, parts }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
#[allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
mod tests {
    use std::sync::{Arc, Mutex};

    use vlm::{ImageType, Role, ScriptedClient};

    use super::*;

    #[test]
    fn each_exchange_is_posted_with_its_images_and_reply() {
        let posted = Arc::new(Mutex::new(Vec::new()));
        let log = posted.clone();
        let post: Post = Arc::new(move |m| log.lock().unwrap().push(m));
        let inner = ScriptedClient::new(vec![
            Ok(ScriptedClient::text_response("(define (domain d))")),
            Err(VlmError::Timeout),
        ]);
        let client = PostingClient::new(Box::new(inner), 4, post);
        let mut req = ChatRequest::new("m").with_system("You write PDDL.");
        req.messages.push(Message::new(
            Role::User,
            vec![
                Part::text("<!-- pddl-art prompt: initial_state, version 1 -->\nDraft it."),
                Part::image(ImageType::Png, b"\x89PNG".to_vec()),
            ],
        ));
        let first = pipeline::run::ready::now(client.chat(&req)).expect("scripted: at once");
        assert!(first.is_ok());
        let second = pipeline::run::ready::now(client.chat(&req)).expect("scripted: at once");
        assert_eq!(second.unwrap_err(), VlmError::Timeout);
        let posted = posted.lock().unwrap();
        let [
            FromWorker::Progress { run: 4, progress: RunProgress::Note { text: asking } },
            FromWorker::Exchange { run: 4, exchange: one },
            FromWorker::Progress { run: 4, progress: RunProgress::Note { text: again } },
            FromWorker::Exchange { run: 4, exchange: two },
        ] = &posted[..]
        else {
            panic!("{posted:?}")
        };
        assert_eq!(asking, "Model calls: 1, the latest asks: initial state");
        assert_eq!(again, "Model calls: 2, the latest asks: initial state");
        assert_eq!(one.system.as_deref(), Some("You write PDDL."));
        assert_eq!(one.messages[0].role, "user");
        assert_eq!(
            one.messages[0].parts[1],
            ShownPart::Image { media_type: "image/png".into(), bytes: b"\x89PNG".to_vec() }
        );
        let reply = one.reply.as_ref().unwrap();
        assert_eq!(reply.role, "assistant");
        assert_eq!(reply.parts, [ShownPart::Text { text: "(define (domain d))".into() }]);
        assert!(two.reply.as_ref().is_err_and(|e| !e.is_empty()));
    }
}
