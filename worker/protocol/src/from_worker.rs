//! What the worker tells the page.

use serde::{Deserialize, Serialize};

/// A message from the worker to the page.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FromWorker {
    /// The hello matched: the worker is ready.
    Ready {
        /// The worker's protocol version.
        protocol: u32,
        /// The worker's build id.
        build: String,
        /// The engine's version (what share links name).
        engine_version: String,
    },
    /// The hello did not match (or came second): nothing else will be answered.
    Refused {
        /// Why, in words for the page to show.
        reason: String,
    },
    /// The built-in tasks.
    Tasks {
        /// Each task.
        tasks: Vec<TaskSummary>,
    },
    /// Progress of a run before and around the pipeline.
    Progress {
        /// The run.
        run: u64,
        /// What happens.
        progress: RunProgress,
    },
    /// A pipeline event, in the run record's JSON form.
    Event {
        /// The run.
        run: u64,
        /// The event.
        event: serde_json::Value,
    },
    /// The run finished (passed, corrected or failed: the record says which).
    Finished {
        /// The run.
        run: u64,
        /// The run record, as `pddl-art run` writes it.
        record: serde_json::Value,
    },
    /// What the 3D view draws of a run: the demonstration and the final plan's execution,
    /// sent after the run's record ([`FromWorker::Finished`]).
    Tracks {
        /// The run.
        run: u64,
        /// The tracks and the plan's steps on them.
        tracks: Box<crate::Tracks>,
    },
    /// The run could not be done (bad input, a provider that cannot run, a cancelled run).
    Failed {
        /// The run.
        run: u64,
        /// What kind of failure (the CLI's exit-code families).
        kind: FailureKind,
        /// The message, as the CLI prints it.
        message: String,
    },
    /// A model exchange of a run, as it happened (live runs only).
    Exchange {
        /// The run.
        run: u64,
        /// What was sent and what came back.
        exchange: Box<crate::Exchange>,
    },
    /// Render this picture and answer [`crate::ToWorker::Rendered`] with `request`: a frame a
    /// model is shown (the worker has no GPU; the page's renderer draws it).
    Render {
        /// The run it is for.
        run: u64,
        /// The request's id.
        request: u64,
        /// What to draw.
        scene: Box<scene::Scene>,
    },
    /// A message the worker could not read.
    Unreadable {
        /// What was wrong and where.
        error: String,
    },
}

/// Progress outside the pipeline's own events.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunProgress {
    /// The expert of a built-in task is being recorded.
    Recording {
        /// The task.
        task: String,
        /// The style's seed.
        seed: u64,
    },
    /// Frames are being rendered.
    Rendering {
        /// Frames done.
        done: usize,
        /// Frames to render.
        total: usize,
    },
    /// Something the user should know that is not an error.
    Note {
        /// The note.
        text: String,
    },
    /// The pipeline starts.
    Started {
        /// The provider's label (a scripted provider says it is test data).
        provider: String,
        /// The method.
        method: String,
    },
}

/// Why a run could not be done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// The request cannot run as asked (a method the provider declines, an unknown task).
    Usage,
    /// The demonstration is malformed (its defects are in the message, with file, line and
    /// JSON path).
    Demo,
    /// The provider failed (a model's error, a transport error).
    Provider,
    /// Frames could not be rendered.
    Render,
    /// The run was cancelled.
    Cancelled,
    /// Anything else.
    Internal,
}

/// A built-in task, for the page's picker (what the robot is told, never how it is graded).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TaskSummary {
    /// The id (`check-oil`).
    pub id: String,
    /// Its name in words.
    pub name: String,
    /// What the task is, in a sentence.
    pub summary: String,
    /// Easy, medium or hard (as in the paper).
    pub difficulty: String,
}
