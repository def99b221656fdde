//! What a run reports as it goes: recording and rendering the demonstration, the note when
//! it runs without frames, the start of the pipeline, and every pipeline event.

use pipeline::Event;

/// One piece of progress.
#[derive(Clone, Copy, Debug)]
pub enum Progress<'a> {
    /// The expert of a built-in task is being recorded.
    Recording {
        /// The task.
        task: &'a str,
        /// The style's seed.
        seed: u64,
    },
    /// Frames are being rendered: `done` of `total`.
    Rendering {
        /// Frames rendered so far.
        done: usize,
        /// Frames to render.
        total: usize,
    },
    /// Something the user should know that is not an error.
    Note(&'a str),
    /// The pipeline starts.
    Started {
        /// The provider's label (a scripted provider says it is test data).
        provider: &'a str,
        /// The method's name.
        method: &'a str,
    },
    /// A pipeline event.
    Event(&'a Event),
}

/// Receives progress as it happens.
#[cfg(not(target_arch = "wasm32"))]
pub type ProgressSink<'a> = &'a mut (dyn FnMut(Progress<'_>) + Send);
/// Receives progress as it happens.
#[cfg(target_arch = "wasm32")]
pub type ProgressSink<'a> = &'a mut dyn FnMut(Progress<'_>);
