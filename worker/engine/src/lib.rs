//! One end-to-end PDDL-ART run, the engine's single entry for every edge (the CLI, the
//! browser's worker): from a built-in task id or a demo's files, a provider spec, a method
//! and a config, to the finished run as values (the run record with its final files and
//! plan, and the demo it ran on).
//!
//! The edge supplies what the engine may not do itself: rendering frames ([`Renderer`]),
//! the model's transport (a `vlm::VlmClient`), the text of files a provider spec names, and
//! where progress goes ([`Progress`]). The edge keeps argument parsing, files, terminal output
//! and messages.
//!
//! Recording a built-in task's demonstration needs its expert plan, so this crate depends on
//! `grading` and `record`; what it hands the pipeline is the demo and the scenario only.
//!
//! **API boundary.** Values in, values out: no I/O, clock or threads.

mod error;
mod frames;
mod progress;
mod provider_spec;
mod providers;
mod run;
mod source;

pub use error::EngineError;
pub use frames::{Frames, Renderer};
pub use progress::{Progress, ProgressSink};
pub use provider_spec::{ProviderSpec, SpecError};
pub use providers::{Prepared, ProviderInputs, prepare_provider, scripted_fixtures};
pub use run::{RunOutput, RunRequest, check_request, parse_method, run};
pub use source::{Loaded, NO_FRAMES_NOTE, Source, load, record_task};
