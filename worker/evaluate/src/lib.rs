//! The paper's evaluation: the methods (VLM-PLAN, VLM-PLAN with chain of thought, NL2PLAN,
//! PDDL-ART zero-shot, stage 1 only, full PDDL-ART) and the metrics of one trial, defined
//! the same way for every method: F (the method's plan is feasible: a sequence of the task's
//! actions that the robot's action library carries out in the simulator to the end, or the
//! empty plan, which counts as the paper counts it), T (the plan is trivial: empty, the
//! planner or the model saying the goal already holds), C (the plan, executed in the
//! simulator, meets the task's success criteria; automatic, no human judgement). C implies F.
//!
//! **Architecture invariant.** The success criteria are used here only: this crate depends
//! on both the pipeline and the grading, and the pipeline on neither this crate nor the
//! grading, so the pipeline is run on the task's scenario alone and its plan judged after.
//!
//! **API boundary.** Values in, values out: no I/O, clock or threads.

use serde::{Deserialize, Serialize};

use pipeline::checks::tools::Tools;
use pipeline::providers::{Context, FrameSource, Provider, ProviderError};
use pipeline::question::{Question, keyframes};
use pipeline::reply::parse_direct_plan;
use pipeline::run::cancel::CancelToken;
use pipeline::run::event::Event;
use pipeline::run::record::{Method, RunRecord};
use pipeline::run::{Config, Input, run};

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
    /// F: the plan is feasible: it executes in the simulator to the end, or it is empty
    /// (trivial, included as in the paper).
    pub found: bool,
    /// PDDL methods: the planner found a plan for the final PDDL, the empty one included
    /// (the paper's F for them, before execution); `None` for the direct plans.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planned: Option<bool>,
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

/// Executes `plan` in `task` and judges it; `trivial` (the plan is empty because the goal
/// already holds) comes from the method. F is the plan executing to the end, or trivial.
pub fn judge(task: &grading::Task, plan: &[String], trivial: bool) -> Outcome {
    let steps: Option<Vec<sim::Step>> =
        plan.iter().map(|s| sim::Step::parse_lowercase(s).ok()).collect();
    let (aligned, failure, unmet) = match steps {
        None => (false, Some("a step is not `(action arg ...)`".to_string()), Vec::new()),
        Some(steps) if steps.is_empty() => (false, None, Vec::new()),
        Some(steps) => match task.run(&steps) {
            Ok(graded) => {
                let unmet: Vec<String> = graded
                    .success
                    .checks
                    .iter()
                    .filter(|c| !c.met)
                    .map(|c| c.criterion.clone())
                    .collect();
                let failure = graded.execution.failure;
                (failure.is_none() && graded.success.success, failure.map(|f| f.to_string()), unmet)
            }
            Err(e) => (false, Some(e), Vec::new()),
        },
    };
    let found = trivial || (!plan.is_empty() && failure.is_none());
    Outcome {
        found,
        planned: None,
        trivial,
        aligned,
        plan: plan.to_vec(),
        failure,
        unmet,
        unanswered: None,
    }
}

/// Whether `text` holds a fenced plan block with no step in it (the direct-plan prompt's
/// contract, answered with nothing to do).
fn empty_plan_block(text: &str) -> bool {
    text.split("```").skip(1).step_by(2).any(|block| {
        let (tag, body) = block.split_once('\n').unwrap_or((block, ""));
        tag.trim().eq_ignore_ascii_case("plan") && !body.contains('(')
    })
}

/// The provider's refusal, if the first question of a trial was declined as unsupported
/// (not a failure of the method: the provider cannot run it).
fn declined(events: &[Event]) -> Option<String> {
    match events.iter().find(|e| matches!(e, Event::Asked { .. })) {
        Some(Event::Asked { reply: Err(ProviderError::Unsupported(why)), .. }) => Some(why.clone()),
        _ => None,
    }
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

/// Runs one trial of `method` on `input` and judges its plan in `task` (the task `input`'s
/// scenario is of: the pipeline sees the scenario, the judgement the grading).
pub async fn trial(
    method: EvalMethod,
    task: &grading::Task,
    input: &Input<'_>,
    provider: &dyn Provider,
    frames: &dyn FrameSource,
    rounds_per_check: usize,
) -> TrialRun {
    match method {
        EvalMethod::VlmPlan | EvalMethod::VlmPlanCot => {
            let question = Question::DirectPlan {
                task: input.task.clone(),
                keyframes: keyframes(input.demo),
                chain_of_thought: method == EvalMethod::VlmPlanCot,
            };
            let scene = input.scenario.map(|s| &s.scene);
            let mut tools = Tools::demo_only(input.demo, scene);
            let context = Context::without_host(frames, input.demo, scene, None);
            let reply = provider.ask(&question, &mut tools, context).await;
            let plan = reply
                .as_ref()
                .map(|r| parse_direct_plan(&r.text, &input.task.actions))
                .unwrap_or_default();
            // An empty plan block says the task needs no step: trivial, as an empty plan.
            let trivial =
                plan.is_empty() && reply.as_ref().is_ok_and(|r| empty_plan_block(&r.text));
            let mut outcome = judge(task, &plan, trivial);
            let events = vec![Event::Asked { question, reply }];
            outcome.unanswered = declined(&events);
            TrialRun { outcome, events, record: None }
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
            let trivial = trivial.unwrap_or(false);
            let mut outcome = judge(task, &plan, trivial);
            outcome.planned = Some(!plan.is_empty() || trivial);
            outcome.unanswered = declined(&record.events);
            TrialRun { outcome, events: Vec::new(), record: Some(record) }
        }
    }
}

/// How recognised steps compare with a demonstration's annotated ones (grading data: only
/// the evaluation reads them).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecognitionScore {
    /// Demonstrations compared.
    pub demos: usize,
    /// Annotated steps.
    pub annotated: usize,
    /// Annotated steps found in order (the longest common subsequence of the two step
    /// sequences).
    pub found: usize,
    /// Recognised steps beyond those.
    pub extra: usize,
    /// Demonstrations whose recognised steps are exactly the annotated ones.
    pub exact: usize,
}

impl RecognitionScore {
    /// The score of one demonstration: `annotated` steps against the `recognised` ones.
    pub fn of(annotated: &[String], recognised: &[String]) -> RecognitionScore {
        let same = |a: &String, b: &String| a.eq_ignore_ascii_case(b);
        let mut row = vec![0usize; recognised.len() + 1];
        for x in annotated {
            let mut diagonal = 0;
            for (j, y) in recognised.iter().enumerate() {
                let above = row[j + 1];
                row[j + 1] = if same(x, y) { diagonal + 1 } else { above.max(row[j]) };
                diagonal = above;
            }
        }
        let found = row[recognised.len()];
        let exact = annotated.len() == recognised.len() && found == annotated.len();
        RecognitionScore {
            demos: 1,
            annotated: annotated.len(),
            found,
            extra: recognised.len() - found,
            exact: usize::from(exact),
        }
    }

    /// Adds another score's counts.
    pub fn merge(&mut self, other: &RecognitionScore) {
        self.demos += other.demos;
        self.annotated += other.annotated;
        self.found += other.found;
        self.extra += other.extra;
        self.exact += other.exact;
    }

    /// The share of annotated steps found in order, percent (100 when there were none).
    pub fn found_percent(&self) -> f64 {
        if self.annotated == 0 { 100.0 } else { 100.0 * self.found as f64 / self.annotated as f64 }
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

#[cfg(test)]
mod tests {
    use super::{RecognitionScore, empty_plan_block};

    #[test]
    fn only_an_empty_plan_block_is_a_trivial_direct_plan() {
        assert!(empty_plan_block("Nothing to do.\n```plan\n```\n"));
        assert!(empty_plan_block("```PLAN\n\n```"));
        assert!(!empty_plan_block("```plan\n(move_to cup)\n```"));
        assert!(!empty_plan_block("I cannot tell what to do."));
        assert!(!empty_plan_block("```json\n{}\n```"));
    }

    #[test]
    fn recognition_counts_the_annotated_steps_found_in_order() {
        let steps = |s: &str| -> Vec<String> { s.split(',').map(str::to_string).collect() };
        let truth = steps("(grasp a),(place a t),(grasp b)");
        assert_eq!(
            RecognitionScore::of(&truth, &steps("(GRASP a),(place a t),(grasp b)")),
            RecognitionScore { demos: 1, annotated: 3, found: 3, extra: 0, exact: 1 }
        );
        // One step missed, one out of order, one extra.
        let s = RecognitionScore::of(&truth, &steps("(grasp b),(grasp a),(look a)"));
        assert_eq!(s, RecognitionScore { demos: 1, annotated: 3, found: 1, extra: 2, exact: 0 });
        let mut all = s.clone();
        all.merge(&RecognitionScore::of(&truth, &truth));
        assert_eq!((all.demos, all.found, all.annotated, all.exact), (2, 4, 6, 1));
        assert!((all.found_percent() - 200.0 / 3.0).abs() < 1e-9);
        assert_eq!(RecognitionScore::of(&[], &[]).found_percent(), 100.0);
    }
}
