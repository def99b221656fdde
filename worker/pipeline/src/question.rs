//! What the pipeline asks a model, stage by stage: typed questions that a VLM provider turns
//! into prompts (with frames) and the built-in provider answers from the demonstration's
//! data. Frames are referenced by index, never copied, so that questions (and run records)
//! stay small.

use serde::{Deserialize, Serialize};

use crate::baselines::nl2plan::{Known, Nl2PlanStage, Nl2PlanStep};

/// A frame: of the demonstration (`frames/NNNNNN.png`) or of the current execution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "of", rename_all = "snake_case")]
pub enum FrameRef {
    /// Demo frame `index`, taken at trajectory sample `sample`.
    Demo {
        /// The frame's index.
        index: usize,
        /// The trajectory sample it shows.
        sample: usize,
    },
    /// The state of the latest execution at sample `sample`.
    Execution {
        /// The execution sample.
        sample: usize,
    },
}

/// The task as the user states it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskText {
    /// The description (the paper's four parts, as one text).
    pub description: String,
    /// The action names (names only).
    pub actions: Vec<String>,
    /// The task-relevant objects.
    pub objects: Vec<String>,
}

impl TaskText {
    /// The task as a demo file states it.
    pub fn of_demo(demo: &demo::Demo) -> TaskText {
        TaskText {
            description: demo.meta.task.description.text(),
            actions: demo.meta.task.actions.clone(),
            objects: demo.meta.task.objects.clone(),
        }
    }
}

/// One question to a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "stage", rename_all = "snake_case")]
pub enum Question {
    /// PDDLGen: draft a domain and problem from keyframes, the description, the action
    /// names and the objects (no template, signatures or candidate predicates).
    Generate {
        /// The task.
        task: TaskText,
        /// The demonstration's keyframes, in order.
        keyframes: Vec<FrameRef>,
        /// Why the previous draft could not be used, if this is a retry.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        previous_error: Option<String>,
    },
    /// The VLM-PLAN baselines: the action sequence itself, from keyframes, the description
    /// and the action names (no PDDL).
    DirectPlan {
        /// The task.
        task: TaskText,
        /// The demonstration's keyframes, in order.
        keyframes: Vec<FrameRef>,
        /// Whether the model is asked to reason step by step first (VLM-PLAN (CoT)).
        chain_of_thought: bool,
    },
    /// PDDLGen: the smallest change to the current files that fixes what `check` found.
    Correct {
        /// The task.
        task: TaskText,
        /// Which check failed (its stage).
        check: crate::run::stage::Stage,
        /// The current domain.
        domain: String,
        /// The current problem.
        problem: String,
        /// What the check found (diagnostics, planner verdict, a refusal, mismatches...);
        /// recorded as the words the model was shown.
        feedback: crate::checks::feedback::Feedback,
        /// Frames that show the problem, if any.
        frames: Vec<FrameRef>,
    },
    /// The initial-state cross-check: compare the problem's `:init` with the first frame.
    InitialState {
        /// The task.
        task: TaskText,
        /// The current problem.
        problem: String,
        /// The first frame v0.
        frame: FrameRef,
    },
    /// The plan-vs-task check: does this plan do the described task?
    PlanSemantics {
        /// The task.
        task: TaskText,
        /// The plan, one `(action arg ...)` per step.
        plan: Vec<String>,
    },
    /// PredicateEvalVLM: evaluate each predicate of an action's preconditions (before) and
    /// effects (after) on the demo keyframes and on the execution's frames.
    EvaluatePredicates {
        /// The task.
        task: TaskText,
        /// The plan step, from 1.
        step: usize,
        /// The grounded action.
        action: String,
        /// Its grounded precondition atoms (to hold before).
        preconditions: Vec<String>,
        /// Its grounded effect atoms (`(not ...)` for deletes; to hold after).
        effects: Vec<String>,
        /// The demo keyframes v_a, v_b of the matched segment.
        demo: [FrameRef; 2],
        /// The execution frames before and after the action.
        execution: [FrameRef; 2],
    },
    /// The NL2PLAN baseline (text only): one of its model stages, at one step of its
    /// answer-criticise-revise loop.
    #[serde(rename = "nl2plan")]
    Nl2Plan {
        /// The task.
        task: TaskText,
        /// Which stage.
        nl2plan: Nl2PlanStage,
        /// The earlier stages' results.
        known: Vec<Known>,
        /// Draft, feedback or revision.
        step: Nl2PlanStep,
    },
}

impl Question {
    /// The question's kind, as prompt files and scripted fixtures (their `stage` field) name
    /// it: `generate`, `correct`, `evaluate_predicates`, `nl2plan_feedback`, ...
    pub fn kind(&self) -> &'static str {
        match self {
            Question::DirectPlan { .. } => "direct_plan",
            Question::Generate { .. } => "generate",
            Question::Correct { .. } => "correct",
            Question::InitialState { .. } => "initial_state",
            Question::PlanSemantics { .. } => "plan_semantics",
            Question::EvaluatePredicates { .. } => "evaluate_predicates",
            Question::Nl2Plan { step: Nl2PlanStep::Feedback { .. }, .. } => "nl2plan_feedback",
            Question::Nl2Plan { nl2plan, .. } => nl2plan.name(),
        }
    }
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
