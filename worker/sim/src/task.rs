//! Tasks: a scene, a description in the four parts of the paper's problem setting, the
//! action library (names only), the expert plan, the reference PDDL and the success
//! criteria. The six built-in tasks are data files under `assets/`, compiled in.

use scene::{SceneError, SceneSpec};
use serde::{Deserialize, Serialize};

use crate::execute::{Execution, execute};
use crate::refine::Step;
use crate::success::Criteria;
use crate::world::{World, WorldError};

/// A task description, in the paper's four parts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Description {
    /// The task, and how it is done, briefly.
    pub summary: String,
    /// The robot's initial state relative to the task's objects.
    pub initial_state: String,
    /// The task-relevant objects, in words.
    pub objects: String,
    /// When the task counts as done.
    pub success: String,
}

/// Where a task's reference PDDL is (paths under `assets/`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// The domain file.
    pub domain: String,
    /// The problem file.
    pub problem: String,
}

/// A task file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskSpec {
    /// A short id (`check-oil`).
    pub id: String,
    /// Its name in words.
    pub name: String,
    /// The domain it belongs to (`engine`, `household`).
    pub domain: String,
    /// Easy, medium or hard (as in the paper).
    pub difficulty: String,
    /// The scene it is set in.
    pub scene: String,
    /// What the task is, in words.
    pub description: Description,
    /// The task-relevant objects (as the paper lists them: gripper first).
    pub objects: Vec<String>,
    /// The names of the actions available (the action library).
    pub actions: Vec<String>,
    /// The expert plan, one `(action arg ...)` per step.
    pub expert_plan: Vec<String>,
    /// The expert plan's length with this action library.
    pub plan_length: usize,
    /// The efficient plan's length the paper reports.
    pub paper_plan_length: usize,
    /// The reference PDDL.
    pub reference: Reference,
    /// The success criteria.
    pub success: Criteria,
}

/// A task, with its scene and reference PDDL texts.
#[derive(Clone, Debug)]
pub struct Task {
    /// The task file.
    pub spec: TaskSpec,
    /// Its scene.
    pub scene: SceneSpec,
    /// The reference domain's text.
    pub reference_domain: &'static str,
    /// The reference problem's text.
    pub reference_problem: &'static str,
}

/// Why a task file is unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TaskError {
    /// Not valid JSON for a task.
    #[error("task `{name}` is not valid JSON for a task: {message}")]
    Json {
        /// The task's file.
        name: String,
        /// serde's message.
        message: String,
    },
    /// The scene is bad.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An inconsistency in the task.
    #[error("task `{task}`: {message}")]
    Invalid {
        /// The task.
        task: String,
        /// What is wrong.
        message: String,
    },
}

const SCENES: &[(&str, &str)] = &[
    ("engine", include_str!("../../../assets/scenes/engine.json")),
    ("kitchen", include_str!("../../../assets/scenes/kitchen.json")),
];

const TASKS: &[(&str, &str, &str, &str)] = &[
    (
        "01_check_oil.json",
        include_str!("../../../assets/tasks/01_check_oil.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/check-oil.pddl"),
    ),
    (
        "02_oil_cap.json",
        include_str!("../../../assets/tasks/02_oil_cap.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/oil-cap.pddl"),
    ),
    (
        "03_oil_filter.json",
        include_str!("../../../assets/tasks/03_oil_filter.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/oil-filter.pddl"),
    ),
    (
        "04_oil_change.json",
        include_str!("../../../assets/tasks/04_oil_change.json"),
        include_str!("../../../assets/pddl/engine/domain.pddl"),
        include_str!("../../../assets/pddl/engine/oil-change.pddl"),
    ),
    (
        "05_cooking_prep_1.json",
        include_str!("../../../assets/tasks/05_cooking_prep_1.json"),
        include_str!("../../../assets/pddl/household/domain.pddl"),
        include_str!("../../../assets/pddl/household/cooking-prep-1.pddl"),
    ),
    (
        "06_cooking_prep_2.json",
        include_str!("../../../assets/tasks/06_cooking_prep_2.json"),
        include_str!("../../../assets/pddl/household/domain.pddl"),
        include_str!("../../../assets/pddl/household/cooking-prep-2.pddl"),
    ),
];

/// The built-in scene called `name`.
pub fn builtin_scene(name: &str) -> Result<SceneSpec, TaskError> {
    let Some((_, text)) = SCENES.iter().find(|(n, _)| *n == name) else {
        return Err(TaskError::Invalid {
            task: name.to_string(),
            message: format!("no built-in scene `{name}`"),
        });
    };
    Ok(SceneSpec::from_json(name, text)?)
}

/// The six built-in tasks, in the paper's order.
pub fn builtin_tasks() -> Result<Vec<Task>, TaskError> {
    TASKS
        .iter()
        .map(|(file, text, domain, problem)| {
            let spec: TaskSpec = serde_json::from_str(text)
                .map_err(|e| TaskError::Json { name: file.to_string(), message: e.to_string() })?;
            let scene = builtin_scene(&spec.scene)?;
            let task = Task { spec, scene, reference_domain: domain, reference_problem: problem };
            task.validate()?;
            Ok(task)
        })
        .collect()
}

/// The built-in task with id `id` (or its number `1`..`6`).
pub fn builtin_task(id: &str) -> Result<Task, TaskError> {
    let tasks = builtin_tasks()?;
    let by_number = id.parse::<usize>().ok().and_then(|n| n.checked_sub(1));
    let ids: Vec<String> = tasks.iter().map(|t| t.spec.id.clone()).collect();
    tasks
        .into_iter()
        .enumerate()
        .find(|(k, t)| t.spec.id == id || Some(*k) == by_number)
        .map(|(_, t)| t)
        .ok_or_else(|| TaskError::Invalid {
            task: id.to_string(),
            message: format!("no such task (tasks: {})", ids.join(", ")),
        })
}

impl Task {
    /// Executes `plan` from the task's initial state and judges it by the task's success
    /// criteria.
    pub fn execute(&self, plan: &[Step]) -> Result<Execution, WorldError> {
        let mut world = World::new(&self.scene)?;
        execute(&mut world, plan, &self.spec.success)
    }

    /// The expert plan as steps.
    pub fn expert_steps(&self) -> Result<Vec<Step>, TaskError> {
        self.spec
            .expert_plan
            .iter()
            .map(|s| {
                Step::parse(s).ok_or_else(|| TaskError::Invalid {
                    task: self.spec.id.clone(),
                    message: format!("expert plan step `{s}` is not `(action arg ...)`"),
                })
            })
            .collect()
    }

    fn validate(&self) -> Result<(), TaskError> {
        let invalid = |message: String| TaskError::Invalid { task: self.spec.id.clone(), message };
        let steps = self.expert_steps()?;
        if steps.len() != self.spec.plan_length {
            return Err(invalid(format!(
                "plan_length is {} but the expert plan has {} steps",
                self.spec.plan_length,
                steps.len()
            )));
        }
        for s in &steps {
            if !self.spec.actions.contains(&s.action) {
                return Err(invalid(format!(
                    "expert step `{s}` uses `{}`, which is not in the action library",
                    s.action
                )));
            }
        }
        for o in self.spec.objects.iter().filter(|o| o.as_str() != "gripper") {
            if self.scene.object_index(o).is_none() {
                return Err(invalid(format!(
                    "task object `{o}` is not in scene `{}`",
                    self.scene.name
                )));
            }
        }
        Ok(())
    }
}
