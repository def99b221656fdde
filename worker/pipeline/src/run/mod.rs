//! Algorithm 1 as a state machine over async model calls: PDDLGen's draft, stage 1 (syntax,
//! feasibility, initial state, plan vs task), stage 2 (execution, per-action cross-
//! validation), each failed check answered by a minimal correction (a new version), for at
//! most `rounds_per_check` rounds per check. Every step is an event; the events are the run
//! record. Cancellable between any two steps; the host's [`Pause`] is awaited between
//! stages and around every question, so a host with an event loop can read a cancel there.
//!
//! This module holds the runner (asking, versions, re-checks) and PDDLGen's draft; the
//! stages are in `run/stage1.rs` and `run/stage2.rs`, the NL2PLAN baseline in
//! `run/nl2plan.rs`.

use demo::Demo;
use vlm::ToolSet;

use crate::checks::feedback::Feedback;
use crate::checks::predicate_table::Observations;
use crate::checks::symbolic::{Symbolic, SymbolicError};
use crate::checks::tools::Tools;
use crate::checks::{feasibility, syntax};
use crate::providers::{Context, FrameSource, Provider, ProviderError, Reply};
use crate::question::{FrameRef, Question, TaskText};
use crate::reply::{PddlPair, extract_pddl};
use crate::run::cancel::CancelToken;
use crate::run::event::Event;
use crate::run::pause::{NoPause, Pause};
use crate::run::record::{
    DemoRef, FORMAT, Method, ModelFailure, NotRun, RunRecord, RunResult, VERSION,
};
use crate::run::stage::Stage;
use crate::run::version::History;

pub mod cancel;
pub mod event;
pub mod join;
mod nl2plan;
pub mod pause;
pub mod ready;
pub mod record;
pub mod stage;
mod stage1;
mod stage2;
pub mod version;

/// Predicate evaluations in flight at once, unless configured otherwise.
pub const DEFAULT_CONCURRENCY: usize = 4;

/// How to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The method.
    pub method: Method,
    /// Correction rounds per check (the paper: 1).
    pub rounds_per_check: usize,
    /// Predicate evaluations of different steps in flight at once (1: one after another,
    /// as the paper's loop; more saves wall time with a remote model, at the cost of
    /// answers past the first mismatch, which are recorded but unused).
    pub concurrency: usize,
}

impl Default for Config {
    fn default() -> Config {
        Config { method: Method::PddlArt, rounds_per_check: 1, concurrency: DEFAULT_CONCURRENCY }
    }
}

/// What a run starts from.
pub struct Input<'a> {
    /// The task description, action names and objects.
    pub task: TaskText,
    /// The demonstration.
    pub demo: &'a Demo,
    /// The scenario to execute plans in (stage 2), if the demo's scene is built in: the
    /// scene and the robot's action library, never how the task is graded.
    pub scenario: Option<&'a sim::Scenario>,
    /// The user's own draft, checked and corrected instead of asking PDDLGen for one.
    pub start_from: Option<PddlPair>,
}

impl<'a> Input<'a> {
    /// A run on `demo` (its own task text), executing plans in `scenario` if given.
    pub fn new(demo: &'a Demo, scenario: Option<&'a sim::Scenario>) -> Input<'a> {
        Input { task: TaskText::of_demo(demo), demo, scenario, start_from: None }
    }
}

/// Receives each event as it happens (progress display); the record keeps them all.
#[cfg(not(target_arch = "wasm32"))]
pub type EventSink<'a> = &'a mut (dyn FnMut(&Event) + Send);
/// Receives each event as it happens (progress display); the record keeps them all.
#[cfg(target_arch = "wasm32")]
pub type EventSink<'a> = &'a mut dyn FnMut(&Event);

/// Builds a cross-check's question (and the frames to show with a correction) from the
/// runner's state, or `None` when there is nothing to check.
type AskFor<R> = dyn Fn(&R) -> Option<(Question, Vec<FrameRef>)> + Sync;

/// Why a run stopped before the end.
enum Stop {
    Cancelled,
    Reason(String),
    /// The model failed (unreachable, an error reply, a broken stream): the run stops at
    /// once, in the stage it was in, and says so; no correction is asked of a model that
    /// cannot answer.
    Model(ModelFailure),
}

struct Runner<'a, 'b> {
    input: &'a Input<'a>,
    provider: &'a dyn Provider,
    frames: &'a dyn FrameSource,
    config: &'a Config,
    cancel: &'a CancelToken,
    pause: &'a dyn Pause,
    sink: EventSink<'b>,
    events: Vec<Event>,
    history: History,
    /// The latest version's plan (empty: none yet).
    plan: Vec<String>,
    /// The latest execution.
    execution: Option<sim::Execution>,
    /// The latest plan's symbolic trajectory, or why it could not be built (`None`: no
    /// plan yet).
    symbolic: Option<Result<Symbolic, SymbolicError>>,
    /// The predicate tables of the current cross-validation pass (the temporal tool's).
    observed: Observations,
    /// The stage running now (the last one started).
    current: Option<Stage>,
}

/// Runs the pipeline and returns its record, never pausing (for hosts with nothing else to
/// do: native edges and tests).
pub async fn run(
    input: &Input<'_>,
    provider: &dyn Provider,
    frames: &dyn FrameSource,
    config: &Config,
    cancel: &CancelToken,
    sink: EventSink<'_>,
) -> RunRecord {
    run_pausing(input, provider, frames, config, cancel, &NoPause, sink).await
}

/// Runs the pipeline and returns its record, awaiting `pause` between stages and before and
/// after every question, and stopping as cancelled if `cancel` was set meanwhile.
pub async fn run_pausing(
    input: &Input<'_>,
    provider: &dyn Provider,
    frames: &dyn FrameSource,
    config: &Config,
    cancel: &CancelToken,
    pause: &dyn Pause,
    sink: EventSink<'_>,
) -> RunRecord {
    let mut r = Runner {
        input,
        provider,
        frames,
        config,
        cancel,
        pause,
        sink,
        events: Vec::new(),
        history: History::default(),
        plan: Vec::new(),
        execution: None,
        symbolic: None,
        observed: Observations::default(),
        current: None,
    };
    let (stopped, model_failure) = match r.all().await {
        Ok(()) => (None, None),
        Err(Stop::Cancelled) => (Some("cancelled".to_string()), None),
        Err(Stop::Reason(why)) => (Some(why), None),
        Err(Stop::Model(failure)) => (Some(failure.to_string()), Some(failure)),
    };
    let demo = input.demo;
    RunRecord {
        format: FORMAT.into(),
        version: VERSION,
        method: config.method,
        provider: provider.label(),
        rounds_per_check: config.rounds_per_check,
        task: input.task.clone(),
        demo: DemoRef {
            task: demo.meta.task.id.clone(),
            seed: demo.meta.source.seed,
            samples: demo.trajectory.len(),
            frames: demo.frames.len(),
        },
        result: RunResult {
            files: r.history.latest().map(|v| v.files.clone()),
            plan: r.plan.clone(),
            version: r.history.latest().map(|v| v.number),
            not_run: NotRun::of(config.method, &r.events, stopped.as_deref()),
            stopped,
            model_failure,
        },
        events: r.events,
    }
}

/// Runs the pipeline with a provider that answers at once (built-in, scripted, replay): no
/// frames, no cancellation, no progress, no executor. `None` if the provider waited.
pub fn at_once(input: &Input<'_>, provider: &dyn Provider, config: &Config) -> Option<RunRecord> {
    ready::now(run(input, provider, &crate::NoFrames, config, &CancelToken::new(), &mut |_| {}))
}

impl Runner<'_, '_> {
    fn emit(&mut self, e: Event) {
        if let Event::StageStarted { stage } = &e {
            self.current = Some(*stage);
        }
        (self.sink)(&e);
        self.events.push(e);
    }

    /// Ends `stage`: passed or not, with a note.
    fn finished(&mut self, stage: Stage, passed: bool, note: impl Into<String>) {
        self.emit(Event::StageFinished { stage, passed, note: note.into(), not_run: false });
    }

    /// Ends `stage` as a failure whose check could not run at all, saying why.
    fn not_run(&mut self, stage: Stage, reason: impl Into<String>) {
        self.emit(Event::StageFinished {
            stage,
            passed: false,
            note: reason.into(),
            not_run: true,
        });
    }

    fn check_cancel(&self) -> Result<(), Stop> {
        if self.cancel.is_cancelled() { Err(Stop::Cancelled) } else { Ok(()) }
    }

    /// A yield point: the host's turn, then the cancel check.
    async fn pause(&self) -> Result<(), Stop> {
        self.pause.pause().await;
        self.check_cancel()
    }

    fn files(&self) -> Result<PddlPair, Stop> {
        self.history
            .latest()
            .map(|v| v.files.clone())
            .ok_or_else(|| Stop::Reason("no PDDL yet".into()))
    }

    fn version(&self) -> usize {
        self.history.latest().map_or(0, |v| v.number)
    }

    fn context(&self) -> Context<'_> {
        Context {
            frames: self.frames,
            demo: self.input.demo,
            scene: self.input.scenario.map(|t| &t.scene),
            execution: self.execution.as_ref(),
            pause: self.pause,
            cancel: Some(self.cancel),
        }
    }

    /// Asks the provider, records the exchange, and returns the reply text.
    async fn ask(&mut self, question: Question) -> Result<Option<String>, Stop> {
        Ok(self.ask_all(vec![question]).await?.pop().flatten())
    }

    /// Asks several questions at once (bounded by the caller), records each exchange in the
    /// questions' order, and returns the reply texts in that order.
    async fn ask_all(&mut self, questions: Vec<Question>) -> Result<Vec<Option<String>>, Stop> {
        self.pause().await?;
        let replies: Vec<Result<Reply, _>> = {
            let scene = self.input.scenario.map(|t| &t.scene);
            let mut tools: Vec<Tools<'_>> = questions
                .iter()
                .map(|_| Tools {
                    demo: self.input.demo,
                    execution: self.execution.as_ref(),
                    scene,
                    symbolic: self.symbolic.as_ref().and_then(|s| s.as_ref().ok()),
                    observed: Some(&self.observed),
                })
                .collect();
            let context = self.context();
            let futures = questions
                .iter()
                .zip(tools.iter_mut())
                .map(|(q, t)| {
                    let t: &mut dyn ToolSet = t;
                    self.provider.ask(q, t, context)
                })
                .collect();
            join::all(futures).await
        };
        let mut texts = Vec::new();
        let mut failure = None;
        for (question, reply) in questions.into_iter().zip(replies) {
            texts.push(reply.as_ref().ok().map(|r| r.text.clone()));
            if let (Err(ProviderError::Model(error)), None) = (&reply, &failure) {
                failure = Some(error.clone());
            }
            self.emit(Event::Asked { question, reply });
        }
        self.pause().await?;
        if let Some(error) = failure {
            let stage = self.current.unwrap_or(Stage::Generate);
            let failure = ModelFailure { stage, error };
            self.not_run(stage, failure.to_string());
            return Err(Stop::Model(failure));
        }
        Ok(texts)
    }

    async fn all(&mut self) -> Result<(), Stop> {
        if self.config.method == Method::Nl2Plan {
            return self.nl2plan().await;
        }
        self.generate().await?;
        if self.config.method == Method::ZeroShot {
            // No checks, no corrections: just the planner's verdict, for evaluation.
            self.check_syntax();
            self.plan_latest()?;
            return Ok(());
        }
        self.pause().await?;
        self.stage_syntax().await?;
        self.pause().await?;
        self.stage_feasibility().await?;
        self.pause().await?;
        self.stage_initial_state().await?;
        self.pause().await?;
        self.stage_plan_semantics().await?;
        if self.config.method == Method::PddlArt {
            self.pause().await?;
            self.stage_execution().await?;
            self.pause().await?;
            self.stage_cross_validation().await?;
        }
        Ok(())
    }

    async fn generate(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::Generate });
        if let Some(files) = self.input.start_from.clone() {
            let version = self.history.push(files, None);
            self.emit_version(version);
            self.finished(Stage::Generate, true, "the user's own files");
            return Ok(());
        }
        let keyframes = crate::question::keyframes(self.input.demo);
        let mut previous_error = None;
        for round in 0..=self.config.rounds_per_check {
            if round > 0 {
                self.emit(Event::Correction { check: Stage::Generate, round });
            }
            let question = Question::Generate {
                task: self.input.task.clone(),
                keyframes: keyframes.clone(),
                previous_error: previous_error.take(),
            };
            let Some(text) = self.ask(question).await? else { continue };
            match extract_pddl(&text, None) {
                Ok(files) => {
                    let version = self.history.push(files, None);
                    self.emit_version(version);
                    self.finished(Stage::Generate, true, "");
                    return Ok(());
                }
                Err(e) => {
                    self.emit(Event::UnusableReply { reason: e.to_string() });
                    previous_error = Some(e.to_string());
                }
            }
        }
        self.finished(Stage::Generate, false, "no usable draft");
        Err(Stop::Reason("PDDLGen gave no usable draft".into()))
    }

    fn emit_version(&mut self, number: usize) {
        if let Some(v) = self.history.versions.get(number).cloned() {
            self.emit(Event::Version { version: v });
        }
    }

    /// Asks for the smallest change that fixes what `check` found; true if a new version
    /// was made.
    async fn correct(
        &mut self,
        check: Stage,
        round: usize,
        feedback: Feedback,
        frames: Vec<FrameRef>,
    ) -> Result<bool, Stop> {
        self.emit(Event::Correction { check, round });
        let current = self.files()?;
        let question = Question::Correct {
            task: self.input.task.clone(),
            check,
            domain: current.domain.clone(),
            problem: current.problem.clone(),
            feedback,
            frames,
        };
        let Some(text) = self.ask(question).await? else { return Ok(false) };
        match extract_pddl(&text, Some(&current)) {
            Ok(files) => {
                let version = self.history.push(files, Some(check));
                self.emit_version(version);
                Ok(true)
            }
            Err(e) => {
                self.emit(Event::UnusableReply { reason: e.to_string() });
                Ok(false)
            }
        }
    }

    fn check_syntax(&mut self) -> bool {
        let Ok(files) = self.files() else { return false };
        let report = syntax::check(&files);
        let ok = report.ok;
        let version = self.version();
        self.emit(Event::Syntax { version, report });
        ok
    }

    /// Plans on the latest version (its syntax must be fine); sets `plan`. What to tell
    /// PDDLGen if there is no usable plan.
    fn plan_latest(&mut self) -> Result<Option<Feedback>, Stop> {
        self.plan.clear();
        self.symbolic = None;
        let files = self.files()?;
        let cancel = self.cancel.clone();
        let mut poll = move || cancel.is_cancelled();
        match feasibility::check(&files, &mut poll) {
            Ok(feasibility::Planned { report, task, ops, feedback }) => {
                self.check_cancel()?;
                if report.ok {
                    self.plan = report.plan.clone();
                    self.symbolic = Some(Symbolic::new(&task, &ops));
                }
                let version = self.version();
                self.emit(Event::Planner { version, report });
                Ok(feedback)
            }
            Err(e) => Ok(Some(Feedback::PlannerFailed { reason: e.to_string() })),
        }
    }

    /// Re-runs syntax and feasibility on a corrected version (no corrections of their own).
    fn recheck(&mut self) -> Result<bool, Stop> {
        if !self.check_syntax() {
            self.plan.clear();
            return Ok(false);
        }
        Ok(self.plan_latest()?.is_none())
    }
}
