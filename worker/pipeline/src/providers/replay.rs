//! Replaying a run record: the recorded replies served back in order, each only for the
//! question it answered (a different question is an error naming the divergence). Re-running
//! the pipeline on a replay reproduces the record byte for byte.

use std::sync::Mutex;

use vlm::{BoxFuture, ToolSet};

use crate::providers::{Context, Provider, ProviderError, Reply};
use crate::question::Question;
use crate::run::event::Event;
use crate::run::record::RunRecord;

/// Serves a record's replies.
pub struct ReplayProvider {
    label: String,
    exchanges: Mutex<std::collections::VecDeque<(Question, Result<Reply, ProviderError>)>>,
}

impl ReplayProvider {
    /// The replies of `record`, labelled as the original provider.
    pub fn new(record: &RunRecord) -> ReplayProvider {
        let exchanges = record
            .events
            .iter()
            .filter_map(|e| match e {
                Event::Asked { question, reply } => Some((question.clone(), reply.clone())),
                _ => None,
            })
            .collect();
        ReplayProvider { label: record.provider.clone(), exchanges: Mutex::new(exchanges) }
    }
}

impl Provider for ReplayProvider {
    fn label(&self) -> String {
        self.label.clone()
    }

    fn ask<'a>(
        &'a self,
        question: &'a Question,
        _tools: &'a mut dyn ToolSet,
        _context: Context<'a>,
    ) -> BoxFuture<'a, Result<Reply, ProviderError>> {
        let next = self.exchanges.lock().ok().and_then(|mut r| r.pop_front());
        let result = match next {
            None => Err(ProviderError::Exhausted { stage: question.kind().into() }),
            Some((q, reply)) if &q == question => reply,
            Some((q, _)) => Err(ProviderError::Unsupported(format!(
                "the replay diverged: the record's next question is a `{}` question, and this one differs from it",
                q.kind()
            ))),
        };
        Box::pin(async move { result })
    }
}
