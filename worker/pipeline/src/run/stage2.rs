//! Stage 2 of Algorithm 1: execution through Λ, pausing between plan steps (a failure at a
//! step is corrected with the prefix, the step and the physical reason), then per-action cross-validation: each
//! executed step's demo segment by subsequence DTW, its predicates evaluated on demo and
//! execution frames (several steps at once, bounded), the first mismatch corrected.

use super::{Runner, Stop};
use crate::checks::cross_validation;
use crate::checks::execution;
use crate::checks::feedback::Feedback;
use crate::checks::predicate_table;
use crate::question::Question;
use crate::run::event::Event;
use crate::run::stage::Stage;

impl Runner<'_, '_> {
    async fn execute(&mut self) -> Result<Option<Feedback>, Stop> {
        let Some(task) = self.input.scenario else { return Ok(None) };
        match execution::check(task, &self.plan, self.pause, self.cancel).await {
            Ok(None) => Err(Stop::Cancelled),
            Ok(Some((report, run))) => {
                let feedback = report.typed_feedback(&self.plan);
                let version = self.version();
                self.emit(Event::Executed { version, plan: self.plan.clone(), report });
                self.execution = Some(run);
                Ok(feedback)
            }
            Err(e) => Err(Stop::Reason(e.to_string())),
        }
    }

    pub(super) async fn stage_execution(&mut self) -> Result<(), Stop> {
        self.emit(Event::StageStarted { stage: Stage::Execution });
        if self.input.scenario.is_none() {
            self.not_run(
                Stage::Execution,
                "the demo's scene is not a built-in one, so plans cannot be executed",
            );
            return Ok(());
        }
        let mut feedback = self.execute().await?;
        let mut round = 0;
        while let Some(why) = feedback {
            round += 1;
            if round > self.config.rounds_per_check {
                self.finished(Stage::Execution, false, "the plan still fails");
                return Ok(());
            }
            if !self.correct(Stage::Execution, round, why.clone(), Vec::new()).await? {
                feedback = Some(why);
                continue;
            }
            if !self.recheck()? {
                self.finished(Stage::Execution, false, "the correction left no plan");
                return Err(Stop::Reason("the execution correction left no plan".into()));
            }
            feedback = self.execute().await?;
        }
        self.finished(Stage::Execution, true, "");
        Ok(())
    }

    /// The demo segments of `run`'s steps (executed in `scene`), pausing after each.
    async fn align(
        &self,
        scene: &scene::SceneSpec,
        run: &sim::Execution,
    ) -> Result<Result<Vec<demo::Segment>, demo::AlignError>, Stop> {
        let weights = dtw::Weights::default();
        let aligner = match demo::Aligner::new(self.input.demo, scene, run, &weights) {
            Ok(aligner) => aligner,
            Err(e) => return Ok(Err(e)),
        };
        let mut segments = Vec::new();
        for segment in aligner {
            match segment {
                Ok(segment) => segments.push(segment),
                Err(e) => return Ok(Err(e)),
            }
            self.pause().await?;
        }
        Ok(Ok(segments))
    }

    /// Why cross-validation cannot run on the latest plan, if it cannot.
    fn cross_validation_blocked(&self) -> Option<String> {
        if self.input.scenario.is_none() {
            return Some("the demo's scene is not a built-in one, so no plan was executed".into());
        }
        match (&self.execution, &self.symbolic) {
            (None, _) => Some("the plan was not executed".into()),
            (Some(run), _) if run.failure.is_some() => Some("the plan does not execute".into()),
            (_, None) => Some("there is no plan".into()),
            (_, Some(Err(e))) => Some(format!("the plan's symbolic trajectory failed: {e}")),
            (Some(_), Some(Ok(_))) => None,
        }
    }

    pub(super) async fn stage_cross_validation(&mut self) -> Result<(), Stop> {
        let stage = Stage::CrossValidation;
        self.emit(Event::StageStarted { stage });
        if let Some(why) = self.cross_validation_blocked() {
            self.not_run(stage, why);
            return Ok(());
        }
        let (Some(task), Some(run), Some(Ok(sym))) =
            (self.input.scenario, self.execution.as_ref(), self.symbolic.as_ref())
        else {
            return Ok(()); // Excluded by `cross_validation_blocked`.
        };
        // The temporal tool reports what this pass observes, step by step.
        self.observed = Default::default();
        let segments = match self.align(&task.scene, run).await? {
            Ok(segments) => {
                cross_validation::questions(&self.input.task, self.input.demo, segments, sym)
            }
            Err(e) => Err(e.into()),
        };
        let pairs = match segments {
            Ok(p) => p,
            Err(e) => {
                self.not_run(stage, format!("no demo segments: {e}"));
                return Ok(());
            }
        };
        // Steps are evaluated `concurrency` at a time; the answers are handled in step order
        // and the first mismatch is corrected (Algorithm 1's `break`): answers after it in
        // the same batch are recorded but not used.
        let mut unmatched = Vec::new();
        let mut unchecked = Vec::new();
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
                    unmatched.push(step);
                    continue;
                }
                batch.push((k, question));
            }
            let questions: Vec<Question> = batch.iter().map(|(_, q)| q.clone()).collect();
            let answers = self.ask_all(questions).await?;
            for ((k, question), text) in batch.into_iter().zip(answers) {
                let step = k + 1;
                let version = self.version();
                let Question::EvaluatePredicates { preconditions, effects, .. } = &question else {
                    continue;
                };
                let table = match text.as_deref().map(predicate_table::extract_table) {
                    None => Err("the model did not answer".to_string()),
                    Some(Err(e)) => {
                        self.emit(Event::UnusableReply { reason: e.to_string() });
                        Err(format!("unusable table: {e}"))
                    }
                    Some(Ok(rows)) => Ok(predicate_table::complete(rows, preconditions, effects)),
                };
                let table = match table {
                    Ok(t) => t,
                    Err(reason) => {
                        self.emit(Event::NotChecked { stage, step, version, reason });
                        unchecked.push(step);
                        continue;
                    }
                };
                let mismatches = predicate_table::mismatches(&table);
                self.observed.add(step, &table);
                self.emit(Event::Verdict {
                    stage,
                    version,
                    step: Some(step),
                    mismatches: mismatches.clone(),
                    table,
                });
                if mismatches.is_empty() {
                    continue;
                }
                if self.config.rounds_per_check == 0 {
                    self.finished(stage, false, format!("mismatches at step {step}"));
                    return Ok(());
                }
                let Question::EvaluatePredicates { demo, execution, action, .. } = question else {
                    continue;
                };
                let frames = vec![demo[0], demo[1], execution[0], execution[1]];
                let before = self.plan.iter().take(k).cloned().collect();
                let feedback = Feedback::Predicates { step, action, mismatches, before };
                if self.correct(Stage::CrossValidation, 1, feedback, frames).await?
                    && !self.recheck()?
                {
                    self.finished(stage, false, "the correction left no plan");
                    return Err(Stop::Reason(
                        "the cross-validation correction left no plan".into(),
                    ));
                }
                self.finished(stage, false, format!("corrected after step {step}"));
                return Ok(());
            }
        }
        let mut notes = Vec::new();
        if !unchecked.is_empty() {
            notes.push(format!("{} not cross-validated: no usable answer", steps_list(&unchecked)));
        }
        if !unmatched.is_empty() {
            notes.push(format!(
                "{} not cross-validated: no demonstrated motion resembles them",
                steps_list(&unmatched)
            ));
        }
        self.finished(stage, unchecked.is_empty(), notes.join("; "));
        Ok(())
    }
}

/// `step 3` or `steps 3, 5, 8`.
fn steps_list(steps: &[usize]) -> String {
    let list: Vec<String> = steps.iter().map(usize::to_string).collect();
    let noun = if steps.len() == 1 { "step" } else { "steps" };
    format!("{noun} {}", list.join(", "))
}
