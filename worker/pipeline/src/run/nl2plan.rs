//! The NL2PLAN baseline's run: its five model stages, each answered, then criticised (our
//! automatic checks first, the model's own feedback when they pass) and revised for at most
//! [`ITERATIONS`] rounds; then the assembled files are checked and planned on, with no
//! corrections (NL2PLAN has none after planning).

use super::{Runner, Stop};
use crate::baselines::nl2plan::{
    self, ActionDraft, DomainDraft, ITERATIONS, Known, Nl2PlanStage, Nl2PlanStep,
};
use crate::question::Question;
use crate::reply::{PddlPair, extract_verdict};
use crate::run::event::Event;
use crate::run::stage::Stage;

/// Reads a stage's reply: the value and the automatic checks' issues, or why it is unusable.
type Read<'r, T> = dyn Fn(&str) -> Result<(T, Vec<String>), String> + 'r;

impl Runner<'_, '_> {
    pub(super) async fn nl2plan(&mut self) -> Result<(), Stop> {
        let task = self.input.task.clone();

        self.emit(Event::StageStarted { stage: Stage::Nl2PlanTypes });
        let read_types = |t: &str| nl2plan::parse_named(t, "types").map(|v| (v, Vec::new()));
        let types = self.nl2plan_stage(Nl2PlanStage::Types, Vec::new(), &read_types).await;
        let types = self.finish(Stage::Nl2PlanTypes, types)?;
        let types_text = named_text(&types);

        self.emit(Event::StageStarted { stage: Stage::Nl2PlanHierarchy });
        let known = vec![Known { name: "types".into(), text: types_text.clone() }];
        let read_hierarchy = |t: &str| {
            let h = nl2plan::parse_hierarchy(t)?;
            let draft = DomainDraft { hierarchy: h.clone(), ..DomainDraft::default() };
            Ok((h, nl2plan::domain_errors(&draft.text())))
        };
        let hierarchy = self.nl2plan_stage(Nl2PlanStage::Hierarchy, known, &read_hierarchy).await;
        let hierarchy = self.finish(Stage::Nl2PlanHierarchy, hierarchy)?;
        let mut domain = DomainDraft { hierarchy, ..DomainDraft::default() };

        self.emit(Event::StageStarted { stage: Stage::Nl2PlanActions });
        let names = task.actions.clone();
        let read_actions = |t: &str| {
            let found = nl2plan::parse_named(t, "actions")?;
            let issues = nl2plan::missing_actions(&found, &names);
            Ok((found, issues))
        };
        let actions =
            self.nl2plan_stage(Nl2PlanStage::Actions, domain.known(), &read_actions).await;
        let actions = self.finish(Stage::Nl2PlanActions, actions)?;
        let actions_text = named_text(&actions);

        self.emit(Event::StageStarted { stage: Stage::Nl2PlanAction });
        for name in &task.actions {
            let mut known = domain.known();
            known.push(Known { name: "actions".into(), text: actions_text.clone() });
            let base = domain.clone();
            let read_action = |t: &str| {
                let action: ActionDraft = nl2plan::parse_action(t, name)?;
                let mut trial = base.clone();
                trial.add(action.clone());
                Ok((action, nl2plan::domain_errors(&trial.text())))
            };
            let stage = Nl2PlanStage::Action { action: name.clone() };
            match self.nl2plan_stage(stage, known, &read_action).await? {
                Some(action) => domain.add(action),
                None => {
                    self.finished(
                        Stage::Nl2PlanAction,
                        false,
                        format!("no usable schema for `{name}`"),
                    );
                    return Err(Stop::Reason(format!(
                        "NL2PLAN's action construction gave no usable schema for `{name}`"
                    )));
                }
            }
        }
        self.finished(Stage::Nl2PlanAction, true, "");

        self.emit(Event::StageStarted { stage: Stage::Nl2PlanTask });
        let domain_text = domain.text();
        let known = vec![
            Known { name: "types".into(), text: types_text },
            Known { name: "domain".into(), text: domain_text.clone() },
        ];
        let read_task = |t: &str| {
            let problem = nl2plan::parse_task(t)?;
            let files = PddlPair { domain: domain_text.clone(), problem: problem.clone() };
            Ok((problem, nl2plan::files_errors(&files)))
        };
        let problem = self.nl2plan_stage(Nl2PlanStage::Task, known, &read_task).await;
        let problem = self.finish(Stage::Nl2PlanTask, problem)?;

        let version = self.history.push(PddlPair { domain: domain_text, problem }, None);
        self.emit_version(version);
        self.emit(Event::StageStarted { stage: Stage::Syntax });
        let ok = self.check_syntax();
        self.finished(Stage::Syntax, ok, if ok { String::new() } else { "errors remain".into() });
        if !ok {
            return Err(Stop::Reason("NL2PLAN's files have syntax errors".into()));
        }
        self.emit(Event::StageStarted { stage: Stage::Feasibility });
        let verdict = self.plan_latest()?;
        self.finished(
            Stage::Feasibility,
            verdict.is_none(),
            verdict.map(|f| f.text()).unwrap_or_default(),
        );
        Ok(())
    }

    /// Ends a stage: its value, or the stop it caused.
    fn finish<T>(&mut self, stage: Stage, result: Result<Option<T>, Stop>) -> Result<T, Stop> {
        match result? {
            Some(value) => {
                self.finished(stage, true, "");
                Ok(value)
            }
            None => {
                self.finished(stage, false, "no usable answer");
                Err(Stop::Reason(format!("NL2PLAN's {} gave no usable answer", stage.describe())))
            }
        }
    }

    /// One stage's loop: draft; then, at most [`ITERATIONS`] times, criticise (automatic
    /// checks, then the model's own feedback) and revise. `None`: no usable answer at all
    /// (a usable answer with issues left after the last round is kept, as NL2PLAN does).
    async fn nl2plan_stage<T>(
        &mut self,
        stage: Nl2PlanStage,
        known: Vec<Known>,
        read: &Read<'_, T>,
    ) -> Result<Option<T>, Stop> {
        let task = self.input.task.clone();
        let question = |step: Nl2PlanStep| Question::Nl2Plan {
            task: task.clone(),
            nl2plan: stage.clone(),
            known: known.clone(),
            step,
        };
        let draft = question(Nl2PlanStep::Draft);
        let Some(mut text) = self.ask(draft).await? else { return Ok(None) };
        let mut round = 0;
        loop {
            let (value, mut issues) = match read(&text) {
                Ok((value, issues)) => (Some(value), issues),
                Err(why) => {
                    self.emit(Event::UnusableReply { reason: why.clone() });
                    (None, vec![why])
                }
            };
            if round == ITERATIONS {
                return Ok(value);
            }
            if issues.is_empty() {
                let feedback = question(Nl2PlanStep::Feedback { draft: text.clone() });
                let Some(reply) = self.ask(feedback).await? else { return Ok(value) };
                match extract_verdict(&reply) {
                    Ok(v) => issues = v.mismatches,
                    Err(e) => {
                        // Feedback that cannot be read is no feedback: the answer stands.
                        self.emit(Event::UnusableReply { reason: e.to_string() });
                    }
                }
            }
            self.emit(Event::Verdict {
                stage: stage.stage(),
                version: 0,
                step: None,
                mismatches: issues.clone(),
                table: Vec::new(),
            });
            if issues.is_empty() {
                return Ok(value);
            }
            round += 1;
            let revise = question(Nl2PlanStep::Revise { draft: text.clone(), feedback: issues });
            match self.ask(revise).await? {
                Some(revised) => text = revised,
                None => return Ok(value),
            }
        }
    }
}

/// `name: description` lines.
fn named_text(entries: &[(String, String)]) -> String {
    entries.iter().map(|(n, d)| format!("{n}: {d}")).collect::<Vec<_>>().join("\n")
}
