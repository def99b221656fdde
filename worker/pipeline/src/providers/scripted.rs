//! Scripted replies: test data, one reply per question in order, each checked against the
//! stage it was written for. Its label says it is test data, and so does every record it
//! appears in.

use std::sync::Mutex;

use vlm::{BoxFuture, ToolSet};

use crate::providers::{Context, Provider, ProviderError, Reply};
use crate::question::Question;

/// The label every output shows for scripted replies.
pub const SCRIPTED_LABEL: &str = "scripted fixtures (test data, not a model)";

/// Serves fixture replies in order.
pub struct ScriptedProvider {
    replies: Mutex<std::collections::VecDeque<(String, String)>>,
}

impl ScriptedProvider {
    /// Replies as `(stage, text)` pairs: the stage names the question each answers
    /// (`generate`, `correct`, `initial_state`, `plan_semantics`, `evaluate_predicates`).
    pub fn new(replies: Vec<(&str, String)>) -> ScriptedProvider {
        ScriptedProvider {
            replies: Mutex::new(replies.into_iter().map(|(s, t)| (s.to_string(), t)).collect()),
        }
    }

    /// How many replies are left.
    pub fn remaining(&self) -> usize {
        self.replies.lock().map_or(0, |r| r.len())
    }
}

impl Provider for ScriptedProvider {
    fn label(&self) -> String {
        SCRIPTED_LABEL.into()
    }

    fn ask<'a>(
        &'a self,
        question: &'a Question,
        _tools: &'a mut dyn ToolSet,
        _context: Context<'a>,
    ) -> BoxFuture<'a, Result<Reply, ProviderError>> {
        let stage = question.kind();
        let next = self.replies.lock().ok().and_then(|mut r| r.pop_front());
        let result = match next {
            None => Err(ProviderError::Exhausted { stage: stage.into() }),
            Some((s, text)) if s == stage => Ok(Reply { text, ..Reply::default() }),
            Some((s, _)) => Err(ProviderError::Unsupported(format!(
                "the script's next reply is for `{s}`, but the pipeline asked a `{stage}` question"
            ))),
        };
        Box::pin(async move { result })
    }
}
