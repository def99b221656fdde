//! The engine's side of the page–worker protocol ([`protocol`]): a [`Session`] reads the
//! page's messages, answers the hello, lists the built-in tasks, and runs the engine
//! ([`engine::run`]) with progress and events posted as they happen, one cancel token per
//! run; after a run's record, the [`protocol::Tracks`] its 3D view draws. The JavaScript
//! glue of the dedicated worker (`WorkerSession` in `lib.rs`) only moves text in and out.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;

use engine::{EngineError, Progress, ProviderInputs, ProviderSpec, RunRequest, Source};
use pipeline::{CancelToken, Config, Pause, PddlPair};
use protocol::{FailureKind, FromWorker, RunProgress, RunSource, StartRun, TaskSummary, ToWorker};

use crate::exchanges::PostingClient;
use crate::pictures::Pictures;

/// Where the worker's messages go (`postMessage` in the browser, a list in tests). Native
/// progress sinks are `Send`, so natively the poster is too.
#[cfg(not(target_arch = "wasm32"))]
pub type Post = Arc<dyn Fn(FromWorker) + Send + Sync>;
/// Where the worker's messages go (`postMessage` in the browser, a list in tests).
#[cfg(target_arch = "wasm32")]
pub type Post = std::rc::Rc<dyn Fn(FromWorker)>;

/// A run to drive to its end (the worker spawns it on the browser's event loop).
pub type RunFuture = Pin<Box<dyn Future<Output = ()>>>;

/// This build's id: the package version and, when the build sets it, `PDDL_ART_BUILD_ID`
/// (the app's build script passes a content hash so that page and worker pair exactly).
pub fn build_id() -> String {
    match option_env!("PDDL_ART_BUILD_ID") {
        Some(id) => format!("{}+{id}", env!("CARGO_PKG_VERSION")),
        None => env!("CARGO_PKG_VERSION").to_owned(),
    }
}

/// How the worker reaches models: a transport to the proxy that served the page (fetch to
/// its `/v1`), and where it goes, for the provider's label. Errors are in words.
pub type Connect = std::rc::Rc<dyn Fn() -> Result<(Box<dyn vlm::VlmClient>, String), String>>;

/// One page's conversation with the worker.
pub struct Session {
    build: String,
    /// The host's turn, at the run's yield points.
    pause: std::rc::Rc<dyn Pause>,
    /// The model connection (none: only the built-in providers run).
    connect: Option<Connect>,
    /// The frames the page is drawing for runs.
    pictures: Pictures,
    state: RefCell<State>,
}

#[derive(Default)]
struct State {
    greeted: bool,
    refused: Option<String>,
    runs: BTreeMap<u64, CancelToken>,
}

impl Session {
    /// A session of the worker built as `build`, whose runs pause through `pause`.
    pub fn new(build: impl Into<String>, pause: std::rc::Rc<dyn Pause>) -> std::rc::Rc<Session> {
        Session::with_models(build, pause, None)
    }

    /// A session whose model runs go through `connect` (their frames drawn by the page).
    pub fn with_models(
        build: impl Into<String>,
        pause: std::rc::Rc<dyn Pause>,
        connect: Option<Connect>,
    ) -> std::rc::Rc<Session> {
        std::rc::Rc::new(Session {
            build: build.into(),
            pause,
            connect,
            pictures: Pictures::default(),
            state: RefCell::default(),
        })
    }

    /// Handles one message: answers go to `post` now; a run is returned as a future that
    /// posts its progress, events and end as it goes.
    pub fn handle(self: &std::rc::Rc<Self>, text: &str, post: &Post) -> Option<RunFuture> {
        let message = match ToWorker::from_json(text) {
            Ok(message) => message,
            Err(e) => {
                post(FromWorker::Unreadable { error: e.to_string() });
                return None;
            }
        };
        if let Some(reason) = self.state.borrow().refused.clone() {
            post(FromWorker::Refused { reason });
            return None;
        }
        match message {
            ToWorker::Hello { protocol, build } => {
                match protocol::check_hello(protocol, &build, &self.build) {
                    Ok(()) => {
                        self.state.borrow_mut().greeted = true;
                        post(FromWorker::Ready {
                            protocol: protocol::PROTOCOL_VERSION,
                            build: self.build.clone(),
                            engine_version: env!("CARGO_PKG_VERSION").to_owned(),
                        });
                    }
                    Err(mismatch) => {
                        let reason = mismatch.to_string();
                        self.state.borrow_mut().refused = Some(reason.clone());
                        post(FromWorker::Refused { reason });
                    }
                }
                None
            }
            _ if !self.state.borrow().greeted => {
                post(FromWorker::Unreadable {
                    error: "the first message must be `hello` with the page's build id".into(),
                });
                None
            }
            ToWorker::ListTasks => {
                post(tasks());
                None
            }
            ToWorker::Cancel { run } => {
                if let Some(token) = self.state.borrow().runs.get(&run) {
                    token.cancel();
                }
                // A frame being drawn for the run is not waited for.
                self.pictures.abandon(run, "the run was cancelled");
                None
            }
            ToWorker::Rendered { request, picture } => {
                // A late answer (its run cancelled) has nobody waiting: it is dropped.
                self.pictures.answer(request, picture);
                None
            }
            ToWorker::Start { run, request } => self.start(run, request, post.clone()),
            ToWorker::TracksOf { run, record, source } => {
                tracks_of(run, record, source, post.clone(), self.pause.clone())
            }
        }
    }

    fn start(self: &std::rc::Rc<Self>, run: u64, start: StartRun, post: Post) -> Option<RunFuture> {
        let request = match run_request(start, self.connect.is_some()) {
            Ok(request) => request,
            Err((kind, message)) => {
                post(FromWorker::Failed { run, kind, message });
                return None;
            }
        };
        let cancel = CancelToken::new();
        self.state.borrow_mut().runs.insert(run, cancel.clone());
        let session = self.clone();
        Some(Box::pin(async move {
            let sink_post = post.clone();
            let mut sink = move |progress: Progress<'_>| sink_post(progress_message(run, progress));
            let pause = &*session.pause;
            let (inputs, renderer) = if request.provider.needs_images() {
                let inputs = match session.connect.as_ref().map(|connect| connect()) {
                    Some(Ok((client, endpoint))) => {
                        // Every exchange is shown to the page as it happens.
                        let client = PostingClient::new(client, run, post.clone());
                        ProviderInputs {
                            client: Some(Box::new(client)),
                            endpoint,
                            ..Default::default()
                        }
                    }
                    Some(Err(e)) => {
                        session.state.borrow_mut().runs.remove(&run);
                        let message = format!("the model connection cannot be made: {e}");
                        post(FromWorker::Failed { run, kind: FailureKind::Provider, message });
                        return;
                    }
                    None => ProviderInputs::default(),
                };
                // The engine takes an `Arc` (natively shared across threads); a Web Worker
                // has one thread, and its poster is not `Send`.
                #[allow(clippy::arc_with_non_send_sync)]
                let renderer: Arc<dyn engine::Renderer> =
                    Arc::new(session.pictures.renderer(run, post.clone()));
                (inputs, Some(renderer))
            } else {
                (ProviderInputs::default(), None)
            };
            let result = engine::run(&request, renderer, inputs, &mut sink, &cancel, pause).await;
            session.state.borrow_mut().runs.remove(&run);
            // Whatever the run got to, a cancelled run is not a result.
            if cancel.is_cancelled() {
                let message = "the run was cancelled".to_owned();
                post(FromWorker::Failed { run, kind: FailureKind::Cancelled, message });
                return;
            }
            let output = match result {
                Ok(output) => output,
                Err(e) => {
                    post(FromWorker::Failed {
                        run,
                        kind: failure_kind(&e),
                        message: e.to_string(),
                    });
                    return;
                }
            };
            match serde_json::to_value(&output.record) {
                Ok(record) => post(FromWorker::Finished { run, record }),
                Err(e) => {
                    post(FromWorker::Failed {
                        run,
                        kind: FailureKind::Internal,
                        message: format!("the run record cannot be written: {e}"),
                    });
                    return;
                }
            }
            // What the page's 3D view draws, after the result (it takes an execution).
            let loaded = &output.loaded;
            let tracks =
                crate::tracks::tracks(&output.record, &loaded.demo, loaded.scenario.as_ref());
            post(FromWorker::Tracks { run, tracks: Box::new(tracks) });
        }))
    }

    /// The runs in progress.
    pub fn running(&self) -> Vec<u64> {
        self.state.borrow().runs.keys().copied().collect()
    }
}

/// The built-in tasks, from their scenarios (never their grading).
fn tasks() -> FromWorker {
    match sim::builtin_scenarios() {
        Ok(scenarios) => FromWorker::Tasks {
            tasks: scenarios
                .into_iter()
                .map(|s| TaskSummary {
                    id: s.spec.id,
                    name: s.spec.name,
                    summary: s.spec.description.summary,
                    difficulty: s.spec.difficulty,
                })
                .collect(),
        },
        Err(e) => FromWorker::Failed {
            run: 0,
            kind: FailureKind::Internal,
            message: format!("the built-in tasks cannot be read: {e}"),
        },
    }
}

/// The engine's source for the page's.
fn source_of(source: RunSource) -> Result<Source, (FailureKind, String)> {
    Ok(match source {
        RunSource::Task { id, seed, style, fps } => Source::Task { id, seed, style, fps },
        RunSource::Files { files } => {
            Source::Files(files.into_iter().map(|f| (f.path, f.bytes)).collect())
        }
        RunSource::Zip { bytes } => Source::Files(
            demo::archive::unzip(&bytes)
                .map_err(|e| (FailureKind::Demo, format!("the demo archive: {e}")))?,
        ),
    })
}

/// The tracks of a run opened from its record: its demonstration loaded from `source` and
/// checked against the record's (same task, samples and frames), then the record's plan
/// executed again; a demonstration that differs is drawn with a note saying so.
fn tracks_of(
    run: u64,
    record: serde_json::Value,
    source: RunSource,
    post: Post,
    pause: std::rc::Rc<dyn Pause>,
) -> Option<RunFuture> {
    let read = serde_json::from_value::<pipeline::RunRecord>(record)
        .map_err(|e| {
            (FailureKind::Usage, format!("the run record cannot be read for the 3D view: {e}"))
        })
        .and_then(|record| Ok((record, source_of(source)?)));
    let (record, source) = match read {
        Ok(read) => read,
        Err((kind, message)) => {
            post(FromWorker::Failed { run, kind, message });
            return None;
        }
    };
    Some(Box::pin(async move {
        let mut quiet = |_: Progress<'_>| {};
        let never = CancelToken::new();
        let loaded = match engine::load(&source, None, false, &mut quiet, &*pause, &never).await {
            Ok(loaded) => loaded,
            Err(e) => {
                post(FromWorker::Failed { run, kind: failure_kind(&e), message: e.to_string() });
                return;
            }
        };
        let demo = &loaded.demo;
        let mut tracks = crate::tracks::tracks(&record, demo, loaded.scenario.as_ref());
        let wanted = &record.demo;
        let (samples, frames) = (demo.trajectory.len(), demo.frames.len());
        if wanted.task != demo.meta.task.id || wanted.samples != samples || wanted.frames != frames
        {
            tracks.notes.push(format!(
                "the demonstration drawn is not the run's: the record names {} with {} samples and {} frames, this one is {} with {samples} samples and {frames} frames",
                wanted.task.as_deref().unwrap_or("an uploaded demo"),
                wanted.samples,
                wanted.frames,
                demo.meta.task.id.as_deref().unwrap_or("an uploaded demo"),
            ));
        }
        post(FromWorker::Tracks { run, tracks: Box::new(tracks) });
    }))
}

/// The engine's request for the page's: names parsed as the CLI parses them; a model
/// needs the proxy's connection (`models`), and a provider that reads a file runs from the
/// CLI only.
fn run_request(start: StartRun, models: bool) -> Result<RunRequest, (FailureKind, String)> {
    let usage = |message: String| (FailureKind::Usage, message);
    let provider = ProviderSpec::parse(&start.provider, false).map_err(|e| usage(e.to_string()))?;
    if let Some(path) = provider.file() {
        return Err(usage(format!(
            "the provider `{}` reads the file `{path}`, which the page does not pass: run it with the CLI (`pddl-art run --provider {}`)",
            start.provider, start.provider
        )));
    }
    if provider.needs_images() && !models {
        return Err(usage(format!(
            "the provider `{}` needs the proxy's model connection, which this worker was not given; use `builtin` or `builtin-mistakes`",
            start.provider
        )));
    }
    let method = engine::parse_method(&start.method).map_err(|e| usage(e.to_string()))?;
    let source = source_of(start.source)?;
    let rounds = usize::try_from(start.rounds).unwrap_or(usize::MAX);
    let concurrency = usize::try_from(start.concurrency).unwrap_or(usize::MAX).max(1);
    Ok(RunRequest {
        source,
        provider,
        config: Config { method, rounds_per_check: rounds, concurrency },
        seed: start.seed,
        start_from: start.start_from.map(|d| PddlPair { domain: d.domain, problem: d.problem }),
    })
}

fn progress_message(run: u64, progress: Progress<'_>) -> FromWorker {
    let progress = match progress {
        Progress::Event(event) => {
            return FromWorker::Event {
                run,
                event: serde_json::to_value(event).unwrap_or(serde_json::Value::Null),
            };
        }
        Progress::Recording { task, seed } => RunProgress::Recording { task: task.into(), seed },
        Progress::Rendering { done, total } => RunProgress::Rendering { done, total },
        Progress::Note(text) => RunProgress::Note { text: text.into() },
        Progress::Started { provider, method } => {
            RunProgress::Started { provider: provider.into(), method: method.into() }
        }
    };
    FromWorker::Progress { run, progress }
}

fn failure_kind(error: &EngineError) -> FailureKind {
    match error {
        EngineError::Usage(_) | EngineError::BadInput(_) => FailureKind::Usage,
        EngineError::Demo(_) | EngineError::Archive(_) => FailureKind::Demo,
        EngineError::Render(_) => FailureKind::Render,
        EngineError::Record(_) => FailureKind::Internal,
        EngineError::Cancelled => FailureKind::Cancelled,
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
#[allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
mod tests {
    use std::rc::Rc;
    use std::sync::{Arc, Mutex};

    use pipeline::NoPause;

    use super::*;

    fn posts() -> (Post, Arc<Mutex<Vec<FromWorker>>>) {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let log = seen.clone();
        (Arc::new(move |m| log.lock().unwrap().push(m)), seen)
    }

    fn hello(build: &str) -> String {
        ToWorker::hello(build).to_json()
    }

    #[test]
    fn a_stale_page_is_refused_and_stays_refused() {
        let (post, seen) = posts();
        let session = Session::new("b1", Rc::new(NoPause));
        assert!(session.handle(&hello("b0"), &post).is_none());
        assert!(session.handle(&ToWorker::ListTasks.to_json(), &post).is_none());
        let seen = seen.lock().unwrap();
        assert!(
            matches!(&seen[0], FromWorker::Refused { reason } if reason.contains("build `b0`"))
        );
        assert!(matches!(&seen[1], FromWorker::Refused { .. }), "{seen:?}");
    }

    #[test]
    fn nothing_is_answered_before_the_hello_and_garbage_is_named() {
        let (post, seen) = posts();
        let session = Session::new("b1", Rc::new(NoPause));
        session.handle(&ToWorker::ListTasks.to_json(), &post);
        session.handle("{not json", &post);
        session.handle(&hello("b1"), &post);
        session.handle(&ToWorker::ListTasks.to_json(), &post);
        let seen = seen.lock().unwrap();
        assert!(matches!(&seen[0], FromWorker::Unreadable { error } if error.contains("hello")));
        assert!(
            matches!(&seen[1], FromWorker::Unreadable { error } if error.starts_with("unreadable message"))
        );
        assert!(matches!(&seen[2], FromWorker::Ready { build, .. } if build == "b1"));
        let FromWorker::Tasks { tasks } = &seen[3] else { panic!("{seen:?}") };
        assert!(tasks.iter().any(|t| t.id == "check-oil"), "{tasks:?}");
        assert!(tasks.len() >= 6);
    }

    fn check_oil(seed: u64) -> RunSource {
        RunSource::Task { id: "check-oil".into(), seed, style: "human".into(), fps: 5.0 }
    }

    #[test]
    fn a_record_gets_its_tracks_back_and_another_demo_is_said() {
        let (post, seen) = posts();
        let session = Session::new("b1", Rc::new(NoPause));
        session.handle(&hello("b1"), &post);
        let start = ToWorker::Start { run: 1, request: StartRun::offline(check_oil(0)) };
        pipeline::run::ready::now(session.handle(&start.to_json(), &post).expect("a run"))
            .expect("the offline run never waits");
        let (record, live) = {
            let seen = seen.lock().unwrap();
            let record = seen.iter().find_map(|m| match m {
                FromWorker::Finished { record, .. } => Some(record.clone()),
                _ => None,
            });
            let live = seen.iter().find_map(|m| match m {
                FromWorker::Tracks { tracks, .. } => Some(tracks.clone()),
                _ => None,
            });
            (record.expect("a record"), live.expect("tracks"))
        };
        for (run, seed) in [(2, 0), (3, 1)] {
            let ask = ToWorker::TracksOf { run, record: record.clone(), source: check_oil(seed) };
            pipeline::run::ready::now(session.handle(&ask.to_json(), &post).expect("a load"))
                .expect("loading a built-in task never waits");
        }
        let bad = ToWorker::TracksOf {
            run: 4,
            record: serde_json::json!({"format": 1}),
            source: check_oil(0),
        };
        assert!(session.handle(&bad.to_json(), &post).is_none());
        let seen = seen.lock().unwrap();
        let tracks_of = |n: u64| {
            seen.iter().find_map(|m| match m {
                FromWorker::Tracks { run, tracks } if *run == n => Some(tracks.clone()),
                _ => None,
            })
        };
        // The same demonstration recorded again: the very tracks of the live run.
        assert_eq!(tracks_of(2).expect("tracks of run 2"), live);
        // Another seed's demonstration is drawn, and said not to be the run's.
        let other = tracks_of(3).expect("tracks of run 3");
        assert!(other.notes.iter().any(|n| n.contains("not the run's")), "{:?}", other.notes);
        assert!(seen.iter().any(|m| matches!(
            m,
            FromWorker::Failed { run: 4, kind: FailureKind::Usage, message }
                if message.starts_with("the run record cannot be read")
        )));
    }

    #[test]
    fn an_offline_run_posts_its_progress_events_and_record() {
        let (post, seen) = posts();
        let session = Session::new("b1", Rc::new(NoPause));
        session.handle(&hello("b1"), &post);
        let start = ToWorker::Start {
            run: 3,
            request: StartRun::offline(RunSource::Task {
                id: "check-oil".into(),
                seed: 0,
                style: "human".into(),
                fps: 5.0,
            }),
        };
        let run = session.handle(&start.to_json(), &post).expect("a run to drive");
        assert_eq!(session.running(), [3]);
        pipeline::run::ready::now(run).expect("the offline run never waits");
        assert!(session.running().is_empty());
        let seen = seen.lock().unwrap();
        // The worker renders no frames (the page does): the offline provider needs none.
        assert!(seen.iter().any(|m| matches!(
            m,
            FromWorker::Progress { run: 3, progress: RunProgress::Note { text } }
                if text == engine::NO_FRAMES_NOTE
        )));
        assert!(seen.iter().any(|m| matches!(
            m,
            FromWorker::Progress { run: 3, progress: RunProgress::Started { method, .. } }
                if method == "pddl-art"
        )));
        assert!(seen.iter().filter(|m| matches!(m, FromWorker::Event { run: 3, .. })).count() > 5);
        let [.., FromWorker::Finished { run: 3, record }, FromWorker::Tracks { run: 3, tracks }] =
            &seen[..]
        else {
            panic!("{:?}", seen.last())
        };
        let plan = record["result"]["plan"].as_array().expect("a plan in the record");
        assert_eq!(plan.len(), 5, "{plan:?}");
        // The 3D view's tracks: the demo at most 15 frames a second, the plan executed, and
        // every step with its interval on both.
        let demo = tracks.demo.as_ref().expect("a demo track");
        let execution = tracks.execution.as_ref().expect("an execution track");
        let duration = demo.duration_s();
        assert!(
            demo.len() as f32 <= duration * 15.0 + 2.0,
            "{} frames in {duration} s",
            demo.len()
        );
        assert!(demo.len() as f32 >= duration * 14.0, "{} frames in {duration} s", demo.len());
        assert!(!demo.keyframes.is_empty() && demo.ee_path_m.len() == demo.len());
        assert!(execution.len() > 10 && demo.primitives(demo.len() - 1).is_some());
        assert!(execution.primitives(execution.len() - 1).is_some());
        assert_eq!(tracks.steps.len(), 5);
        assert!(tracks.steps.iter().all(|s| s.execution.is_some()), "{:?}", tracks.steps);
        assert!(tracks.steps.iter().all(|s| s.demo.is_some()), "{:?}", tracks.steps);
        assert!(tracks.notes.is_empty(), "{:?}", tracks.notes);
        // The state at each step: the plan applies on the final files and reaches the goal.
        let states = tracks.states.as_ref().expect("the plan simulated");
        assert_eq!(states.steps.len(), 5);
        assert!(states.steps.iter().all(|s| s.unsatisfied.is_empty()), "{:?}", states.steps);
        assert!(
            states.steps[1].added.iter().any(|a| a == "(holding dipstick)"),
            "{:?}",
            states.steps[1]
        );
        assert!(
            !states.goals.is_empty() && states.goals.iter().all(|g| g.holds),
            "{:?}",
            states.goals
        );
    }

    /// Test data, not a model: answers each question with an offline run's reply for its
    /// prompt's stage (the `pddl-art prompt: STAGE` line), and counts the images it is sent.
    #[derive(Default)]
    struct StageModel {
        replies: Mutex<BTreeMap<String, std::collections::VecDeque<String>>>,
        images: Mutex<usize>,
    }

    impl StageModel {
        fn of(record: &serde_json::Value) -> StageModel {
            let model = StageModel::default();
            for e in record["events"].as_array().into_iter().flatten() {
                let stage = e.pointer("/question/stage").and_then(|v| v.as_str());
                let text = e.pointer("/reply/Ok/text").and_then(|v| v.as_str());
                if let (Some(stage), Some(text)) = (stage, text) {
                    let mut replies = model.replies.lock().unwrap();
                    replies.entry(stage.to_owned()).or_default().push_back(text.to_owned());
                }
            }
            model
        }
    }

    struct Shared(Arc<StageModel>);

    impl vlm::VlmClient for Shared {
        fn chat<'a>(
            &'a self,
            req: &'a vlm::ChatRequest,
        ) -> vlm::BoxFuture<'a, Result<vlm::ChatResponse, vlm::VlmError>> {
            let images = req.messages.iter().flat_map(|m| &m.parts);
            *self.0.images.lock().unwrap() +=
                images.filter(|p| matches!(p, vlm::Part::Image { .. })).count();
            let stage = crate::exchanges::prompt_stage(req).unwrap_or_default().to_owned();
            let reply = self.0.replies.lock().unwrap().get_mut(&stage).and_then(|r| r.pop_front());
            Box::pin(async move {
                reply.map(|r| vlm::ScriptedClient::text_response(&r)).ok_or_else(|| {
                    vlm::VlmError::Transport(format!("no recorded reply for stage `{stage}`"))
                })
            })
        }
    }

    /// Drives `run` to its end, answering every picture it asks of the page (with a PNG
    /// signature: test data) as the page would; the number of pictures drawn.
    fn drive(session: &Rc<Session>, mut run: RunFuture, seen: &Mutex<Vec<FromWorker>>) -> usize {
        let (post, _) = posts();
        let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
        let mut answered = 0;
        while run.as_mut().poll(&mut cx).is_pending() {
            let asked: Vec<u64> = seen
                .lock()
                .unwrap()
                .iter()
                .filter_map(|m| match m {
                    FromWorker::Render { request, scene, .. } => {
                        assert!(!scene.objects.is_empty(), "a frame of the scene");
                        Some(*request)
                    }
                    _ => None,
                })
                .skip(answered)
                .collect();
            assert!(!asked.is_empty(), "the run waits, and not for a picture");
            for request in asked {
                let picture = protocol::Picture::Png { bytes: b"\x89PNG\r\n\x1a\n".to_vec() };
                session.handle(&ToWorker::Rendered { request, picture }.to_json(), &post);
                answered += 1;
            }
        }
        answered
    }

    #[test]
    fn a_model_run_asks_the_page_for_its_frames_and_the_model_through_the_connection() {
        // The offline run whose replies the "model" gives.
        let (post, seen) = posts();
        let offline = Session::new("b1", Rc::new(NoPause));
        offline.handle(&hello("b1"), &post);
        let start = ToWorker::Start { run: 1, request: StartRun::offline(check_oil(0)) };
        pipeline::run::ready::now(offline.handle(&start.to_json(), &post).expect("a run"))
            .expect("the offline run never waits");
        let record = seen.lock().unwrap().iter().find_map(|m| match m {
            FromWorker::Finished { record, .. } => Some(record.clone()),
            _ => None,
        });
        let model = Arc::new(StageModel::of(&record.expect("a record")));
        let handed = model.clone();
        let connect: Connect = Rc::new(move || {
            let client: Box<dyn vlm::VlmClient> = Box::new(Shared(handed.clone()));
            Ok((client, "http://127.0.0.1:8080/v1".to_owned()))
        });
        let (post, seen) = posts();
        let session = Session::with_models("b1", Rc::new(NoPause), Some(connect));
        session.handle(&hello("b1"), &post);
        let request =
            StartRun { provider: "anthropic/claude-x".into(), ..StartRun::offline(check_oil(0)) };
        let run = session.handle(&ToWorker::Start { run: 2, request }.to_json(), &post);
        let drawn = drive(&session, run.expect("a model run"), &seen);
        assert!(drawn > 10, "the demonstration's frames are drawn by the page: {drawn}");
        assert!(*model.images.lock().unwrap() > 0, "the model is shown frames");
        assert_eq!(session.pictures.awaited(), 0);
        let seen = seen.lock().unwrap();
        assert!(seen.iter().any(|m| matches!(
            m,
            FromWorker::Progress { run: 2, progress: RunProgress::Started { provider, .. } }
                if provider == "anthropic/claude-x via http://127.0.0.1:8080/v1"
        )));
        let record = seen.iter().find_map(|m| match m {
            FromWorker::Finished { run: 2, record } => Some(record),
            _ => None,
        });
        let plan = record.expect("a record")["result"]["plan"].as_array().expect("a plan").len();
        assert_eq!(plan, 5, "the model's run finds the offline run's plan");
        // Each exchange went to the page, the draft's with the frames it showed.
        let exchanges: Vec<&protocol::Exchange> = seen
            .iter()
            .filter_map(|m| match m {
                FromWorker::Exchange { run: 2, exchange } => Some(exchange.as_ref()),
                _ => None,
            })
            .collect();
        assert!(exchanges.len() > 5, "{} exchanges", exchanges.len());
        let images = exchanges[0].messages.iter().flat_map(|m| &m.parts);
        assert!(images.filter(|p| p.data_url().is_some()).count() > 0);
    }

    #[test]
    fn a_cancelled_model_run_stops_waiting_for_its_picture() {
        let connect: Connect = Rc::new(|| Err("unused".to_owned()));
        let (post, seen) = posts();
        let session = Session::with_models("b1", Rc::new(NoPause), Some(connect));
        session.handle(&hello("b1"), &post);
        let request =
            StartRun { provider: "openai/gpt-x".into(), ..StartRun::offline(check_oil(0)) };
        let mut run =
            session.handle(&ToWorker::Start { run: 5, request }.to_json(), &post).unwrap();
        let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
        assert!(run.as_mut().poll(&mut cx).is_ready(), "no connection: the run ends at once");
        assert!(seen.lock().unwrap().iter().any(|m| matches!(
            m,
            FromWorker::Failed { run: 5, kind: FailureKind::Provider, message }
                if message == "the model connection cannot be made: unused"
        )));
        let model = Arc::new(StageModel::default());
        let connect: Connect = Rc::new(move || {
            Ok((Box::new(Shared(model.clone())) as Box<dyn vlm::VlmClient>, "x".to_owned()))
        });
        let session = Session::with_models("b1", Rc::new(NoPause), Some(connect));
        session.handle(&hello("b1"), &post);
        let request =
            StartRun { provider: "openai/gpt-x".into(), ..StartRun::offline(check_oil(0)) };
        let mut run =
            session.handle(&ToWorker::Start { run: 6, request }.to_json(), &post).unwrap();
        assert!(run.as_mut().poll(&mut cx).is_pending(), "waiting for the first frame");
        assert_eq!(session.pictures.awaited(), 1);
        session.handle(&ToWorker::Cancel { run: 6 }.to_json(), &post);
        assert!(run.as_mut().poll(&mut cx).is_ready());
        assert!(
            seen.lock().unwrap().iter().any(|m| matches!(
                m,
                FromWorker::Failed { run: 6, kind: FailureKind::Cancelled, .. }
            ))
        );
    }

    #[test]
    fn bad_requests_fail_with_their_kind_and_message() {
        let (post, seen) = posts();
        let session = Session::new("b1", Rc::new(NoPause));
        session.handle(&hello("b1"), &post);
        let mut start = StartRun::offline(RunSource::Zip { bytes: b"not a zip".to_vec() });
        assert!(
            session
                .handle(&ToWorker::Start { run: 1, request: start.clone() }.to_json(), &post)
                .is_none()
        );
        start.method = "nope".into();
        session.handle(&ToWorker::Start { run: 2, request: start.clone() }.to_json(), &post);
        start.method = "pddl-art".into();
        start.provider = "openai/gpt-4o".into();
        session.handle(&ToWorker::Start { run: 3, request: start }.to_json(), &post);
        let seen = seen.lock().unwrap();
        assert!(
            matches!(&seen[1], FromWorker::Failed { run: 1, kind: FailureKind::Demo, message } if message.starts_with("the demo archive")),
            "{seen:?}"
        );
        assert!(
            matches!(&seen[2], FromWorker::Failed { run: 2, kind: FailureKind::Usage, message } if message.contains("no method `nope`"))
        );
        assert!(
            matches!(&seen[3], FromWorker::Failed { run: 3, kind: FailureKind::Usage, message } if message.contains("was not given"))
        );
    }
}
