//! Algorithm 1 as a state machine over async model calls: PDDLGen's draft, stage 1 (syntax,
//! feasibility, initial state, plan vs task), stage 2 (execution, per-action cross-
//! validation), each failed check answered by a minimal correction (a new version), for at
//! most `rounds_per_check` rounds per check. Every step is an event; the events are the run
//! record. Cancellable between any two steps.

use demo::Demo;
use vlm::ToolSet;

use crate::cancel::CancelToken;
use crate::event::{Event, Stage};
use crate::provider::{Context, FrameSource, Provider, Reply};
use crate::question::{Check, FrameRef, Question, TaskText};
use crate::record::{DemoRef, FORMAT, Method, RunRecord, RunResult, VERSION};
use crate::reply::{PddlPair, extract_pddl, extract_verdict};
use crate::symbolic::Symbolic;
use crate::tools::Tools;
use crate::version::History;
use crate::{cross_validation, execution, feasibility, syntax};

mod nl2plan;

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
    /// The simulated task to execute plans in (stage 2), if the demo's scene is built in.
    pub sim_task: Option<&'a sim::Task>,
    /// The user's own draft, checked and corrected instead of asking PDDLGen for one.
    pub start_from: Option<PddlPair>,
}

impl<'a> Input<'a> {
    /// A run on `demo` (its own task text), executing plans in `sim_task` if given.
    pub fn new(demo: &'a Demo, sim_task: Option<&'a sim::Task>) -> Input<'a> {
        Input { task: TaskText::of_demo(demo), demo, sim_task, start_from: None }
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
}

struct Runner<'a, 'b> {
    input: &'a Input<'a>,
    provider: &'a dyn Provider,
    frames: &'a dyn FrameSource,
    config: &'a Config,
    cancel: &'a CancelToken,
    sink: EventSink<'b>,
    events: Vec<Event>,
    history: History,
    /// The latest version's plan (empty: none yet).
    plan: Vec<String>,
    /// The latest execution.
    execution: Option<sim::Execution>,
    /// The latest plan's symbolic trajectory and its ground task.
    symbolic: Option<Symbolic>,
}

/// Runs the pipeline and returns its record.
pub async fn run(
    input: &Input<'_>,
    provider: &dyn Provider,
    frames: &dyn FrameSource,
    config: &Config,
    cancel: &CancelToken,
    sink: EventSink<'_>,
) -> RunRecord {
    let mut r = Runner {
        input,
        provider,
        frames,
        config,
        cancel,
        sink,
        events: Vec::new(),
        history: History::default(),
        plan: Vec::new(),
        execution: None,
        symbolic: None,
    };
    let stopped = match r.all().await {
        Ok(()) => None,
        Err(Stop::Cancelled) => Some("cancelled".to_string()),
        Err(Stop::Reason(why)) => Some(why),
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
            stopped,
        },
        events: r.events,
    }
}

impl Runner<'_, '_> {
    fn emit(&mut self, e: Event) {
        (self.sink)(&e);
        self.events.push(e);
    }

    fn check_cancel(&self) -> Result<(), Stop> {
        if self.cancel.is_cancelled() { Err(Stop::Cancelled) } else { Ok(()) }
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
            scene: self.input.sim_task.map(|t| &t.scene),
            execution: self.execution.as_ref(),
        }
    }

    /// Asks the provider, records the exchange, and returns the reply text.
    async fn ask(&mut self, question: Question) -> Result<Option<String>, Stop> {
        self.check_cancel()?;
        let mut tools = Tools {
            demo: self.input.demo,
            execution: self.execution.as_ref(),
            scene: self.input.sim_task.map(|t| &t.scene),
            symbolic: self.symbolic.as_ref(),
        };
        let reply: Result<Reply, _> = {
            let tools: &mut dyn ToolSet = &mut tools;
            self.provider.ask(&question, tools, self.context()).await
        };
        let text = reply.as_ref().ok().map(|r| r.text.clone());
        self.emit(Event::Asked { question, reply });
        self.check_cancel()?;
        Ok(text)
    }

    /// Asks several questions at once (bounded by the caller), records each exchange in the
    /// questions' order, and returns the reply texts in that order.
    async fn ask_all(&mut self, questions: Vec<Question>) -> Result<Vec<Option<String>>, Stop> {
        self.check_cancel()?;
        let replies: Vec<Result<Reply, _>> = {
            let scene = self.input.sim_task.map(|t| &t.scene);
            let mut tools: Vec<Tools<'_>> = questions
                .iter()
                .map(|_| Tools {
                    demo: self.input.demo,
                    execution: self.execution.as_ref(),
                    scene,
                    symbolic: self.symbolic.as_ref(),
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
            crate::join::all(futures).await
        };
        let mut texts = Vec::new();
        for (question, reply) in questions.into_iter().zip(replies) {
            texts.push(reply.as_ref().ok().map(|r| r.text.clone()));
            self.emit(Event::Asked { question, reply });
        }
        self.check_cancel()?;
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
        self.stage_syntax().await?;
        self.stage_feasibility().await?;
        self.stage_initial_state().await?;
        self.stage_plan_semantics().await?;
        if self.config.method == Method::PddlArt {
            self.stage_execution().await?;
            self.stage_cross_validation().await?;
        }
        Ok(())
    }

    async fn generate(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::Generate });
        if let Some(files) = self.input.start_from.clone() {
            let version = self.history.push(files, None);
            self.emit_version(version);
            self.emit(Event::StageFinished {
                stage: Stage::Generate,
                passed: true,
                note: "the user's own files".into(),
            });
            return Ok(());
        }
        let keyframes = crate::evaluate::keyframes(self.input.demo);
        let mut previous_error = None;
        for round in 0..=self.config.rounds_per_check {
            if round > 0 {
                self.emit(Event::Correction { check: Check::Reply, round });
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
                    self.emit(Event::StageFinished {
                        stage: Stage::Generate,
                        passed: true,
                        note: String::new(),
                    });
                    return Ok(());
                }
                Err(e) => {
                    self.emit(Event::UnusableReply { reason: e.to_string() });
                    previous_error = Some(e.to_string());
                }
            }
        }
        self.emit(Event::StageFinished {
            stage: Stage::Generate,
            passed: false,
            note: "no usable draft".into(),
        });
        Err(Stop::Reason("PDDLGen gave no usable draft".into()))
    }

    fn emit_version(&mut self, number: usize) {
        if let Some(v) = self.history.versions.get(number).cloned() {
            self.emit(Event::Version { version: v });
        }
    }

    /// Asks for the smallest change that fixes `check`; true if a new version was made.
    async fn correct(
        &mut self,
        check: Check,
        round: usize,
        feedback: String,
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

    /// Plans on the latest version (its syntax must be fine); sets `plan`.
    fn plan_latest(&mut self) -> Result<Option<String>, Stop> {
        self.plan.clear();
        self.symbolic = None;
        let files = self.files()?;
        let cancel = self.cancel.clone();
        let mut poll = move || cancel.is_cancelled();
        match feasibility::check(&files, &mut poll) {
            Ok((report, task)) => {
                self.check_cancel()?;
                let feedback = (!report.ok).then(|| report.feedback.clone());
                if report.ok {
                    self.plan = report.plan.clone();
                    self.symbolic = Symbolic::new(&task, &self.plan).ok();
                }
                let version = self.version();
                self.emit(Event::Planner { version, report });
                Ok(feedback)
            }
            Err(e) => Ok(Some(format!("The planner could not run on these files: {e}"))),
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

    async fn stage_syntax(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::Syntax });
        let mut round = 0;
        loop {
            if self.check_syntax() {
                self.emit(Event::StageFinished {
                    stage: Stage::Syntax,
                    passed: true,
                    note: String::new(),
                });
                return Ok(());
            }
            round += 1;
            if round > self.config.rounds_per_check {
                self.emit(Event::StageFinished {
                    stage: Stage::Syntax,
                    passed: false,
                    note: "errors remain".into(),
                });
                return Err(Stop::Reason("the files still have syntax errors".into()));
            }
            let rendered = self
                .events
                .iter()
                .rev()
                .find_map(|e| match e {
                    Event::Syntax { report, .. } => Some(report.rendered.clone()),
                    _ => None,
                })
                .unwrap_or_default();
            let feedback = format!("The PDDL parser and checker report:\n{rendered}");
            self.correct(Check::Syntax, round, feedback, Vec::new()).await?;
        }
    }

    async fn stage_feasibility(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::Feasibility });
        let mut feedback = self.plan_latest()?;
        let mut round = 0;
        while let Some(why) = feedback {
            round += 1;
            if round > self.config.rounds_per_check {
                self.emit(Event::StageFinished {
                    stage: Stage::Feasibility,
                    passed: false,
                    note: why,
                });
                return Err(Stop::Reason("no plan".into()));
            }
            if !self.correct(Check::Feasibility, round, why.clone(), Vec::new()).await? {
                feedback = Some(why);
                continue;
            }
            feedback = if self.check_syntax() {
                self.plan_latest()?
            } else {
                Some("the corrected files have syntax errors".into())
            };
        }
        self.emit(Event::StageFinished {
            stage: Stage::Feasibility,
            passed: true,
            note: String::new(),
        });
        Ok(())
    }

    /// A cross-check answered by a verdict: asks, corrects on mismatches, re-plans.
    async fn verdict_stage(
        &mut self,
        stage: Stage,
        check: Check,
        make: &AskFor<Self>,
    ) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage });
        let mut round = 0;
        loop {
            let Some((question, frames)) = make(self) else {
                self.emit(Event::StageFinished {
                    stage,
                    passed: true,
                    note: "skipped: nothing to check against".into(),
                });
                return Ok(());
            };
            let Some(text) = self.ask(question).await? else {
                self.emit(Event::StageFinished {
                    stage,
                    passed: false,
                    note: "the model did not answer".into(),
                });
                return Ok(());
            };
            let version = self.version();
            let mismatches = match extract_verdict(&text) {
                Ok(v) => v.mismatches,
                Err(e) => {
                    self.emit(Event::UnusableReply { reason: e.to_string() });
                    self.emit(Event::StageFinished {
                        stage,
                        passed: false,
                        note: "unusable verdict".into(),
                    });
                    return Ok(());
                }
            };
            self.emit(Event::Verdict {
                stage,
                version,
                step: None,
                mismatches: mismatches.clone(),
            });
            if mismatches.is_empty() {
                self.emit(Event::StageFinished { stage, passed: true, note: String::new() });
                return Ok(());
            }
            round += 1;
            if round > self.config.rounds_per_check {
                self.emit(Event::StageFinished {
                    stage,
                    passed: false,
                    note: "mismatches remain".into(),
                });
                return Ok(());
            }
            let feedback = format!(
                "The {} found these mismatches:\n- {}",
                check.describe(),
                mismatches.join("\n- ")
            );
            if self.correct(check, round, feedback, frames).await? && !self.recheck()? {
                self.emit(Event::StageFinished {
                    stage,
                    passed: false,
                    note: "the correction broke the files".into(),
                });
                return Err(Stop::Reason(format!(
                    "the {} correction left no plan",
                    check.describe()
                )));
            }
            if round == self.config.rounds_per_check {
                // The model is asked again only while rounds remain.
                let note = format!(
                    "corrected in round {round}; not re-checked (the round limit is reached)"
                );
                self.emit(Event::StageFinished { stage, passed: true, note });
                return Ok(());
            }
        }
    }

    async fn stage_initial_state(&mut self) -> Result<(), Stop> {
        let make = |r: &Self| {
            let demo = r.input.demo;
            let f = demo.frames.first()?;
            let frame = FrameRef::Demo { index: f.index, sample: f.sample };
            let problem = r.files().ok()?.problem;
            Some((
                Question::InitialState { task: r.input.task.clone(), problem, frame },
                vec![frame],
            ))
        };
        self.verdict_stage(Stage::InitialState, Check::InitialState, &make).await
    }

    async fn stage_plan_semantics(&mut self) -> Result<(), Stop> {
        let make = |r: &Self| {
            (!r.plan.is_empty()).then(|| {
                (
                    Question::PlanSemantics { task: r.input.task.clone(), plan: r.plan.clone() },
                    Vec::new(),
                )
            })
        };
        self.verdict_stage(Stage::PlanSemantics, Check::PlanSemantics, &make).await
    }

    fn execute(&mut self) -> Result<Option<String>, Stop> {
        let Some(task) = self.input.sim_task else { return Ok(None) };
        match execution::check(task, &self.plan) {
            Ok((report, run)) => {
                let feedback = (!report.ok).then(|| report.feedback.clone());
                let version = self.version();
                self.emit(Event::Executed { version, plan: self.plan.clone(), report });
                self.execution = Some(run);
                Ok(feedback)
            }
            Err(e) => Err(Stop::Reason(e.to_string())),
        }
    }

    async fn stage_execution(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::Execution });
        if self.input.sim_task.is_none() {
            self.emit(Event::StageFinished {
                stage: Stage::Execution,
                passed: false,
                note:
                    "skipped: the demo's scene is not a built-in one, so plans cannot be executed"
                        .into(),
            });
            return Ok(());
        }
        let mut feedback = self.execute()?;
        let mut round = 0;
        while let Some(why) = feedback {
            round += 1;
            if round > self.config.rounds_per_check {
                self.emit(Event::StageFinished {
                    stage: Stage::Execution,
                    passed: false,
                    note: "the plan still fails".into(),
                });
                return Ok(());
            }
            if !self.correct(Check::Execution, round, why.clone(), Vec::new()).await? {
                feedback = Some(why);
                continue;
            }
            if !self.recheck()? {
                self.emit(Event::StageFinished {
                    stage: Stage::Execution,
                    passed: false,
                    note: "the correction left no plan".into(),
                });
                return Err(Stop::Reason("the execution correction left no plan".into()));
            }
            feedback = self.execute()?;
        }
        self.emit(Event::StageFinished {
            stage: Stage::Execution,
            passed: true,
            note: String::new(),
        });
        Ok(())
    }

    async fn stage_cross_validation(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::CrossValidation });
        let (Some(task), Some(run), Some(sym)) =
            (self.input.sim_task, self.execution.as_ref(), self.symbolic.as_ref())
        else {
            self.emit(Event::StageFinished {
                stage: Stage::CrossValidation,
                passed: false,
                note: "skipped: no execution to compare".into(),
            });
            return Ok(());
        };
        if run.failure.is_some() {
            self.emit(Event::StageFinished {
                stage: Stage::CrossValidation,
                passed: false,
                note: "skipped: the plan does not execute".into(),
            });
            return Ok(());
        }
        let pairs = match cross_validation::questions(
            &self.input.task,
            self.input.demo,
            &task.scene,
            run,
            sym,
        ) {
            Ok(p) => p,
            Err(e) => {
                self.emit(Event::StageFinished {
                    stage: Stage::CrossValidation,
                    passed: false,
                    note: format!("no segments: {e}"),
                });
                return Ok(());
            }
        };
        // Steps are evaluated `concurrency` at a time; the answers are handled in step order
        // and the first mismatch is corrected (Algorithm 1's `break`): answers after it in
        // the same batch are recorded but not used.
        let mut steps = pairs.into_iter().enumerate().peekable();
        while steps.peek().is_some() {
            let mut batch = Vec::new();
            while batch.len() < self.config.concurrency.max(1) {
                let Some((k, (segment, question))) = steps.next() else { break };
                let step = k + 1;
                let cost = segment.cost_per_sample;
                self.emit(Event::Segment { step, segment });
                if cost > cross_validation::MAX_MATCH_COST {
                    // No demo segment moves like this step: nothing to cross-validate it
                    // against.
                    let version = self.version();
                    self.emit(Event::Unmatched { step, version, cost_per_sample: cost });
                    continue;
                }
                batch.push((k, question));
            }
            let questions: Vec<Question> = batch.iter().map(|(_, q)| q.clone()).collect();
            let answers = self.ask_all(questions).await?;
            for ((k, question), text) in batch.into_iter().zip(answers) {
                let step = k + 1;
                let Some(text) = text else { continue };
                let version = self.version();
                let mismatches = match extract_verdict(&text) {
                    Ok(v) => v.mismatches,
                    Err(e) => {
                        self.emit(Event::UnusableReply { reason: e.to_string() });
                        continue;
                    }
                };
                self.emit(Event::Verdict {
                    stage: Stage::CrossValidation,
                    version,
                    step: Some(step),
                    mismatches: mismatches.clone(),
                });
                if mismatches.is_empty() {
                    continue;
                }
                if self.config.rounds_per_check == 0 {
                    break;
                }
                let Question::EvaluatePredicates { demo, execution, action, .. } = question else {
                    continue;
                };
                let frames = vec![demo[0], demo[1], execution[0], execution[1]];
                let prefix = self.plan.iter().take(k).cloned().collect::<Vec<_>>().join(" ");
                let feedback = format!(
                    "Cross-validating step {step}, `{action}`, against the demonstration found predicates whose values differ between the demonstration and the execution:\n- {}\nThe steps before it: {}.",
                    mismatches.join("\n- "),
                    if prefix.is_empty() { "none" } else { &prefix }
                );
                if self.correct(Check::CrossValidation, 1, feedback, frames).await?
                    && !self.recheck()?
                {
                    self.emit(Event::StageFinished {
                        stage: Stage::CrossValidation,
                        passed: false,
                        note: "the correction left no plan".into(),
                    });
                    return Err(Stop::Reason(
                        "the cross-validation correction left no plan".into(),
                    ));
                }
                self.emit(Event::StageFinished {
                    stage: Stage::CrossValidation,
                    passed: false,
                    note: format!("corrected after step {step}"),
                });
                return Ok(());
            }
        }
        self.emit(Event::StageFinished {
            stage: Stage::CrossValidation,
            passed: true,
            note: String::new(),
        });
        Ok(())
    }
}
