//! The page: inputs, the live stages, the result. One [`State`] of signals, fed by the
//! worker's messages ([`State::receive`]) and the user's buttons.

use std::rc::Rc;
use std::time::Duration;

use leptos::prelude::*;
use protocol::{FailureKind, FromWorker, RunProgress, RunSource, StartRun, TaskSummary, ToWorker};
use serde_json::Value;

use crate::link::{self, Incoming, Link};
use crate::model::{ExchangeView, MessageView, PartView, RunResult, RunView, StageRow};
use crate::models;
use crate::painter::Painter;
use crate::pddl_view;
use crate::playback::Lane;
use crate::predicates::{self, Row, StepChecks};
use crate::share::{self, Fragment, Inputs, Shared};
use crate::upload::{self, Upload};
use crate::versions::{self, PddlVersion};
use crate::viewer::{Viewer, ViewerPanel};

/// The worker's script, beside index.html at the site's root (root-absolute, as every path
/// of the page is: the page is also served at `/r/ID`).
const WORKER_URL: &str = "/worker.js";
/// The frame rate the page records built-in tasks at (a shared run's demo is recorded again
/// at it).
const RECORDING_FPS: f64 = 5.0;
/// How long a cancelled run may take to stop before its worker is restarted.
const CANCEL_GRACE: Duration = Duration::from_millis(500);

const PROVIDERS: [(&str, &str); 3] = [
    ("builtin", "Offline (built-in)"),
    ("oracle", "Oracle (reads the annotations)"),
    ("builtin-mistakes", "Simulated mistakes (offline)"),
];
const METHODS: [(&str, &str); 4] = [
    ("pddl-art", "PDDL-ART (both stages)"),
    ("stage1", "Stage 1 only"),
    ("zero-shot", "Zero-shot (no checks)"),
    ("nl2plan", "NL2PLAN (text only)"),
];

/// Where the worker stands.
#[derive(Clone, Debug, PartialEq)]
enum Phase {
    /// Its wasm is arriving; no answer yet.
    Loading,
    /// It answered the hello.
    Ready,
    /// It refused the hello, or its script failed: nothing can run.
    Broken(String),
}

/// A run's end that is not its record.
#[derive(Clone, Debug, PartialEq)]
struct Problem {
    kind: &'static str,
    message: String,
}

/// The files of a finished run and their download links.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Finished {
    pub(crate) result: RunResult,
    downloads: Vec<(&'static str, String)>,
}

/// Where the demonstration of the next run comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SourceKind {
    /// A built-in task, recorded in the worker.
    Task,
    /// The user's demo folder or `.zip`.
    Upload,
}

/// Where sharing the finished run stands.
#[derive(Clone, Debug, PartialEq)]
enum ShareState {
    Idle,
    Storing,
    Stored(String),
    Failed(String),
}

/// A run opened read-only (a share link, a record file).
#[derive(Clone, Debug, PartialEq)]
struct ReadOnly {
    /// Where it came from, in words (`shared run 0123…`, `run.json`).
    origin: String,
    /// The engine version that made it, if known.
    engine_version: Option<String>,
    /// The inputs, when it ran on a built-in task.
    inputs: Option<Inputs>,
    /// An uploaded demo's files, if kept.
    demo: Option<Value>,
}

#[derive(Clone, Copy)]
pub(crate) struct State {
    phase: RwSignal<Phase>,
    ever_ready: RwSignal<bool>,
    engine_version: RwSignal<String>,
    tasks: RwSignal<Vec<TaskSummary>>,
    source_kind: RwSignal<SourceKind>,
    task: RwSignal<String>,
    seed: RwSignal<String>,
    provider: RwSignal<String>,
    method: RwSignal<String>,
    upload_label: RwSignal<Option<String>>,
    upload: StoredValue<Option<RunSource>>,
    reading: RwSignal<bool>,
    next_run: RwSignal<u64>,
    active: RwSignal<Option<u64>>,
    run: RwSignal<Option<RunView>>,
    notes: RwSignal<Vec<String>>,
    pub(crate) finished: RwSignal<Option<Finished>>,
    problem: RwSignal<Option<Problem>>,
    /// A notice about the inputs or the opened run (an engine-version mismatch).
    notice: RwSignal<Option<String>>,
    /// The time a shared run's address asks for (on the execution lane, if true), shown when
    /// its tracks arrive.
    pending_time: StoredValue<Option<(bool, f64)>>,
    /// The models the proxy offers (none until its list arrives).
    models: RwSignal<models::Catalog>,
    /// Draws the frames the worker's model runs show their model.
    painter: StoredValue<Option<Rc<Painter>>, LocalStorage>,
    /// The events of the run shown (live or replayed).
    events: StoredValue<Vec<Value>>,
    /// Its PDDL versions.
    pub(crate) versions: RwSignal<Vec<PddlVersion>>,
    /// The predicate table of the last cross-validated version.
    predicates: RwSignal<Vec<StepChecks>>,
    /// A redraw of what the live events changed is scheduled: `Some(true)` with the
    /// predicate table.
    refresh_due: StoredValue<Option<bool>>,
    /// The version the PDDL view shows (`None`: the latest).
    pub(crate) shown_version: RwSignal<Option<u64>>,
    /// The stage opened in the stage list.
    open_stage: RwSignal<Option<String>>,
    /// The run record of the finished run shown.
    record: StoredValue<Option<Value>>,
    /// The inputs of the run shown, when it ran on a built-in task.
    run_inputs: StoredValue<Option<Inputs>>,
    /// An uploaded demo of the run shown (kept for sharing).
    run_demo: StoredValue<Option<RunSource>>,
    share: RwSignal<ShareState>,
    read_only: RwSignal<Option<ReadOnly>>,
    /// Inputs from the page's link, started once the worker is ready.
    pending: StoredValue<Option<Inputs>>,
    link: StoredValue<Option<Link>, LocalStorage>,
    /// The 3D view's and timeline's state (the selected step is `viewer.selected`).
    viewer: Viewer,
    /// The request whose tracks the view waits for (a run opened from its record).
    tracks_for: StoredValue<Option<u64>>,
}

/// The most of an uploaded demo a share keeps (a larger one is shared as its record only).
const MAX_SHARED_DEMO_BYTES: usize = 12 * 1024 * 1024;

/// The bytes of an uploaded demo's files.
fn demo_bytes(source: &RunSource) -> usize {
    match source {
        RunSource::Task { .. } => 0,
        RunSource::Zip { bytes } => bytes.len(),
        RunSource::Files { files } => files.iter().map(|f| f.bytes.len()).sum(),
    }
}

/// How often, at most, the stage list and the predicate table follow a live run's events.
const REFRESH_EVERY: Duration = Duration::from_millis(200);

/// How a frame count starts (counts replace each other in the notes).
const RENDERING: &str = "Rendering frames: ";
/// How the worker's line of a model call starts (`worker/web`'s `exchanges::ASKING`).
const ASKING: &str = "Model calls: ";

fn kind_word(kind: FailureKind) -> &'static str {
    match kind {
        FailureKind::Usage => "Cannot run as asked",
        FailureKind::Demo => "Demonstration defect",
        FailureKind::Provider => "Provider error",
        FailureKind::Render => "Rendering error",
        FailureKind::Cancelled => "Cancelled",
        FailureKind::Internal => "Internal error",
    }
}

fn progress_text(progress: &RunProgress) -> String {
    match progress {
        RunProgress::Recording { task, seed } => {
            format!("Recording the expert demonstration of {task} (seed {seed})")
        }
        RunProgress::Rendering { done, total } => format!("{RENDERING}{done} of {total}"),
        RunProgress::Note { text } => text.clone(),
        RunProgress::Started { provider, method } => {
            format!("Pipeline started: {method} with {provider}")
        }
    }
}

impl State {
    fn new() -> State {
        State {
            phase: RwSignal::new(Phase::Loading),
            ever_ready: RwSignal::new(false),
            engine_version: RwSignal::new(String::new()),
            tasks: RwSignal::new(Vec::new()),
            source_kind: RwSignal::new(SourceKind::Task),
            task: RwSignal::new(String::new()),
            seed: RwSignal::new("0".into()),
            provider: RwSignal::new("builtin".into()),
            method: RwSignal::new("pddl-art".into()),
            upload_label: RwSignal::new(None),
            upload: StoredValue::new(None),
            reading: RwSignal::new(false),
            next_run: RwSignal::new(1),
            active: RwSignal::new(None),
            run: RwSignal::new(None),
            notes: RwSignal::new(Vec::new()),
            finished: RwSignal::new(None),
            problem: RwSignal::new(None),
            notice: RwSignal::new(None),
            pending_time: StoredValue::new(None),
            models: RwSignal::new(models::Catalog::default()),
            painter: StoredValue::new_local(None),
            events: StoredValue::new(Vec::new()),
            versions: RwSignal::new(Vec::new()),
            predicates: RwSignal::new(Vec::new()),
            refresh_due: StoredValue::new(None),
            shown_version: RwSignal::new(None),
            open_stage: RwSignal::new(None),
            record: StoredValue::new(None),
            run_inputs: StoredValue::new(None),
            run_demo: StoredValue::new(None),
            share: RwSignal::new(ShareState::Idle),
            read_only: RwSignal::new(None),
            pending: StoredValue::new(None),
            link: StoredValue::new_local(None),
            viewer: Viewer::new(),
            tracks_for: StoredValue::new(None),
        }
    }

    /// Starts (or restarts) the worker.
    fn connect(self) {
        self.phase.set(Phase::Loading);
        self.link.set_value(None);
        self.painter.set_value(Some(Rc::new(Painter::new(Rc::new(move |m| self.send(&m))))));
        match Link::spawn(WORKER_URL, move |incoming| self.receive(incoming)) {
            Ok(link) => self.link.set_value(Some(link)),
            Err(e) => self.phase.set(Phase::Broken(e)),
        }
    }

    fn send(self, message: &ToWorker) {
        self.link.with_value(|link| {
            if let Some(link) = link {
                link.send(message);
            }
        });
    }

    fn mine(self, run: u64) -> bool {
        self.active.get_untracked() == Some(run)
    }

    fn end_run(self, problem: Option<Problem>) {
        self.active.set(None);
        // The update below draws the stage list with every event; a due table is drawn now.
        if self.take_refresh() == Some(true) {
            self.rebuild_table();
        }
        self.run.update(|r| {
            if let Some(r) = r {
                r.stop();
            }
        });
        if problem.is_some() {
            self.problem.set(problem);
        }
    }

    fn receive(self, incoming: Incoming) {
        let message = match incoming {
            Incoming::Message(message) => message,
            Incoming::Unreadable(error) => {
                self.problem.set(Some(Problem {
                    kind: "Unreadable message from the worker",
                    message: error,
                }));
                return;
            }
            Incoming::Crashed(error) => {
                self.phase.set(Phase::Broken(error.clone()));
                if self.active.get_untracked().is_some() {
                    self.end_run(Some(Problem { kind: "The engine failed", message: error }));
                }
                return;
            }
        };
        match message {
            FromWorker::Ready { engine_version, .. } => {
                self.engine_version.set(engine_version);
                self.phase.set(Phase::Ready);
                if !self.ever_ready.get_untracked() {
                    link::mark("pddl-art:worker-ready");
                }
                self.ever_ready.set(true);
                self.send(&ToWorker::ListTasks);
            }
            FromWorker::Refused { reason } => self.phase.set(Phase::Broken(reason)),
            FromWorker::Tasks { tasks } => {
                if self.task.get_untracked().is_empty()
                    && let Some(first) =
                        tasks.iter().find(|t| t.id == "check-oil").or_else(|| tasks.first())
                {
                    self.task.set(first.id.clone());
                }
                if self.tasks.with_untracked(Vec::is_empty) {
                    link::mark("pddl-art:controls-ready");
                }
                self.tasks.set(tasks);
                if let Some(inputs) = self.pending.get_value() {
                    self.pending.set_value(None);
                    self.start_inputs(&inputs);
                }
            }
            FromWorker::Progress { run, progress } if self.mine(run) => {
                let text = progress_text(&progress);
                self.notes.update(|n| match n.last_mut() {
                    // Frame counts replace each other, and so do model calls: one line that
                    // counts up.
                    Some(last)
                        if (text.starts_with(RENDERING) && last.starts_with(RENDERING))
                            || (text.starts_with(ASKING) && last.starts_with(ASKING)) =>
                    {
                        *last = text;
                    }
                    _ => n.push(text),
                });
            }
            FromWorker::Exchange { run, exchange } if self.mine(run) => {
                let view =
                    ExchangeView::of(&exchange, &mut |bytes, mime| link::bytes_url(bytes, mime));
                self.run.update(|r| {
                    if let Some(r) = r {
                        r.exchange(view);
                    }
                });
            }
            FromWorker::Render { run, request, scene } => {
                self.painter.with_value(|p| {
                    if let Some(p) = p {
                        if self.mine(run) {
                            p.paint(request, *scene);
                        } else {
                            p.refuse(request, "the page no longer follows this run");
                        }
                    }
                });
            }
            FromWorker::Event { run, event } if self.mine(run) => {
                // Applied now, drawn with the next refresh (or the run's end).
                self.run.update_untracked(|r| {
                    if let Some(r) = r {
                        r.apply(&event);
                    }
                });
                let kind = event["event"].as_str().unwrap_or_default().to_owned();
                self.events.update_value(|e| e.push(event));
                if matches!(kind.as_str(), "version" | "planner" | "syntax") {
                    self.versions.set(self.events.with_value(|e| versions::versions(e)));
                }
                let table =
                    matches!(kind.as_str(), "asked" | "verdict" | "executed" | "unusable_reply");
                self.refresh_soon(table);
            }
            FromWorker::Finished { run, record } if self.mine(run) => {
                self.show_finished(record);
                self.end_run(None);
                link::mark("pddl-art:run-finished");
            }
            // After the record: the latest run's tracks, for the 3D view (unless a shared
            // run or a record has been opened since).
            FromWorker::Tracks { run, tracks }
                if run + 1 == self.next_run.get_untracked()
                    && self.read_only.with_untracked(Option::is_none) =>
            {
                self.viewer.load(*tracks);
                link::mark("pddl-art:tracks");
            }
            // A run opened from its record: its tracks, rebuilt by the worker.
            FromWorker::Tracks { run, tracks } if self.tracks_for.get_value() == Some(run) => {
                self.tracks_for.set_value(None);
                self.viewer.load(*tracks);
                if let Some((execution, t)) = self.pending_time.get_value() {
                    self.pending_time.set_value(None);
                    let lane = if execution { Lane::Execution } else { Lane::Demo };
                    self.viewer.seek_time(lane, t as f32);
                }
                link::mark("pddl-art:tracks");
            }
            FromWorker::Failed { run, message, .. } if self.tracks_for.get_value() == Some(run) => {
                self.tracks_for.set_value(None);
                self.viewer.waiting.set(Some(format!("The 3D view cannot be rebuilt: {message}")));
            }
            FromWorker::Failed { run, kind, message } if self.mine(run) || run == 0 => {
                self.end_run(Some(Problem { kind: kind_word(kind), message }));
            }
            FromWorker::Unreadable { error } => {
                self.problem.set(Some(Problem {
                    kind: "The worker could not read a message",
                    message: error,
                }));
            }
            // Messages of a run the page no longer follows (cancelled, replaced).
            FromWorker::Progress { .. }
            | FromWorker::Event { .. }
            | FromWorker::Finished { .. }
            | FromWorker::Tracks { .. }
            | FromWorker::Exchange { .. }
            | FromWorker::Failed { .. } => {}
        }
    }

    fn clear_downloads(self) {
        if let Some(finished) = self.finished.get_untracked() {
            for (_, url) in &finished.downloads {
                link::revoke(url);
            }
        }
        self.finished.set(None);
    }

    /// Forgets the run shown (before a new run, or before opening another).
    fn clear_run(self) {
        self.clear_downloads();
        // The images of the model exchanges shown.
        self.run.with_untracked(|r| {
            for row in r.iter().flat_map(|r| &r.stages) {
                for url in row.exchanges.iter().flat_map(|x| x.image_urls()) {
                    link::revoke(url);
                }
            }
        });
        self.problem.set(None);
        self.notes.set(Vec::new());
        self.events.set_value(Vec::new());
        self.versions.set(Vec::new());
        self.predicates.set(Vec::new());
        self.refresh_due.set_value(None);
        self.shown_version.set(None);
        self.open_stage.set(None);
        self.record.set_value(None);
        self.share.set(ShareState::Idle);
        self.read_only.set(None);
        self.viewer.clear();
        self.tracks_for.set_value(None);
    }

    /// Draws what the live events changed within [`REFRESH_EVERY`], once for all the events
    /// that arrive meanwhile: the stage list (the run's view, already updated untracked) and,
    /// if `table`, the predicate table, rebuilt from the events. Each redraw builds the whole
    /// list or table again, and a run's questions and verdicts come faster than that: drawn
    /// on each of cooking prep II's 140 events, the page fell a second behind the worker.
    /// A redraw shows things as they are when it runs; the run's end draws them at once
    /// ([`State::end_run`]) and a cleared run cancels it.
    fn refresh_soon(self, table: bool) {
        let due = self.refresh_due.get_value();
        self.refresh_due.set_value(Some(due.unwrap_or(false) || table));
        if due.is_some() {
            return;
        }
        set_timeout(
            move || {
                if let Some(table) = self.take_refresh() {
                    self.run.notify();
                    if table {
                        self.rebuild_table();
                    }
                }
            },
            REFRESH_EVERY,
        );
    }

    /// The redraw [`State::refresh_soon`] scheduled, if it still is (it no longer is).
    fn take_refresh(self) -> Option<bool> {
        let due = self.refresh_due.get_value();
        self.refresh_due.set_value(None);
        due
    }

    /// The predicate table, rebuilt from the events.
    fn rebuild_table(self) {
        self.predicates.set(self.events.with_value(|e| predicates::table(e)));
    }

    /// Shows a finished run's record: its files, downloads and versions.
    fn show_finished(self, record: Value) {
        let result = RunResult::from_record(&record);
        let record_text = serde_json::to_string_pretty(&record).unwrap_or_default();
        let files = [
            ("domain.pddl", result.domain.clone(), "text/plain"),
            ("problem.pddl", result.problem.clone(), "text/plain"),
            ("plan", result.plan_text(), "text/plain"),
            ("run.json", record_text, "application/json"),
        ];
        let downloads = files
            .into_iter()
            .filter_map(|(name, text, mime)| Some((name, link::blob_url(&text, mime)?)))
            .collect();
        if let Some(events) = record["events"].as_array() {
            self.versions.set(versions::versions(events));
            self.predicates.set(predicates::table(events));
            // The record's table is the final one (the stage list is drawn by `end_run`).
            self.refresh_due.update_value(|due| {
                if let Some(table) = due {
                    *table = false;
                }
            });
            self.events.set_value(events.clone());
        }
        self.finished.set(Some(Finished { result, downloads }));
        self.record.set_value(Some(record));
    }

    /// Asks the worker for the tracks of the run opened read-only: its demonstration from
    /// the share (an uploaded demo it kept), its inputs, or the record's own task and seed.
    fn ask_tracks(self) {
        let (Some(read_only), Some(record)) =
            (self.read_only.get_untracked(), self.record.get_value())
        else {
            return;
        };
        let task = |id: &str, seed: u64, style: &str| RunSource::Task {
            id: id.to_owned(),
            seed,
            style: style.to_owned(),
            fps: RECORDING_FPS,
        };
        let source =
            match (&read_only.demo, &read_only.inputs) {
                (Some(demo), _) => serde_json::from_value::<RunSource>(demo.clone())
                    .map_err(|e| format!("the shared demo cannot be read: {e}")),
                (None, Some(inputs)) => Ok(task(&inputs.task, inputs.seed, &inputs.style)),
                (None, None) => {
                    match (record["demo"]["task"].as_str(), record["demo"]["seed"].as_u64()) {
                        (Some(id), Some(seed)) => Ok(task(id, seed, "human")),
                        _ => Err("this run's demonstration was not kept with it: nothing to draw"
                            .to_owned()),
                    }
                }
            };
        match source {
            Ok(source) => {
                let run = self.next_run.get_untracked();
                self.next_run.set(run + 1);
                self.tracks_for.set_value(Some(run));
                self.viewer.waiting.set(Some("Loading the demonstration to draw the run…".into()));
                self.send(&ToWorker::TracksOf { run, record, source });
            }
            Err(why) => {
                self.viewer.waiting.set(Some(format!("The 3D view cannot be rebuilt: {why}")))
            }
        }
    }

    /// Opens a run read-only (a share, a record file), replayed from its record.
    fn open_shared(self, shared: Shared, origin: String) {
        if self.active.get_untracked().is_some() {
            self.problem.set(Some(Problem {
                kind: "Cannot open it now",
                message: "a run is in progress: cancel it first".into(),
            }));
            return;
        }
        self.clear_run();
        let method = shared.record["method"].as_str().unwrap_or("pddl-art").to_owned();
        let mut view = RunView::new(&method);
        for event in shared.record["events"].as_array().into_iter().flatten() {
            view.apply(event);
        }
        view.stop();
        self.run.set(Some(view));
        let mine = self.engine_version.get_untracked();
        self.notice.set(match &shared.engine_version {
            Some(theirs) if !mine.is_empty() && *theirs != mine => Some(format!(
                "This run was made with engine {theirs}; this page runs engine {mine}. It is shown as recorded; a new run from its inputs may differ."
            )),
            _ => None,
        });
        self.run_inputs.set_value(shared.inputs.clone());
        self.run_demo.set_value(None);
        self.show_finished(shared.record);
        self.read_only.set(Some(ReadOnly {
            origin,
            engine_version: shared.engine_version,
            inputs: shared.inputs,
            demo: shared.demo,
        }));
        self.ask_tracks();
        let fragment = Fragment::parse(&link::location_hash());
        // The time shown is restored once the tracks arrive.
        self.pending_time.set_value(fragment.t.map(|t| (fragment.execution, t)));
        if let Some(v) = fragment.v {
            self.shown_version.set(Some(v));
        }
        if fragment.stage.is_some() {
            self.open_stage.set(fragment.stage);
        }
        link::mark("pddl-art:shared-open");
    }

    /// "Open as a new run": the shared run's inputs (or its demo) become the page's.
    fn fork(self) {
        let Some(read_only) = self.read_only.get_untracked() else { return };
        if let Some(inputs) = &read_only.inputs {
            self.fill(inputs);
        } else if let Some(demo) = read_only.demo {
            match serde_json::from_value::<RunSource>(demo) {
                Ok(source) => {
                    self.upload.set_value(Some(source));
                    self.upload_label.set(Some("the shared run's demo".into()));
                    self.source_kind.set(SourceKind::Upload);
                }
                Err(e) => self.notice.set(Some(format!("the shared demo cannot be read: {e}"))),
            }
        } else {
            self.notice.set(Some(
                "This run's demo was not kept with it: choose a demo to run again.".into(),
            ));
            self.source_kind.set(SourceKind::Upload);
        }
        self.read_only.set(None);
        link::replace_url("/");
    }

    /// Sets the inputs form from `inputs`.
    fn fill(self, inputs: &Inputs) {
        self.source_kind.set(SourceKind::Task);
        self.task.set(inputs.task.clone());
        self.seed.set(inputs.seed.to_string());
        self.provider.set(inputs.provider.clone());
        self.method.set(inputs.method.clone());
    }

    /// Starts the run an inputs link names (saying so when its engine version differs).
    fn start_inputs(self, inputs: &Inputs) {
        let known = self.tasks.with_untracked(|t| t.iter().any(|t| t.id == inputs.task));
        if !known {
            self.problem.set(Some(Problem {
                kind: "Cannot run as asked",
                message: format!(
                    "the link names the task `{}`, which this engine does not have",
                    inputs.task
                ),
            }));
            return;
        }
        self.fill(inputs);
        self.start();
        let mine = self.engine_version.get_untracked();
        if !inputs.engine.is_empty() && inputs.engine != mine {
            self.notice.set(Some(format!(
                "This link was made with engine {}; this page runs engine {mine}, so the run may differ from the one linked.",
                inputs.engine
            )));
        }
    }

    /// Reads the page's URL: a shared run (`/r/ID`) or an inputs link (`?task=...`).
    fn route(self) {
        let path = link::location_path();
        if let Some(id) = share::run_id(&path) {
            let id = id.to_owned();
            leptos::task::spawn_local(async move {
                match share::browser::load(&id).await.and_then(|text| share::read(&text)) {
                    Ok(shared) => self.open_shared(shared, format!("shared run {id}")),
                    Err(message) => self
                        .problem
                        .set(Some(Problem { kind: "The shared run cannot be opened", message })),
                }
            });
            return;
        }
        match Inputs::from_query(&link::location_search()) {
            Ok(Some(inputs)) => self.pending.set_value(Some(inputs)),
            Ok(None) => {}
            Err(message) => self.problem.set(Some(Problem { kind: "Unusable link", message })),
        }
    }

    /// Stores the finished run through the proxy and shows its link.
    fn share_run(self) {
        let Some(record) = self.record.get_value() else { return };
        let demo = self.run_demo.with_value(|d| {
            d.as_ref()
                .filter(|d| demo_bytes(d) <= MAX_SHARED_DEMO_BYTES)
                .and_then(|d| serde_json::to_value(d).ok())
        });
        let inputs = self.run_inputs.get_value();
        let document =
            share::document(&record, inputs.as_ref(), &self.engine_version.get_untracked(), demo)
                .to_string();
        self.share.set(ShareState::Storing);
        leptos::task::spawn_local(async move {
            let state = match share::browser::store(&document).await {
                Ok(url) => ShareState::Stored(link::absolute(&url)),
                Err(e) => ShareState::Failed(e),
            };
            self.share.set(state);
        });
    }

    /// Reads a dropped or picked demo.
    fn take_upload(self, files: Vec<(String, web_sys::File)>) {
        self.reading.set(true);
        self.problem.set(None);
        leptos::task::spawn_local(async move {
            match upload::browser::read(files).await {
                Ok(Upload { label, source }) => {
                    self.upload.set_value(Some(source));
                    self.upload_label.set(Some(label));
                }
                Err(message) => {
                    self.upload.set_value(None);
                    self.upload_label.set(None);
                    self.problem.set(Some(Problem { kind: "Demonstration refused", message }));
                }
            }
            self.reading.set(false);
        });
    }

    /// Opens a run record (or a share document) from a file.
    fn open_file(self, file: web_sys::File) {
        let name = file.name();
        leptos::task::spawn_local(async move {
            match link::file_text(&file).await.and_then(|text| share::read(&text)) {
                Ok(shared) => self.open_shared(shared, name),
                Err(message) => self.problem.set(Some(Problem {
                    kind: "The run record cannot be opened",
                    message: format!("{name}: {message}"),
                })),
            }
        });
    }

    fn can_start(self) -> bool {
        let has_source = match self.source_kind.get() {
            SourceKind::Task => !self.task.get().is_empty(),
            SourceKind::Upload => self.upload_label.get().is_some() && !self.reading.get(),
        };
        self.phase.get() == Phase::Ready && self.active.get().is_none() && has_source
    }

    fn start(self) {
        if !self.can_start() {
            return;
        }
        let seed = match self.seed.get_untracked().trim().parse::<u64>() {
            Ok(seed) => seed,
            Err(_) => {
                self.problem.set(Some(Problem {
                    kind: "Cannot run as asked",
                    message: "the seed must be a whole number from 0".into(),
                }));
                return;
            }
        };
        let run = self.next_run.get_untracked();
        let method = self.method.get_untracked();
        let provider = self.provider.get_untracked();
        let (source, inputs) = match self.source_kind.get_untracked() {
            SourceKind::Task => {
                let inputs = Inputs {
                    task: self.task.get_untracked(),
                    seed,
                    style: "human".into(),
                    provider: provider.clone(),
                    method: method.clone(),
                    engine: self.engine_version.get_untracked(),
                };
                let source = RunSource::Task {
                    id: inputs.task.clone(),
                    seed,
                    style: inputs.style.clone(),
                    fps: RECORDING_FPS,
                };
                (source, Some(inputs))
            }
            SourceKind::Upload => match self.upload.get_value() {
                Some(source) => (source, None),
                None => return,
            },
        };
        self.next_run.set(run + 1);
        self.clear_run();
        self.notice.set(None);
        let demo = match &source {
            RunSource::Task { .. } => None,
            upload => Some(upload.clone()),
        };
        self.run_demo.set_value(demo);
        self.run_inputs.set_value(inputs);
        self.run.set(Some(RunView::new(&method)));
        self.active.set(Some(run));
        let request = StartRun {
            source,
            provider,
            method,
            rounds: 1,
            concurrency: 4,
            seed,
            start_from: None,
        };
        link::mark("pddl-art:run-start");
        self.send(&ToWorker::Start { run, request });
    }

    fn cancel(self) {
        let Some(run) = self.active.get_untracked() else { return };
        self.send(&ToWorker::Cancel { run });
        // A run that does not yield never reads the cancel: restart its worker.
        set_timeout(
            move || {
                if self.mine(run) {
                    self.link.with_value(|l| {
                        if let Some(l) = l {
                            l.terminate();
                        }
                    });
                    self.end_run(Some(Problem {
                        kind: kind_word(FailureKind::Cancelled),
                        message: "the run was stopped (the engine was restarted)".into(),
                    }));
                    self.connect();
                }
            },
            CANCEL_GRACE,
        );
    }
}

impl State {
    /// Asks the proxy for its models (the picker offers them beside the offline providers).
    fn list_models(self) {
        #[cfg(target_arch = "wasm32")]
        wasm_bindgen_futures::spawn_local(async move {
            self.models.set(models::browser::fetch().await);
        });
    }
}

/// The whole page.
#[component]
pub fn App() -> impl IntoView {
    let state = State::new();
    state.connect();
    state.route();
    state.list_models();
    // A shared run's address keeps the time, the stage and the version shown (the time
    // once playback stops: the address is not rewritten every frame).
    Effect::new(move |_| {
        let stage = state.open_stage.get();
        let v = state.shown_version.get();
        let viewer = state.viewer;
        let (playing, lane, frame) = (viewer.playing.get(), viewer.lane.get(), viewer.frame.get());
        if state.read_only.with(Option::is_none) || playing {
            return;
        }
        let t = viewer.tracks.with(|t| {
            t.as_ref().and_then(|t| lane.track(t)).and_then(|t| t.times_s.get(frame).copied())
        });
        let execution = lane == Lane::Execution;
        let fragment = Fragment { t: t.map(f64::from), execution, stage, v }.to_text();
        link::replace_url(&format!("{}{}", link::location_path(), fragment));
    });
    view! {
        <header class="top">
            <h1>"pddl-art"</h1>
            <p class="tagline">"One robot demonstration in; PDDL that a planner solves out."</p>
            <p class="engine" role="status">{move || engine_status(state)}</p>
        </header>
        {move || {
            if state.ever_ready.get() {
                workspace(state).into_any()
            } else {
                loading(state).into_any()
            }
        }}
    }
}

fn engine_status(state: State) -> String {
    match (state.phase.get(), state.active.get()) {
        (Phase::Loading, _) => "Engine: starting…".into(),
        (Phase::Ready, None) => "Engine: ready".into(),
        (Phase::Ready, Some(_)) => "Engine: running".into(),
        (Phase::Broken(_), _) => "Engine: unavailable".into(),
    }
}

fn loading(state: State) -> impl IntoView {
    view! {
        <main id="main" class="loading">
            {move || match state.phase.get() {
                Phase::Broken(reason) => view! {
                    <div class="problem" role="alert">
                        <h2>"The engine cannot start"</h2>
                        <p>{reason}</p>
                    </div>
                }
                .into_any(),
                _ => view! {
                    <div class="boot">
                        <div class="spinner" aria-hidden="true"></div>
                        <p role="status">"Loading the engine (parser, planner, simulator)…"</p>
                    </div>
                }
                .into_any(),
            }}
        </main>
    }
}

fn workspace(state: State) -> impl IntoView {
    view! {
        <main id="main" class="layout">
            {inputs(state)}
            {stages(state)}
            <section class="panel view" aria-labelledby="view-title">
                <h2 id="view-title">"3D view"</h2>
                <ViewerPanel viewer=state.viewer />
            </section>
            {result(state)}
            {predicate_table(state)}
        </main>
    }
}

/// A plan step's text as a button that selects the step everywhere (plan, stages, timeline,
/// predicate table); `index` is from 0.
fn step_button(state: State, index: usize, text: String) -> impl IntoView {
    let selected = move || state.viewer.selected.get() == Some(index);
    view! {
        <button
            type="button"
            class="step-link"
            data-step=index
            class:selected=selected
            aria-pressed=move || if selected() { "true" } else { "false" }
            on:click=move |_| state.viewer.select(if selected() { None } else { Some(index) })
        >
            {text}
        </button>
    }
}

/// The predicate table: per step of the last cross-validated version, its preconditions and
/// effects, their verdicts, the frames compared and the tools called.
fn predicate_table(state: State) -> impl IntoView {
    view! {
        <section class="panel predicates" aria-labelledby="predicates-title">
            <h2 id="predicates-title">"Predicates"</h2>
            {move || {
                let table = state.predicates.get();
                if table.is_empty() {
                    return view! {
                        <p class="placeholder">"Each action's preconditions and effects, checked on the demonstration and the execution, appear here."</p>
                    }
                    .into_any();
                }
                view! {
                    <table id="predicates">
                        <thead>
                            <tr><th scope="col">"Step"</th><th scope="col">"When"</th><th scope="col">"Literal"</th><th scope="col">"Demo vs execution"</th></tr>
                        </thead>
                        {table.into_iter().map(|c| step_rows(state, c)).collect::<Vec<_>>()}
                    </table>
                }
                .into_any()
            }}
        </section>
    }
}

fn step_rows(state: State, c: StepChecks) -> impl IntoView {
    let index = c.step - 1;
    let selected = move || state.viewer.selected.get() == Some(index);
    let span = c.rows.len().max(1) + c.other.len();
    let head = view! {
        <th scope="rowgroup" rowspan=span>
            {step_button(state, index, format!("{}. {}", c.step, c.action))}
            <div class="hint">{format!("demo: {}; execution: {}", c.demo_at, c.execution_at)}</div>
            {(!c.calls.is_empty()).then(|| view! {
                <details class="calls">
                    <summary>{format!("{} tool call{}", c.calls.len(), if c.calls.len() == 1 { "" } else { "s" })}</summary>
                    <ul>
                        {c.calls.iter().map(|call| view! {
                            <li><code>{format!("{}({})", call.name, call.arguments)}</code>" → "
                                {match &call.result {
                                    Ok(r) => view! { <code>{r.clone()}</code> }.into_any(),
                                    Err(e) => view! { <span class="mismatch">{format!("error: {e}")}</span> }.into_any(),
                                }}
                            </li>
                        }).collect::<Vec<_>>()}
                    </ul>
                </details>
            })}
        </th>
    };
    let verdict = |row: &Row| match (&row.mismatch, row.values) {
        (Some(m), _) => view! { <td class="mismatch">{m.clone()}</td> }.into_any(),
        (None, Some((None, _) | (_, None))) => {
            view! { <td class="pending">{row.agreement()}</td> }.into_any()
        }
        (None, _) => view! { <td class="agrees">{row.agreement()}</td> }.into_any(),
    };
    let mut rows: Vec<AnyView> = Vec::new();
    let mut head = Some(head);
    for row in c.rows {
        rows.push(
            view! {
                <tr>
                    {head.take()}
                    <td>{row.side.word()}</td>
                    <td><code>{row.atom.clone()}</code></td>
                    {match &c.no_verdict {
                        Some(why) => view! { <td class="pending">{why.clone()}</td> }.into_any(),
                        None => verdict(&row),
                    }}
                </tr>
            }
            .into_any(),
        );
    }
    if rows.is_empty() {
        rows.push(view! {
            <tr>{head.take()}<td></td><td>"nothing to check"</td><td>{c.no_verdict.clone().unwrap_or_default()}</td></tr>
        }.into_any());
    }
    for m in c.other {
        rows.push(
            view! { <tr><td>"other"</td><td></td><td class="mismatch">{m}</td></tr> }.into_any(),
        );
    }
    view! { <tbody data-step=index class:selected=selected>{rows}</tbody> }
}

/// What the picker says about models: which are offered, or why none is.
fn provider_note(state: State) -> String {
    state.models.with(|c| {
        let mut text = if c.models.is_empty() {
            "No model is offered: the proxy has no API key (set OPENAI_API_KEY, ANTHROPIC_API_KEY or GEMINI_API_KEY where it runs).".to_owned()
        } else if state.provider.get().contains('/') {
            "A model sees the frames and the task, and is asked what the paper's model is asked; its exchanges are in the stages.".to_owned()
        } else {
            format!("{} model(s) through the proxy.", c.models.len())
        };
        for note in &c.notes {
            text.push(' ');
            text.push_str(note);
        }
        let provider = state.provider.get();
        if provider == "oracle" {
            text = format!("{} {text}", ORACLE_NOTE);
        }
        text
    })
}

/// What the page says of a provider that reads the annotations.
const ORACLE_NOTE: &str = "This provider reads the demo's annotated steps (grading data no method sees): an upper bound, not a method to compare.";

fn select_options(
    choices: &'static [(&'static str, &'static str)],
    current: RwSignal<String>,
) -> impl IntoView {
    choices
        .iter()
        .map(|(value, label)| {
            view! { <option value=*value selected=move || current.get() == *value>{*label}</option> }
        })
        .collect::<Vec<_>>()
}

fn inputs(state: State) -> impl IntoView {
    let summary = move || {
        let id = state.task.get();
        state.tasks.with(|tasks| {
            tasks
                .iter()
                .find(|t| t.id == id)
                .map(|t| format!("{} ({})", t.summary, t.difficulty))
                .unwrap_or_default()
        })
    };
    let running = move || state.active.get().is_some();
    view! {
        <section class="panel inputs" aria-labelledby="inputs-title">
            <h2 id="inputs-title">"Inputs"</h2>
            {move || match state.phase.get() {
                Phase::Broken(reason) => Some(view! {
                    <p class="problem" role="alert">
                        <strong>"The engine is unavailable: "</strong>
                        {reason}
                    </p>
                }),
                _ => None,
            }}
            {move || state.read_only.get().map(|r| view! {
                <div class="shared-banner" role="note" id="read-only">
                    <p>
                        <strong>"Read-only: "</strong>
                        {format!("{}, replayed from its record", r.origin)}
                        {r.engine_version.map(|v| format!(" (engine {v})"))}
                    </p>
                    <button type="button" id="fork" on:click=move |_| state.fork()>"Open as a new run"</button>
                </div>
            })}
            {move || state.notice.get().map(|n| view! { <p class="problem notice" id="notice" role="status">{n}</p> })}
            <form on:submit=move |ev: leptos::ev::SubmitEvent| {
                ev.prevent_default();
                state.start();
            }>
                <fieldset class="source">
                    <legend>"Demonstration"</legend>
                    <label class="choice">
                        <input
                            type="radio"
                            name="source"
                            id="source-task"
                            prop:checked=move || state.source_kind.get() == SourceKind::Task
                            on:change=move |_| state.source_kind.set(SourceKind::Task)
                        />
                        "Built-in task"
                    </label>
                    <label class="choice">
                        <input
                            type="radio"
                            name="source"
                            id="source-upload"
                            prop:checked=move || state.source_kind.get() == SourceKind::Upload
                            on:change=move |_| state.source_kind.set(SourceKind::Upload)
                        />
                        "Your demo"
                    </label>
                </fieldset>
                {move || (state.source_kind.get() == SourceKind::Upload).then(|| upload_zone(state))}
                <div class="task-inputs" hidden=move || state.source_kind.get() != SourceKind::Task>
                <label for="task">"Task"</label>
                <select id="task" on:change=move |ev| state.task.set(event_target_value(&ev))>
                    {move || {
                        state
                            .tasks
                            .get()
                            .into_iter()
                            .map(|t| {
                                let id = t.id.clone();
                                view! {
                                    <option value=t.id.clone() selected=move || state.task.get() == id>
                                        {t.name}
                                    </option>
                                }
                            })
                            .collect::<Vec<_>>()
                    }}
                </select>
                <p class="hint" id="task-summary">{summary}</p>
                </div>
                <label for="seed">"Seed"</label>
                <input
                    id="seed"
                    type="number"
                    min="0"
                    step="1"
                    inputmode="numeric"
                    prop:value=move || state.seed.get()
                    on:input=move |ev| state.seed.set(event_target_value(&ev))
                />
                <label for="provider">"Provider"</label>
                <select id="provider" on:change=move |ev| state.provider.set(event_target_value(&ev))>
                    {select_options(&PROVIDERS, state.provider)}
                    {move || {
                        let offered = state.models.with(|c| c.models.clone());
                        (!offered.is_empty()).then(|| view! {
                            <optgroup label="Models through the proxy">
                                {offered.into_iter().map(|m| {
                                    let id = m.id.clone();
                                    view! {
                                        <option value=m.id selected=move || state.provider.get() == id>
                                            {m.label}
                                        </option>
                                    }
                                }).collect::<Vec<_>>()}
                            </optgroup>
                        })
                    }}
                </select>
                <p class="hint" id="provider-note">{move || provider_note(state)}</p>
                <label for="method">"Method"</label>
                <select id="method" on:change=move |ev| state.method.set(event_target_value(&ev))>
                    {select_options(&METHODS, state.method)}
                </select>
                <div class="buttons">
                    <button type="submit" id="start" disabled=move || !state.can_start()>
                        "Start"
                    </button>
                    <button
                        type="button"
                        id="cancel"
                        disabled=move || !running()
                        on:click=move |_| state.cancel()
                    >
                        "Cancel"
                    </button>
                </div>
            </form>
            <div class="open-record">
                <label for="open-record">"Open a run record (run.json)"</label>
                <input
                    id="open-record"
                    type="file"
                    accept=".json,application/json"
                    on:change=move |ev| {
                        let input: web_sys::HtmlInputElement = event_target(&ev);
                        if let Some(file) = input.files().and_then(|l| l.item(0)) {
                            state.open_file(file);
                        }
                        input.set_value("");
                    }
                />
            </div>
        </section>
    }
}

fn upload_zone(state: State) -> impl IntoView {
    let over = RwSignal::new(false);
    // The folder picker's attribute has no typed setter: set it once the input exists.
    let folder = NodeRef::<leptos::html::Input>::new();
    Effect::new(move |_| {
        if let Some(input) = folder.get() {
            let _ = input.set_attribute("webkitdirectory", "");
        }
    });
    let picked = move |ev: leptos::ev::Event| {
        let input: web_sys::HtmlInputElement = event_target(&ev);
        if let Some(list) = input.files() {
            let files = upload::browser::from_list(&list);
            input.set_value("");
            state.take_upload(files);
        }
    };
    let dropped = move |ev: leptos::ev::DragEvent| {
        ev.prevent_default();
        over.set(false);
        let Some(data) = ev.data_transfer() else { return };
        let entries = upload::browser::drop_entries(&data);
        state.reading.set(true);
        leptos::task::spawn_local(async move {
            match upload::browser::from_drop(entries).await {
                Ok(files) => state.take_upload(files),
                Err(message) => {
                    state.reading.set(false);
                    state.problem.set(Some(Problem { kind: "Demonstration refused", message }));
                }
            }
        });
    };
    let status = move || {
        if state.reading.get() {
            "Reading the demo…".to_owned()
        } else {
            state.upload_label.get().unwrap_or_else(|| "No demo chosen yet.".into())
        }
    };
    view! {
        <div
            class=move || if over.get() { "drop-zone over" } else { "drop-zone" }
            id="drop-zone"
            on:dragover=move |ev: leptos::ev::DragEvent| {
                ev.prevent_default();
                over.set(true);
            }
            on:dragleave=move |_| over.set(false)
            on:drop=dropped
        >
            <p>"Drop a demo folder or its .zip here, or choose one:"</p>
            <div class="buttons">
                <label class="button" for="pick-folder">"Folder…"</label>
                <input id="pick-folder" type="file" class="visually-hidden" multiple node_ref=folder on:change=picked />
                <label class="button" for="pick-zip">".zip…"</label>
                <input id="pick-zip" type="file" class="visually-hidden" accept=".zip,application/zip" on:change=picked />
            </div>
            <p class="hint" id="upload-status" role="status">{status}</p>
        </div>
    }
}

fn share_row(state: State) -> impl IntoView {
    let inputs_link = move || {
        state.finished.track();
        state
            .run_inputs
            .get_value()
            .filter(|i| share::OFFLINE_PROVIDERS.contains(&i.provider.as_str()))
            .map(|i| {
                let href = link::absolute(&format!("/{}", i.to_query()));
                view! {
                    <p class="hint">
                        <a id="inputs-link" href=href.clone()>"Inputs link"</a>
                        " replays this offline run from its inputs."
                    </p>
                }
            })
    };
    view! {
        <div class="share">
            <button
                type="button"
                id="share"
                disabled=move || state.share.get() == ShareState::Storing
                on:click=move |_| state.share_run()
            >
                "Share a link"
            </button>
            {move || match state.share.get() {
                ShareState::Idle => None,
                ShareState::Storing => Some(view! { <p class="hint" role="status">"Storing…"</p> }.into_any()),
                ShareState::Stored(url) => Some(view! {
                    <p class="hint" role="status">"Shared: " <a id="share-link" href=url.clone()>{url.clone()}</a></p>
                }.into_any()),
                ShareState::Failed(message) => Some(view! {
                    <p class="problem" role="alert" id="share-problem">{message}</p>
                }.into_any()),
            }}
            {inputs_link}
        </div>
    }
}

fn stages(state: State) -> impl IntoView {
    let status = move || {
        let corrections = state.run.with(|r| r.as_ref().map_or(0, |r| r.corrections));
        let plural = if corrections == 1 { "" } else { "s" };
        match (state.active.get(), state.finished.with(Option::is_some), state.problem.get()) {
            (Some(_), _, _) => "Running…".to_owned(),
            (None, true, _) => format!("Finished ({corrections} correction{plural})"),
            (None, false, Some(p)) => format!("Stopped: {}", p.kind),
            (None, false, None) => "No run yet: pick a task and press Start.".to_owned(),
        }
    };
    view! {
        <section class="panel stages" aria-labelledby="stages-title">
            <h2 id="stages-title">"Stages"</h2>
            <p class="run-status" role="status" aria-live="polite">{status}</p>
            <ol class="stage-list">
                // Keyed: a stage is drawn again only when it changed (an event changes one
                // stage; redrawing all of them on every event made long runs slow).
                <For
                    // The keys only: a stage is copied out of the run when it is drawn.
                    each=move || state.run.with(|run| run.iter().flat_map(|r| r.stages.iter().map(stage_key).enumerate()).collect::<Vec<_>>())
                    key=|(_, key): &(usize, StageKey)| key.clone()
                    children=move |(i, _): (usize, StageKey)| {
                        let stage = state.run.with_untracked(|r| r.as_ref().and_then(|r| r.stages.get(i).cloned()));
                        stage.map(|s| stage_item(state, s))
                    }
                />
            </ol>
            <h3>"Progress"</h3>
            <ul class="notes" id="notes">
                {move || state.notes.get().into_iter().map(|n| view! { <li>{n}</li> }).collect::<Vec<_>>()}
            </ul>
        </section>
    }
}

/// A stage's model exchanges, folded: each message's text, the images sent, the tool calls
/// and results, and the reply.
/// What a stage's drawing depends on: a line added, a line lengthened (a verdict joins its
/// segment's line), a new state or exchange.
type StageKey = (String, &'static str, bool, usize, usize, usize);

fn stage_key(s: &StageRow) -> StageKey {
    let text: usize =
        s.details.iter().map(|d| d.line.len() + d.block.as_ref().map_or(0, String::len)).sum();
    (s.id.clone(), s.state.word(), s.corrected, s.details.len(), text, s.exchanges.len())
}

/// One stage of the list: its head (opens it) and what happened in it.
fn stage_item(state: State, s: StageRow) -> impl IntoView {
    let word = s.state.word();
    let id = s.id.clone();
    let id_open = s.id.clone();
    let open = move || state.open_stage.get().as_deref() == Some(id_open.as_str());
    let pressed = open.clone();
    view! {
        <li class=format!("stage {word}") class:open=open data-stage=s.id.clone() data-state=word>
            <button
                type="button"
                class="stage-head"
                aria-pressed=move || if pressed() { "true" } else { "false" }
                on:click=move |_| state.open_stage.set(Some(id.clone()))
            >
                <span class="stage-name">{s.label()}</span>
                <span class="badge">{word}</span>
            </button>
            <ul class="details">
                {s.details.iter().map(|d| view! {
                    <li>
                        {match d.step {
                            Some(step) => step_button(state, step - 1, d.line.clone()).into_any(),
                            None => d.line.clone().into_any(),
                        }}
                        {d.block.clone().map(|b| view! { <pre class="block" tabindex="0">{b}</pre> })}
                        {d.exchange.clone().map(|x| folded("exchange", "The exchange".into(), move || view! {
                            <pre class="block" tabindex="0">{x.clone()}</pre>
                        }))}
                    </li>
                }).collect::<Vec<_>>()}
            </ul>
            {(!s.exchanges.is_empty()).then(|| messages_view(s.exchanges.clone()))}
        </li>
    }
}

/// A `<details>` whose body is made only once it is opened (the stage list is redrawn on
/// every event: its folded exchanges must cost nothing while closed).
fn folded<V: IntoView + 'static>(
    class: &'static str,
    summary: String,
    body: impl Fn() -> V + Send + Sync + 'static,
) -> impl IntoView {
    let open = RwSignal::new(false);
    view! {
        <details class=class on:toggle=move |ev| {
            open.set(event_target::<web_sys::HtmlDetailsElement>(&ev).open());
        }>
            <summary>{summary}</summary>
            {move || open.get().then(&body)}
        </details>
    }
}

fn messages_view(exchanges: Vec<std::sync::Arc<ExchangeView>>) -> impl IntoView {
    let summary = format!("The model's messages ({} exchange(s))", exchanges.len());
    folded("messages", summary, move || messages_body(&exchanges))
}

fn messages_body(exchanges: &[std::sync::Arc<ExchangeView>]) -> impl IntoView + use<> {
    let message = |m: &MessageView| {
        view! {
            <div class=format!("message {}", m.role)>
                <p class="role">{m.role.clone()}</p>
                {m.parts.iter().map(|p| match p {
                    PartView::Text(t) => view! { <pre class="block" tabindex="0">{t.clone()}</pre> }.into_any(),
                    PartView::Image(Some(url)) => view! {
                        <img class="sent-frame" src=url.clone() alt="a frame sent to the model" loading="lazy" width="160" />
                    }.into_any(),
                    PartView::Image(None) => view! { <p class="hint">"(an image that cannot be shown)"</p> }.into_any(),
                    PartView::Call(c) => view! { <pre class="block tool" tabindex="0">{format!("tool call {c}")}</pre> }.into_any(),
                    PartView::Result(r) => view! { <pre class="block tool" tabindex="0">{format!("tool result {r}")}</pre> }.into_any(),
                }).collect::<Vec<_>>()}
            </div>
        }
    };
    view! {
        <div class="messages-body">
            {exchanges.iter().enumerate().map(|(k, x)| view! {
                <div class="model-exchange">
                    <h4>{format!("Exchange {}", k + 1)}</h4>
                    {x.system.clone().map(|t| view! {
                        <p class="role">"system"</p>
                        <pre class="block" tabindex="0">{t}</pre>
                    })}
                    {x.messages.iter().map(message).collect::<Vec<_>>()}
                    {match &x.reply {
                        Ok(m) => message(m).into_any(),
                        Err(e) => view! { <p class="mismatch">{format!("No reply: {e}")}</p> }.into_any(),
                    }}
                </div>
            }).collect::<Vec<_>>()}
        </div>
    }
}

fn result(state: State) -> impl IntoView {
    view! {
        <section class="panel result" aria-labelledby="result-title">
            <h2 id="result-title">"Result"</h2>
            {move || {
                state.problem.get().map(|p| {
                    let class = if p.kind == kind_word(FailureKind::Cancelled) { "problem notice" } else { "problem" };
                    view! {
                        <div class=class role="alert" id="problem">
                            <strong>{p.kind}": "</strong>
                            <span>{p.message}</span>
                        </div>
                    }
                })
            }}
            {move || match state.finished.get() {
                None => view! { <p class="placeholder">"The final domain, problem and plan appear here."</p> }.into_any(),
                Some(f) => {
                    let steps = f.result.plan.len();
                    view! {
                        <nav class="downloads" aria-label="Downloads">
                            {f.downloads.iter().map(|(name, url)| view! {
                                <a href=url.clone() download=*name>{format!("Download {name}")}</a>
                            }).collect::<Vec<_>>()}
                        </nav>
                        {(!f.result.not_run.is_empty()).then(|| view! {
                            <p class="problem notice">{format!("Not checked: {}", f.result.not_run.join("; "))}</p>
                        })}
                        {share_row(state)}
                        <h3 id="plan-title">{format!("Plan ({steps} step{})", if steps == 1 { "" } else { "s" })}</h3>
                        <ol id="plan" class="plan" aria-labelledby="plan-title">
                            {f.result.plan.iter().enumerate().map(|(i, step)| view! {
                                <li>{step_button(state, i, step.clone())}</li>
                            }).collect::<Vec<_>>()}
                        </ol>
                        {pddl_view::versions_view(state.versions, state.shown_version, f.result.clone())}
                    }
                    .into_any()
                }
            }}
        </section>
    }
}
