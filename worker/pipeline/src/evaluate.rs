//! The paper's evaluation: the methods (VLM-PLAN, VLM-PLAN with chain of thought, NL2PLAN,
//! PDDL-ART zero-shot, stage 1 only, full PDDL-ART) and the metrics of one trial: F (a plan
//! is found, the empty plan included as the paper counts it; for direct plans, the action
//! sequence executes), T (the plan is trivial: empty), C (the plan, executed in the
//! simulator, meets the task's success criteria; automatic, no human judgement). The
//! success criteria are used here only, never by the pipeline.

use serde::{Deserialize, Serialize};

use crate::cancel::CancelToken;
use crate::event::Event;
use crate::provider::{Context, FrameSource, Provider, ProviderError};
use crate::question::{FrameRef, Question};
use crate::record::{Method, RunRecord};
use crate::run::{Config, Input, run};
use crate::tools::Tools;

/// A method of the evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EvalMethod {
    /// VLM-PLAN: the action sequence straight from the model.
    VlmPlan,
    /// VLM-PLAN (CoT): the same, reasoning step by step first.
    VlmPlanCot,
    /// A PDDL-ART variant.
    Pddl(Method),
}

impl EvalMethod {
    /// Every method, in the paper's order.
    pub const ALL: [EvalMethod; 6] = [
        EvalMethod::VlmPlan,
        EvalMethod::VlmPlanCot,
        EvalMethod::Pddl(Method::Nl2Plan),
        EvalMethod::Pddl(Method::ZeroShot),
        EvalMethod::Pddl(Method::Stage1),
        EvalMethod::Pddl(Method::PddlArt),
    ];

    /// Its name on the command line and in tables.
    pub fn name(self) -> &'static str {
        match self {
            EvalMethod::VlmPlan => "vlm-plan",
            EvalMethod::VlmPlanCot => "vlm-plan-cot",
            EvalMethod::Pddl(m) => m.name(),
        }
    }

    /// The method called `name`.
    pub fn parse(name: &str) -> Option<EvalMethod> {
        EvalMethod::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// One trial's metrics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// F: a plan was found, the empty plan included as in the paper (direct plans: the
    /// sequence executes).
    pub found: bool,
    /// T: the plan is empty (the goal already held).
    pub trivial: bool,
    /// C: executed, the plan meets the task's success criteria.
    pub aligned: bool,
    /// The plan.
    pub plan: Vec<String>,
    /// Why execution stopped, if it did.
    pub failure: Option<String>,
    /// The success criteria not met.
    pub unmet: Vec<String>,
    /// Set when the provider cannot answer this method at all (the built-in provider and
    /// the text-only NL2PLAN): the trial is not scored, and tables say `n/a`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unanswered: Option<String>,
}

/// Executes `plan` in `task` and judges it; `found` and `trivial` come from the method.
pub fn judge(task: &sim::Task, plan: &[String], found: bool, trivial: bool) -> Outcome {
    let steps: Option<Vec<sim::Step>> = plan.iter().map(|s| sim::Step::parse(s)).collect();
    let (aligned, failure, unmet) = match steps {
        None => (false, Some("a step is not `(action arg ...)`".to_string()), Vec::new()),
        Some(steps) if steps.is_empty() => (false, None, Vec::new()),
        Some(steps) => match task.execute(&steps) {
            Ok(run) => {
                let unmet: Vec<String> = run
                    .success
                    .checks
                    .iter()
                    .filter(|c| !c.met)
                    .map(|c| c.criterion.clone())
                    .collect();
                let ok = run.failure.is_none();
                (ok && run.success.success, run.failure.map(|f| f.to_string()), unmet)
            }
            Err(e) => (false, Some(e.to_string()), Vec::new()),
        },
    };
    Outcome { found, trivial, aligned, plan: plan.to_vec(), failure, unmet, unanswered: None }
}

/// The provider's refusal, if the first question of a trial was declined as unsupported
/// (not a failure of the method: the provider cannot run it).
fn declined(events: &[Event]) -> Option<String> {
    match events.iter().find(|e| matches!(e, Event::Asked { .. })) {
        Some(Event::Asked { reply: Err(ProviderError::Unsupported(why)), .. }) => Some(why.clone()),
        _ => None,
    }
}

/// The steps in a direct-plan reply: every `(name arg ...)` whose name is an action.
pub fn parse_direct_plan(text: &str, actions: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('(') {
        let after = &rest[open + 1..];
        let Some(close) = after.find(')') else { break };
        let inner = &after[..close];
        if !inner.contains('(') {
            let words: Vec<String> =
                inner.split_whitespace().map(str::to_ascii_lowercase).collect();
            if let Some(name) = words.first()
                && actions.iter().any(|a| a.eq_ignore_ascii_case(name))
            {
                out.push(format!("({})", words.join(" ")));
            }
            rest = &after[close + 1..];
        } else {
            rest = after;
        }
    }
    out
}

/// The keyframes a method shows the model: the first frame, every keyframe, the last.
pub fn keyframes(demo: &demo::Demo) -> Vec<FrameRef> {
    let mut out: Vec<FrameRef> = demo
        .frames
        .first()
        .map(|f| FrameRef::Demo { index: f.index, sample: f.sample })
        .into_iter()
        .collect();
    for k in &demo.meta.keyframes {
        if let Some(index) = demo.trajectory.get(k.sample).and_then(|p| p.frame) {
            let f = FrameRef::Demo { index, sample: k.sample };
            if !out.contains(&f) {
                out.push(f);
            }
        }
    }
    if let Some(f) = demo.frames.last().map(|f| FrameRef::Demo { index: f.index, sample: f.sample })
        && !out.contains(&f)
    {
        out.push(f);
    }
    out
}

/// A trial: the method's plan and the events that produced it.
pub struct TrialRun {
    /// The metrics.
    pub outcome: Outcome,
    /// The run record (PDDL methods) or the single exchange (direct plans).
    pub events: Vec<Event>,
    /// The run record, for PDDL methods.
    pub record: Option<RunRecord>,
}

/// Runs one trial of `method` on `input` (whose `sim_task` must be set: it is judged there).
pub async fn trial(
    method: EvalMethod,
    input: &Input<'_>,
    provider: &dyn Provider,
    frames: &dyn FrameSource,
    rounds_per_check: usize,
) -> Option<TrialRun> {
    let task = input.sim_task?;
    match method {
        EvalMethod::VlmPlan | EvalMethod::VlmPlanCot => {
            let question = Question::DirectPlan {
                task: input.task.clone(),
                keyframes: keyframes(input.demo),
                chain_of_thought: method == EvalMethod::VlmPlanCot,
            };
            let mut tools = Tools {
                demo: input.demo,
                execution: None,
                scene: Some(&task.scene),
                symbolic: None,
            };
            let context =
                Context { frames, demo: input.demo, scene: Some(&task.scene), execution: None };
            let reply = provider.ask(&question, &mut tools, context).await;
            let plan = reply
                .as_ref()
                .map(|r| parse_direct_plan(&r.text, &input.task.actions))
                .unwrap_or_default();
            let mut outcome = judge(task, &plan, false, plan.is_empty() && reply.is_ok());
            outcome.found = !plan.is_empty() && outcome.failure.is_none();
            let events = vec![Event::Asked { question, reply }];
            outcome.unanswered = declined(&events);
            Some(TrialRun { outcome, events, record: None })
        }
        EvalMethod::Pddl(m) => {
            let config = Config { method: m, rounds_per_check, ..Config::default() };
            let record =
                run(input, provider, frames, &config, &CancelToken::new(), &mut |_| {}).await;
            let trivial = record.events.iter().rev().find_map(|e| match e {
                Event::Planner { report, .. } => {
                    Some(report.report.get("status").and_then(|s| s.as_str()) == Some("trivial"))
                }
                _ => None,
            });
            let plan = record.result.plan.clone();
            // As in the paper, a trivial (empty) plan counts as found: F includes T.
            let trivial = trivial.unwrap_or(false);
            let mut outcome = judge(task, &plan, !plan.is_empty() || trivial, trivial);
            outcome.unanswered = declined(&record.events);
            Some(TrialRun { outcome, events: Vec::new(), record: Some(record) })
        }
    }
}

/// Per task and method, the share of trials with F, T and C.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// Trials.
    pub trials: usize,
    /// Trials with a plan found.
    pub found: usize,
    /// Trials with a trivial plan.
    pub trivial: usize,
    /// Trials whose plan meets the success criteria.
    pub aligned: usize,
    /// Trials the provider could not answer (not in the other counts).
    #[serde(default)]
    pub unanswered: usize,
}

impl Score {
    /// Adds a trial.
    pub fn add(&mut self, o: &Outcome) {
        if o.unanswered.is_some() {
            self.unanswered += 1;
            return;
        }
        self.trials += 1;
        self.found += usize::from(o.found);
        self.trivial += usize::from(o.trivial);
        self.aligned += usize::from(o.aligned);
    }

    /// Adds another score's counts.
    pub fn merge(&mut self, other: &Score) {
        self.trials += other.trials;
        self.found += other.found;
        self.trivial += other.trivial;
        self.aligned += other.aligned;
        self.unanswered += other.unanswered;
    }

    /// F, T and C in a table's cells: percentages of the scored trials, `n/a` for every
    /// cell when the provider answered none.
    pub fn cells(&self) -> [String; 3] {
        if self.trials == 0 && self.unanswered > 0 {
            return ["n/a".into(), "n/a".into(), "n/a".into()];
        }
        self.percentages().map(|p| format!("{p:.0}"))
    }

    /// F, T and C as percentages of the scored trials.
    pub fn percentages(&self) -> [f64; 3] {
        let pct =
            |n: usize| if self.trials == 0 { 0.0 } else { 100.0 * n as f64 / self.trials as f64 };
        [pct(self.found), pct(self.trivial), pct(self.aligned)]
    }
}
