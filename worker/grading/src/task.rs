//! A graded task: a scenario (what the robot is given) with its grading (how the result is
//! judged). What evaluation and the demonstration recorder work with; the pipeline gets the
//! scenario alone.

use sim::{Execution, Scenario, Step};

use crate::grading::{EXTRA_GRADINGS, GRADINGS, Grading, GradingError, GradingSpec};
use crate::success::SuccessReport;

/// A scenario and its grading.
#[derive(Clone, Debug)]
pub struct Task {
    /// What the robot is given.
    pub scenario: Scenario,
    /// How the result is judged.
    pub grading: Grading,
}

/// An execution and its judgement.
#[derive(Clone, Debug, PartialEq)]
pub struct Graded {
    /// The execution.
    pub execution: Execution,
    /// The success criteria on its trajectory.
    pub success: SuccessReport,
}

/// The six built-in tasks, in the paper's order.
pub fn builtin_tasks() -> Result<Vec<Task>, GradingError> {
    tasks_of(sim::builtin_scenarios()?, GRADINGS)
}

/// The five extra tasks: beyond the paper's six, in the same scenes (a juice to the shelf,
/// an apple into the fridge, breakfast on the counter, the filter changed and the oil
/// checked, the oil checked and the cap opened).
pub fn extra_tasks() -> Result<Vec<Task>, GradingError> {
    tasks_of(sim::extra_scenarios()?, EXTRA_GRADINGS)
}

fn tasks_of(
    scenarios: Vec<Scenario>,
    gradings: &[(&str, &str, &'static str, &'static str)],
) -> Result<Vec<Task>, GradingError> {
    scenarios
        .into_iter()
        .zip(gradings)
        .map(|(scenario, (file, text, domain, problem))| {
            let spec = Grading::from_json(file, text)?;
            let grading = Grading { spec, reference_domain: domain, reference_problem: problem };
            Task::new(scenario, grading)
        })
        .collect()
}

/// The built-in task with id `id` (or its number: `1`..`6` the paper's, `7`..`11` the extra
/// ones).
pub fn builtin_task(id: &str) -> Result<Task, GradingError> {
    let scenario = sim::builtin_scenario(id)?;
    let mut tasks = builtin_tasks()?;
    tasks.extend(extra_tasks()?);
    tasks.into_iter().find(|t| t.scenario.spec.id == scenario.spec.id).ok_or_else(|| {
        GradingError::Invalid { task: id.to_string(), message: "no grading for this task".into() }
    })
}

impl Task {
    /// The task of `scenario` graded by `grading`, checked: the ids agree, the expert plan
    /// parses, has `plan_length` steps and uses only the action library.
    pub fn new(scenario: Scenario, grading: Grading) -> Result<Task, GradingError> {
        let task = Task { scenario, grading };
        task.validate()?;
        Ok(task)
    }

    /// A task from a scenario file's and a grading file's specs in a built-in scene, with
    /// no reference PDDL (tasks beyond the paper's six).
    pub fn from_specs(
        scenario: sim::scenario::ScenarioSpec,
        grading: GradingSpec,
    ) -> Result<Task, GradingError> {
        let scenario = Scenario::new(scenario)?;
        Task::new(scenario, Grading { spec: grading, reference_domain: "", reference_problem: "" })
    }

    /// The task's id.
    pub fn id(&self) -> &str {
        &self.scenario.spec.id
    }

    /// The expert plan as steps.
    pub fn expert_steps(&self) -> Result<Vec<Step>, GradingError> {
        self.grading
            .spec
            .expert_plan
            .iter()
            .map(|s| {
                Step::parse_lowercase(s).map_err(|_| GradingError::Invalid {
                    task: self.id().to_string(),
                    message: format!("expert plan step `{s}` is not `(action arg ...)`"),
                })
            })
            .collect()
    }

    /// Executes `plan` from the initial state and judges it by the success criteria.
    pub fn run(&self, plan: &[Step]) -> Result<Graded, String> {
        let execution = self.scenario.execute(plan).map_err(|e| e.to_string())?;
        let success = self.judge(&execution)?;
        Ok(Graded { execution, success })
    }

    /// The success criteria on `execution`'s trajectory (an execution in this scenario).
    pub fn judge(&self, execution: &Execution) -> Result<SuccessReport, String> {
        let scene = &self.scenario.scene;
        self.grading.spec.success.evaluate(scene, &execution.samples).map_err(|e| {
            sim::world::WorldError::Scene { scene: scene.name.clone(), message: e.to_string() }
                .to_string()
        })
    }

    fn validate(&self) -> Result<(), GradingError> {
        let invalid =
            |message: String| GradingError::Invalid { task: self.id().to_string(), message };
        if self.grading.spec.id != self.scenario.spec.id {
            return Err(invalid(format!("the grading is of task `{}`", self.grading.spec.id)));
        }
        let steps = self.expert_steps()?;
        if steps.len() != self.grading.spec.plan_length {
            return Err(invalid(format!(
                "plan_length is {} but the expert plan has {} steps",
                self.grading.spec.plan_length,
                steps.len()
            )));
        }
        for s in &steps {
            if !self.scenario.has_action(&s.name) {
                return Err(invalid(format!(
                    "expert step `{s}` uses `{}`, which is not in the action library",
                    s.name
                )));
            }
        }
        Ok(())
    }
}
