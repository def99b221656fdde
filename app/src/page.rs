//! The page: inputs, the live stages, the result. One [`State`] of signals, fed by the
//! worker's messages ([`State::receive`]) and the user's buttons.

use std::time::Duration;

use leptos::prelude::*;
use protocol::{FailureKind, FromWorker, RunProgress, RunSource, StartRun, TaskSummary, ToWorker};

use crate::link::{self, Incoming, Link};
use crate::model::{RunResult, RunView};
use crate::viewer::{Viewer, ViewerPanel};

/// The worker's script, beside index.html.
const WORKER_URL: &str = "./worker.js";
/// How long a cancelled run may take to stop before its worker is restarted.
const CANCEL_GRACE: Duration = Duration::from_millis(500);

const PROVIDERS: [(&str, &str); 2] =
    [("builtin", "Offline (built-in)"), ("builtin-mistakes", "Simulated mistakes (offline)")];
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
struct Finished {
    result: RunResult,
    downloads: Vec<(&'static str, String)>,
}

#[derive(Clone, Copy)]
struct State {
    phase: RwSignal<Phase>,
    ever_ready: RwSignal<bool>,
    tasks: RwSignal<Vec<TaskSummary>>,
    task: RwSignal<String>,
    seed: RwSignal<String>,
    provider: RwSignal<String>,
    method: RwSignal<String>,
    next_run: RwSignal<u64>,
    active: RwSignal<Option<u64>>,
    run: RwSignal<Option<RunView>>,
    notes: RwSignal<Vec<String>>,
    finished: RwSignal<Option<Finished>>,
    problem: RwSignal<Option<Problem>>,
    link: StoredValue<Option<Link>, LocalStorage>,
    /// The 3D view's and timeline's state (the selected step is `viewer.selected`).
    viewer: Viewer,
}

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
        RunProgress::Rendering { done, total } => format!("Rendering frames: {done} of {total}"),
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
            tasks: RwSignal::new(Vec::new()),
            task: RwSignal::new(String::new()),
            seed: RwSignal::new("0".into()),
            provider: RwSignal::new("builtin".into()),
            method: RwSignal::new("pddl-art".into()),
            next_run: RwSignal::new(1),
            active: RwSignal::new(None),
            run: RwSignal::new(None),
            notes: RwSignal::new(Vec::new()),
            finished: RwSignal::new(None),
            problem: RwSignal::new(None),
            link: StoredValue::new_local(None),
            viewer: Viewer::new(),
        }
    }

    /// Starts (or restarts) the worker.
    fn connect(self) {
        self.phase.set(Phase::Loading);
        self.link.set_value(None);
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
            FromWorker::Ready { .. } => {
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
                self.tasks.set(tasks);
            }
            FromWorker::Progress { run, progress } if self.mine(run) => {
                self.notes.update(|n| n.push(progress_text(&progress)));
            }
            FromWorker::Event { run, event } if self.mine(run) => {
                self.run.update(|r| {
                    if let Some(r) = r {
                        r.apply(&event);
                    }
                });
            }
            FromWorker::Finished { run, record } if self.mine(run) => {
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
                self.finished.set(Some(Finished { result, downloads }));
                self.end_run(None);
                link::mark("pddl-art:run-finished");
            }
            // After the record: the latest run's tracks, for the 3D view.
            FromWorker::Tracks { run, tracks } if run + 1 == self.next_run.get_untracked() => {
                self.viewer.load(*tracks);
                link::mark("pddl-art:tracks");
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

    fn can_start(self) -> bool {
        self.phase.get() == Phase::Ready
            && self.active.get().is_none()
            && !self.task.get().is_empty()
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
        self.next_run.set(run + 1);
        let method = self.method.get_untracked();
        self.clear_downloads();
        self.problem.set(None);
        self.notes.set(Vec::new());
        self.run.set(Some(RunView::new(&method)));
        self.viewer.clear();
        self.active.set(Some(run));
        let request = StartRun {
            source: RunSource::Task {
                id: self.task.get_untracked(),
                seed,
                style: "human".into(),
                fps: 5.0,
            },
            provider: self.provider.get_untracked(),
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

/// The whole page.
#[component]
pub fn App() -> impl IntoView {
    let state = State::new();
    state.connect();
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
        </main>
    }
}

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
            <form on:submit=move |ev: leptos::ev::SubmitEvent| {
                ev.prevent_default();
                state.start();
            }>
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
                </select>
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
        </section>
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
                {move || {
                    state.run.with(|run| {
                        run.iter()
                            .flat_map(|r| r.stages.iter())
                            .map(|s| {
                                let word = s.state.word();
                                view! {
                                    <li class=format!("stage {word}") data-stage=s.id.clone() data-state=word>
                                        <div class="stage-head">
                                            <span class="stage-name">{s.label()}</span>
                                            <span class="badge">{word}</span>
                                        </div>
                                        <ul class="details">
                                            {s.details.iter().map(|d| view! {
                                                <li>
                                                    {d.line.clone()}
                                                    {d.block.clone().map(|b| view! { <pre class="block" tabindex="0">{b}</pre> })}
                                                </li>
                                            }).collect::<Vec<_>>()}
                                        </ul>
                                    </li>
                                }
                            })
                            .collect::<Vec<_>>()
                    })
                }}
            </ol>
            <h3>"Progress"</h3>
            <ul class="notes" id="notes">
                {move || state.notes.get().into_iter().map(|n| view! { <li>{n}</li> }).collect::<Vec<_>>()}
            </ul>
        </section>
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
                        <h3 id="plan-title">{format!("Plan ({steps} step{})", if steps == 1 { "" } else { "s" })}</h3>
                        <pre id="plan" aria-labelledby="plan-title" tabindex="0">{f.result.plan_text()}</pre>
                        <h3 id="domain-title">"domain.pddl"</h3>
                        <pre id="domain" aria-labelledby="domain-title" tabindex="0">{f.result.domain}</pre>
                        <h3 id="problem-title">"problem.pddl"</h3>
                        <pre id="problem-pddl" aria-labelledby="problem-title" tabindex="0">{f.result.problem}</pre>
                    }
                    .into_any()
                }
            }}
        </section>
    }
}
