//! The run: the provider's inputs checked, the demonstration loaded (or recorded), the
//! provider built, Algorithm 1 run with progress, and the outputs returned as values.

use std::sync::Arc;

use pipeline::{CancelToken, Config, Event, Input, Method, Pause, PddlPair, RunRecord, TaskText};

use crate::error::EngineError;
use crate::frames::{Frames, Renderer};
use crate::progress::{Progress, ProgressSink};
use crate::provider_spec::ProviderSpec;
use crate::providers::{ProviderInputs, prepare_provider};
use crate::source::{Loaded, Source, load};

/// What to run.
#[derive(Clone, Debug)]
pub struct RunRequest {
    /// Where the demonstration comes from.
    pub source: Source,
    /// Who answers.
    pub provider: ProviderSpec,
    /// The method, correction rounds and concurrency.
    pub config: Config,
    /// Seeds the simulated mistakes.
    pub seed: u64,
    /// The user's own draft, checked and corrected instead of a generated one.
    pub start_from: Option<PddlPair>,
}

/// A finished run.
pub struct RunOutput {
    /// The run record: every event and the result (final files, plan, what did not run).
    pub record: RunRecord,
    /// The demonstration the run used.
    pub loaded: Loaded,
}

/// The method `name` names (as `--method` and the page's picker give it), or a usage error
/// listing the methods.
pub fn parse_method(name: &str) -> Result<Method, EngineError> {
    Method::parse(name).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        EngineError::Usage(format!("no method `{name}` (methods: {})", names.join(", ")))
    })
}

/// Checks, before any work is done, that `method` can run with `provider` (and with the
/// user's own draft, if `start_from`).
pub fn check_request(
    method: Method,
    provider: &ProviderSpec,
    start_from: bool,
) -> Result<(), EngineError> {
    if method == Method::Nl2Plan && start_from {
        return Err(EngineError::Usage(
            "--start-from checks your draft with PDDL-ART's stages; NL2PLAN builds its own files (use --method pddl-art or stage1)".into(),
        ));
    }
    if method == Method::Nl2Plan && provider.is_builtin() {
        return Err(EngineError::Usage(pipeline::providers::builtin::NL2PLAN_DECLINED.into()));
    }
    Ok(())
}

/// Runs `request`: checks it, reads the provider's `inputs`, loads its demonstration
/// (recording a task with `renderer`'s frames), builds the provider, and runs Algorithm 1,
/// reporting progress to `progress`. Execution frames are rendered with `renderer` when the
/// provider looks at images. `pause` is the host's turn (`pipeline::NoPause` natively),
/// awaited between the recording's steps and at the pipeline's yield points; a run
/// `cancel`led meanwhile stops there.
pub async fn run(
    request: &RunRequest,
    renderer: Option<Arc<dyn Renderer + '_>>,
    inputs: ProviderInputs,
    progress: ProgressSink<'_>,
    cancel: &CancelToken,
    pause: &dyn Pause,
) -> Result<RunOutput, EngineError> {
    check_request(request.config.method, &request.provider, request.start_from.is_some())?;
    let prepared = prepare_provider(&request.provider, request.seed, inputs)?;
    let images = request.provider.needs_images();
    let source = &request.source;
    let loaded = load(source, renderer.as_deref(), images, &mut *progress, pause, cancel).await?;
    if request.provider.reads_annotations() && loaded.annotations.is_empty() {
        return Err(EngineError::Usage(
            "this provider (the oracle) reads the demo's annotated action segments (`source.steps`), which this demo does not have: use `builtin`, which finds the steps itself, or a model provider".into(),
        ));
    }
    let provider = prepared.build(&loaded.annotations);
    let record = {
        let demo = &loaded.demo;
        let frames = Frames {
            demo,
            scene: loaded.scenario.as_ref().map(|s| &s.scene),
            renderer: if images { renderer } else { None },
        };
        let input = Input {
            task: TaskText::of_demo(demo),
            demo,
            scenario: loaded.scenario.as_ref(),
            start_from: request.start_from.clone(),
        };
        let label = provider.label();
        let method = request.config.method;
        progress(Progress::Started { provider: &label, method: method.name() });
        let mut sink = |e: &Event| progress(Progress::Event(e));
        let config = &request.config;
        pipeline::run_pausing(&input, provider.as_ref(), &frames, config, cancel, pause, &mut sink)
            .await
    };
    Ok(RunOutput { record, loaded })
}
