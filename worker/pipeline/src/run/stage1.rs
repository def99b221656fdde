//! Stage 1 of Algorithm 1: the syntax check (our checker) and planning feasibility (our
//! planner: no plan or the empty plan is an error), each with its corrections, then the
//! initial-state and plan-vs-task cross-checks answered by a verdict.

use super::{AskFor, Runner, Stop};
use crate::checks::feedback::Feedback;
use crate::question::{FrameRef, Question};
use crate::reply::extract_verdict;
use crate::run::event::Event;
use crate::run::stage::Stage;

impl Runner<'_, '_> {
    pub(super) async fn stage_syntax(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::Syntax });
        let mut round = 0;
        loop {
            if self.check_syntax() {
                self.finished(Stage::Syntax, true, "");
                return Ok(());
            }
            round += 1;
            if round > self.config.rounds_per_check {
                self.finished(Stage::Syntax, false, "errors remain");
                return Err(Stop::Reason("the files still have syntax errors".into()));
            }
            let feedback = self
                .events
                .iter()
                .rev()
                .find_map(|e| match e {
                    Event::Syntax { report, .. } => Some(Feedback::Syntax {
                        diagnostics: report.diagnostics.clone(),
                        rendered: report.rendered.clone(),
                    }),
                    _ => None,
                })
                .unwrap_or(Feedback::Syntax { diagnostics: Vec::new(), rendered: String::new() });
            self.correct(Stage::Syntax, round, feedback, Vec::new()).await?;
        }
    }

    pub(super) async fn stage_feasibility(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::Feasibility });
        let mut feedback = self.plan_latest()?;
        let mut round = 0;
        while let Some(why) = feedback {
            round += 1;
            if round > self.config.rounds_per_check {
                self.finished(Stage::Feasibility, false, why.text());
                return Err(Stop::Reason("no plan".into()));
            }
            if !self.correct(Stage::Feasibility, round, why.clone(), Vec::new()).await? {
                feedback = Some(why);
                continue;
            }
            feedback = if self.check_syntax() {
                self.plan_latest()?
            } else {
                Some(Feedback::SyntaxAfterCorrection)
            };
        }
        self.finished(Stage::Feasibility, true, "");
        Ok(())
    }

    /// A cross-check answered by a verdict: asks, corrects on mismatches, re-plans.
    async fn verdict_stage(&mut self, stage: Stage, make: &AskFor<Self>) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage });
        let mut round = 0;
        loop {
            let Some((question, frames)) = make(self) else {
                self.not_run(stage, "nothing to check against (no frame or no plan)");
                return Ok(());
            };
            let Some(text) = self.ask(question).await? else {
                self.finished(stage, false, "the model did not answer");
                return Ok(());
            };
            let version = self.version();
            let mismatches = match extract_verdict(&text) {
                Ok(v) => v.mismatches,
                Err(e) => {
                    self.emit(Event::UnusableReply { reason: e.to_string() });
                    self.finished(stage, false, "unusable verdict");
                    return Ok(());
                }
            };
            self.emit(Event::Verdict {
                stage,
                version,
                step: None,
                mismatches: mismatches.clone(),
                table: Vec::new(),
            });
            if mismatches.is_empty() {
                self.finished(stage, true, "");
                return Ok(());
            }
            round += 1;
            if round > self.config.rounds_per_check {
                self.finished(stage, false, "mismatches remain");
                return Ok(());
            }
            let feedback = Feedback::Mismatches { stage, mismatches };
            if self.correct(stage, round, feedback, frames).await? && !self.recheck()? {
                self.finished(stage, false, "the correction broke the files");
                return Err(Stop::Reason(format!(
                    "the {} correction left no plan",
                    stage.describe()
                )));
            }
            if round == self.config.rounds_per_check {
                // The model is asked again only while rounds remain.
                let note = format!(
                    "corrected in round {round}; not re-checked (the round limit is reached)"
                );
                self.finished(stage, true, note);
                return Ok(());
            }
        }
    }

    pub(super) async fn stage_initial_state(&mut self) -> Result<(), Stop> {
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
        self.verdict_stage(Stage::InitialState, &make).await
    }

    pub(super) async fn stage_plan_semantics(&mut self) -> Result<(), Stop> {
        let make = |r: &Self| {
            (!r.plan.is_empty()).then(|| {
                (
                    Question::PlanSemantics { task: r.input.task.clone(), plan: r.plan.clone() },
                    Vec::new(),
                )
            })
        };
        self.verdict_stage(Stage::PlanSemantics, &make).await
    }
}
