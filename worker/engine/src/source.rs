//! Where a run's demonstration comes from: a built-in task, recorded here with a seed and a
//! style (frames rendered by the edge), or the files of a demo the user brings.

use demo::{Annotations, Demo, DemoFile, Files};
use grading::Task;
use pipeline::{CancelToken, NoPause, Pause};
use record::{Recording, Style};

use crate::error::EngineError;
use crate::frames::Renderer;
use crate::progress::{Progress, ProgressSink};

/// The source of a run's demonstration.
#[derive(Clone, Debug)]
pub enum Source {
    /// A built-in task, its expert recorded with `seed` in the style `style` (`human`,
    /// `exact`), frames every `1 / fps` seconds and at keyframes.
    Task {
        /// The task's id (or its number).
        id: String,
        /// The style's seed.
        seed: u64,
        /// The style's name.
        style: String,
        /// Frames per second, in (0, 30].
        fps: f64,
    },
    /// A demo's files (a folder's, or an unzipped archive's).
    Files(Files),
}

/// A demonstration ready to run on.
pub struct Loaded {
    /// The demo.
    pub demo: Demo,
    /// Its annotated action segments (grading data: only the built-in provider reads them).
    pub annotations: Annotations,
    /// The scenario to execute plans in, when the demo's scene is built in.
    pub scenario: Option<sim::Scenario>,
    /// Whether the demo was recorded here with real frames (worth writing out).
    pub recorded_with_frames: bool,
}

/// What a run without a renderer says when its provider needs no images.
pub const NO_FRAMES_NOTE: &str = "running without frames (this provider does not look at images)";

/// Loads `source`: a task is recorded (frames rendered by `renderer`; without one, with
/// placeholder frames when `images_needed` is false, else an error), demo files are read
/// and validated. A recording awaits `pause` between the expert's steps and rendered frames,
/// and stops there as [`EngineError::Cancelled`] if `cancel` is set.
pub async fn load(
    source: &Source,
    renderer: Option<&dyn Renderer>,
    images_needed: bool,
    progress: ProgressSink<'_>,
    pause: &dyn Pause,
    cancel: &CancelToken,
) -> Result<Loaded, EngineError> {
    match source {
        Source::Files(files) => {
            let DemoFile { demo, annotations } = demo::read_demo(files)?;
            // Plans are executed in the scene the demo shows: its objects where its first
            // sample has them (a demo recorded with other placements than the built-in ones).
            let scenario =
                demo.meta.task.id.as_deref().and_then(|id| sim::builtin_scenario(id).ok()).map(
                    |mut s| {
                        s.scene = demo::scene_as_demonstrated(&s.scene, &demo);
                        s
                    },
                );
            Ok(Loaded { demo, annotations, scenario, recorded_with_frames: false })
        }
        Source::Task { id, seed, style, fps } => {
            let task = grading::builtin_task(id).map_err(|e| EngineError::Usage(e.to_string()))?;
            let style = Style::named(style).ok_or_else(|| {
                EngineError::Usage(format!("no style `{style}` (styles: human, exact)"))
            })?;
            if !(fps.is_finite() && *fps > 0.0 && *fps <= 30.0) {
                return Err(EngineError::Usage(format!(
                    "--fps must be in (0, 30] (the trajectory is sampled at 30 Hz), not {fps}"
                )));
            }
            let (file, rendered) = match renderer {
                Some(r) => {
                    let file =
                        record_pausing(&task, *seed, &style, *fps, r, progress, pause, cancel);
                    (file.await?, true)
                }
                None if !images_needed => {
                    progress(Progress::Note(NO_FRAMES_NOTE));
                    let rec = record_expert(&task, *seed, &style, pause, cancel).await?;
                    (record::without_images(&task, &rec, *fps)?, false)
                }
                None => {
                    return Err(EngineError::Render(
                        "no graphics adapter to render the demonstration's frames".into(),
                    ));
                }
            };
            let DemoFile { demo, annotations } = file;
            Ok(Loaded {
                demo,
                annotations,
                scenario: Some(task.scenario),
                recorded_with_frames: rendered,
            })
        }
    }
}

/// Records `task`'s expert in `style` with `seed` and renders its frames at `fps` with
/// `renderer`, reporting progress.
pub async fn record_task(
    task: &Task,
    seed: u64,
    style: &Style,
    fps: f64,
    renderer: &dyn Renderer,
    progress: ProgressSink<'_>,
) -> Result<DemoFile, EngineError> {
    let cancel = CancelToken::new();
    record_pausing(task, seed, style, fps, renderer, progress, &NoPause, &cancel).await
}

/// The expert of `task` recorded in `style` with `seed`, awaiting `pause` after each step.
async fn record_expert(
    task: &Task,
    seed: u64,
    style: &Style,
    pause: &dyn Pause,
    cancel: &CancelToken,
) -> Result<Recording, EngineError> {
    let mut expert = record::Expert::new(task, seed, style)?;
    let mut executor = expert.executor();
    while executor.step().map_err(record::RecordError::from)? {
        pause.pause().await;
        if cancel.is_cancelled() {
            return Err(EngineError::Cancelled);
        }
    }
    let execution = executor.finish();
    Ok(expert.recording(execution)?)
}

/// [`record_task`], awaiting `pause` after each expert step and each rendered frame.
#[allow(clippy::too_many_arguments)] // The recording's inputs and the host's two hooks.
async fn record_pausing(
    task: &Task,
    seed: u64,
    style: &Style,
    fps: f64,
    renderer: &dyn Renderer,
    progress: ProgressSink<'_>,
    pause: &dyn Pause,
    cancel: &CancelToken,
) -> Result<DemoFile, EngineError> {
    progress(Progress::Recording { task: task.id(), seed });
    let rec = record_expert(task, seed, style, pause, cancel).await?;
    let draft = record::draft(task, &rec, fps);
    let scene = &task.scenario.scene;
    let camera = scene.camera.to_camera();
    let total = draft.frame_samples.len();
    let mut pngs = Vec::with_capacity(total);
    for (done, &k) in draft.frame_samples.iter().enumerate() {
        let sample = rec.samples.get(k).ok_or_else(|| {
            EngineError::Render(format!("frame sample {k} is past the recording"))
        })?;
        let picture = sim::frame::frame(scene, sample, camera);
        pngs.push(renderer.png(&picture).await.map_err(EngineError::Render)?);
        progress(Progress::Rendering { done: done + 1, total });
        pause.pause().await;
        if cancel.is_cancelled() {
            return Err(EngineError::Cancelled);
        }
    }
    Ok(draft.finish(pngs)?)
}
