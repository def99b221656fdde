//! The engine's one entry end to end: a built-in task recorded without a renderer and run
//! with the built-in provider gives the same record as the pipeline run by hand; demo files
//! are read and validated; bad requests are refused before any work.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use engine::{EngineError, Progress, ProviderInputs, ProviderSpec, RunRequest, Source};
use pipeline::{CancelToken, Config, Method, NoPause};

fn request(source: Source, provider: ProviderSpec, method: Method) -> RunRequest {
    RunRequest {
        source,
        provider,
        config: Config { method, ..Config::default() },
        seed: 0,
        start_from: None,
    }
}

fn go(
    r: &RunRequest,
    inputs: ProviderInputs,
) -> (Result<engine::RunOutput, EngineError>, Vec<String>) {
    let mut seen = Vec::new();
    let mut sink = |p: Progress<'_>| {
        seen.push(match p {
            Progress::Note(n) => format!("note {n}"),
            Progress::Started { provider, method } => format!("started {provider} {method}"),
            Progress::Event(_) => "event".into(),
            Progress::Recording { task, .. } => format!("recording {task}"),
            Progress::Rendering { .. } => "rendering".into(),
        })
    };
    let cancel = CancelToken::new();
    let out = pipeline::run::ready::now(engine::run(r, None, inputs, &mut sink, &cancel, &NoPause))
        .expect("the built-in provider answers at once");
    (out, seen)
}

#[test]
fn a_task_runs_end_to_end_as_the_pipeline_does() {
    let source_of =
        || Source::Task { id: "check-oil".into(), seed: 0, style: "human".into(), fps: 5.0 };
    let (out, seen) = go(
        &request(source_of(), ProviderSpec::Builtin, Method::PddlArt),
        ProviderInputs::default(),
    );
    let out = out.unwrap();
    assert!(seen[0].starts_with("note running without frames"), "{seen:?}");
    assert!(seen[1].starts_with("started builtin"), "{seen:?}");
    assert!(!out.loaded.recorded_with_frames);
    assert_eq!(out.record.result.plan.len(), 5);

    // The same run by hand.
    let task = grading::builtin_task("check-oil").unwrap();
    let file = record::record_without_images(&task, 0, &record::Style::human(), 5.0).unwrap();
    let input = pipeline::Input::new(&file.demo, Some(&task.scenario));
    let provider = pipeline::BuiltinProvider::recognizing();
    let by_hand = pipeline::run::at_once(&input, &provider, &Config::default()).unwrap();
    assert_eq!(out.record.to_json(), by_hand.to_json());

    // The oracle reads the annotations and says so.
    let (out, _) =
        go(&request(source_of(), ProviderSpec::Oracle, Method::PddlArt), ProviderInputs::default());
    let record = out.unwrap().record;
    assert!(
        record.provider.starts_with("oracle (offline: reads the demo's annotated"),
        "{}",
        record.provider
    );
    assert_eq!(record.result.plan.len(), 5);
}

#[test]
fn bad_requests_are_refused_before_any_work() {
    let source = Source::Task { id: "check-oil".into(), seed: 0, style: "human".into(), fps: 5.0 };
    let (out, seen) = go(
        &request(source.clone(), ProviderSpec::Builtin, Method::Nl2Plan),
        ProviderInputs::default(),
    );
    assert!(
        matches!(out, Err(EngineError::Usage(ref m)) if m.contains("text-only")),
        "{:?}",
        out.err()
    );
    assert!(seen.is_empty());
    let scripted = ProviderSpec::Scripted { path: "f.json".into() };
    let inputs =
        ProviderInputs { file_text: Some("[{\"stage\": 3}]".into()), ..ProviderInputs::default() };
    let (out, seen) = go(&request(source, scripted, Method::PddlArt), inputs);
    let Err(EngineError::BadInput(m)) = out else { panic!() };
    assert_eq!(m, "`f.json`: $[0] needs string fields `stage` and `reply`");
    assert!(seen.is_empty(), "{seen:?}");
    let unknown = Source::Task { id: "fly".into(), seed: 0, style: "human".into(), fps: 5.0 };
    let (out, _) =
        go(&request(unknown, ProviderSpec::Builtin, Method::PddlArt), ProviderInputs::default());
    assert!(matches!(out, Err(EngineError::Usage(ref m)) if m.contains("no such task")));
}

#[test]
fn demo_files_are_read_and_their_defects_named() {
    let task = grading::builtin_task("oil-cap").unwrap();
    let rec = record::record(&task, 1, &record::Style::human()).unwrap();
    let c = &task.scenario.scene.camera;
    let draft = record::draft(&task, &rec, 1.0);
    let n = draft.frame_samples.len();
    let png = render::Image::filled(c.width_px, c.height_px, [40, 40, 40, 255]).to_png().unwrap();
    let file = draft.finish(vec![png; n]).unwrap();
    let files = demo::write::to_files(&file.demo, &file.annotations).unwrap();
    let (out, _) = go(
        &request(Source::Files(files.clone()), ProviderSpec::Builtin, Method::Stage1),
        ProviderInputs::default(),
    );
    let out = out.unwrap();
    assert_eq!(out.loaded.demo, file.demo);
    assert!(out.loaded.scenario.is_some());
    let mut broken = files;
    broken.insert("demo.json".into(), b"{}".to_vec());
    let (out, _) = go(
        &request(Source::Files(broken), ProviderSpec::Builtin, Method::Stage1),
        ProviderInputs::default(),
    );
    let Err(EngineError::Demo(e)) = out else { panic!("{:?}", out.err()) };
    assert!(!e.defects.is_empty());
}

/// Counts its pauses and cancels the run at the `cancel_at`th.
struct CancelAt {
    cancel: CancelToken,
    cancel_at: usize,
    pauses: std::sync::atomic::AtomicUsize,
}

impl pipeline::Pause for CancelAt {
    fn pause(&self) -> vlm::BoxFuture<'_, ()> {
        let n = self.pauses.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if n == self.cancel_at {
            self.cancel.cancel();
        }
        Box::pin(std::future::ready(()))
    }
}

#[test]
fn a_cancel_at_a_pause_stops_the_recording_or_the_pipeline_there() {
    let source = Source::Task { id: "check-oil".into(), seed: 0, style: "human".into(), fps: 5.0 };
    let r = request(source, ProviderSpec::Builtin, Method::PddlArt);
    let run = |cancel_at| {
        let cancel = CancelToken::new();
        let pause = CancelAt { cancel: cancel.clone(), cancel_at, pauses: Default::default() };
        let out = pipeline::run::ready::now(engine::run(
            &r,
            None,
            ProviderInputs::default(),
            &mut |_| {},
            &cancel,
            &pause,
        ))
        .expect("the built-in provider answers at once");
        (out, pause.pauses.into_inner())
    };
    let (out, pauses) = run(0);
    let plan_steps = out.unwrap().loaded.annotations.steps.len();
    assert!(pauses > plan_steps, "{pauses} pauses: the expert's steps and the pipeline's");
    // The first pause is after the expert's first step: the recording stops.
    let (out, n) = run(1);
    assert!(matches!(out, Err(EngineError::Cancelled)), "{:?}", out.err());
    assert_eq!(n, 1);
    // The last pause is in the pipeline: the run ends with its record, cancelled.
    let (out, n) = run(pauses);
    assert_eq!(out.unwrap().record.result.stopped.as_deref(), Some("cancelled"));
    assert_eq!(n, pauses);
}
