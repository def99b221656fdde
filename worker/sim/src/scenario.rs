//! Scenarios: what a task is for the robot: a scene, a description in the four parts of
//! the paper's problem setting, the task-relevant objects and the action library (names
//! only). How a task is graded (its expert plan, reference PDDL and success criteria) is not
//! here but in the `grading` crate, which the pipeline cannot reach. The six built-in
//! scenarios are data files under `assets/tasks/`, compiled in.

use scene::{SceneError, SceneSpec};
use serde::{Deserialize, Serialize};

use crate::execute::{Execution, execute};
use crate::geometry::ToPose;
use crate::refine::Step;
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

/// A scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScenarioSpec {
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
}

/// A scenario with its scene.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The scenario file.
    pub spec: ScenarioSpec,
    /// Its scene.
    pub scene: SceneSpec,
}

/// Why a scenario file is unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// Not valid JSON for a scenario.
    #[error("task `{name}` is not valid JSON for a task: {message}")]
    Json {
        /// The scenario's file.
        name: String,
        /// serde's message.
        message: String,
    },
    /// The scene is bad.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An inconsistency in the scenario.
    #[error("task `{task}`: {message}")]
    Invalid {
        /// The scenario.
        task: String,
        /// What is wrong.
        message: String,
    },
}

const SCENES: &[(&str, &str)] = &[
    ("engine", include_str!("../../../assets/scenes/engine.json")),
    ("kitchen", include_str!("../../../assets/scenes/kitchen.json")),
];

/// The built-in scenario files, in the paper's order.
pub const SCENARIOS: &[(&str, &str)] = &[
    ("01_check_oil.json", include_str!("../../../assets/tasks/01_check_oil.json")),
    ("02_oil_cap.json", include_str!("../../../assets/tasks/02_oil_cap.json")),
    ("03_oil_filter.json", include_str!("../../../assets/tasks/03_oil_filter.json")),
    ("04_oil_change.json", include_str!("../../../assets/tasks/04_oil_change.json")),
    ("05_cooking_prep_1.json", include_str!("../../../assets/tasks/05_cooking_prep_1.json")),
    ("06_cooking_prep_2.json", include_str!("../../../assets/tasks/06_cooking_prep_2.json")),
];

/// The five extra scenario files: tasks beyond the paper's six in the same scenes, for
/// measuring methods on what they were not tuned on.
pub const EXTRA_SCENARIOS: &[(&str, &str)] = &[
    ("07_juice_to_shelf.json", include_str!("../../../assets/tasks/07_juice_to_shelf.json")),
    ("08_apple_in_fridge.json", include_str!("../../../assets/tasks/08_apple_in_fridge.json")),
    ("09_breakfast.json", include_str!("../../../assets/tasks/09_breakfast.json")),
    ("10_filter_and_oil.json", include_str!("../../../assets/tasks/10_filter_and_oil.json")),
    ("11_cap_and_oil.json", include_str!("../../../assets/tasks/11_cap_and_oil.json")),
];

/// The built-in scene called `name`.
pub fn builtin_scene(name: &str) -> Result<SceneSpec, ScenarioError> {
    let Some((_, text)) = SCENES.iter().find(|(n, _)| *n == name) else {
        return Err(ScenarioError::Invalid {
            task: name.to_string(),
            message: format!("no built-in scene `{name}`"),
        });
    };
    Ok(SceneSpec::from_json(name, text)?)
}

/// The six built-in scenarios, in the paper's order.
pub fn builtin_scenarios() -> Result<Vec<Scenario>, ScenarioError> {
    scenarios_of(SCENARIOS)
}

/// The five extra scenarios ([`EXTRA_SCENARIOS`]).
pub fn extra_scenarios() -> Result<Vec<Scenario>, ScenarioError> {
    scenarios_of(EXTRA_SCENARIOS)
}

fn scenarios_of(files: &[(&str, &str)]) -> Result<Vec<Scenario>, ScenarioError> {
    files
        .iter()
        .map(|(file, text)| {
            let spec: ScenarioSpec = serde_json::from_str(text).map_err(|e| {
                ScenarioError::Json { name: file.to_string(), message: e.to_string() }
            })?;
            Scenario::new(spec)
        })
        .collect()
}

/// The built-in scenario with id `id` (or its number: `1`..`6` the paper's, `7`..`11` the
/// extra ones).
pub fn builtin_scenario(id: &str) -> Result<Scenario, ScenarioError> {
    let mut scenarios = builtin_scenarios()?;
    scenarios.extend(extra_scenarios()?);
    let by_number = id.parse::<usize>().ok().and_then(|n| n.checked_sub(1));
    let ids: Vec<String> = scenarios.iter().map(|t| t.spec.id.clone()).collect();
    scenarios
        .into_iter()
        .enumerate()
        .find(|(k, t)| t.spec.id == id || Some(*k) == by_number)
        .map(|(_, t)| t)
        .ok_or_else(|| ScenarioError::Invalid {
            task: id.to_string(),
            message: format!("no such task (tasks: {})", ids.join(", ")),
        })
}

/// How far [`Scenario::perturbed`] moves a free object at most, metres (each ground axis).
pub const PERTURB_M: f32 = 0.025;

/// How far [`Scenario::perturbed`] turns a free object at most, radians.
pub const PERTURB_YAW_RAD: f32 = 0.15;

impl Scenario {
    /// The scenario `spec` in its built-in scene, checked (its objects are in the scene).
    pub fn new(spec: ScenarioSpec) -> Result<Scenario, ScenarioError> {
        let scene = builtin_scene(&spec.scene)?;
        let scenario = Scenario { spec, scene };
        scenario.validate()?;
        Ok(scenario)
    }

    /// Executes `plan` from the scenario's initial state.
    pub fn execute(&self, plan: &[Step]) -> Result<Execution, WorldError> {
        let mut world = World::new(&self.scene)?;
        execute(&mut world, plan)
    }

    /// The scenario with the placements of its free objects (those not mounted) changed,
    /// reproducibly by `seed`: each moves by up to [`PERTURB_M`] along the ground and turns by
    /// up to [`PERTURB_YAW_RAD`] about the vertical. A demonstration recorded in it shows a
    /// scene that differs from the built-in one.
    pub fn perturbed(&self, seed: u64) -> Scenario {
        let mut scene = self.scene.clone();
        for (k, o) in scene.objects.iter_mut().enumerate() {
            if o.mounted_on.is_some() {
                continue;
            }
            let mut rng = scene::SplitMix64::new(scene::rng::mix(seed ^ ((k as u64) << 32)));
            let pose = o.pose.to_pose();
            let (dx, dy) = (rng.signed_f32() * PERTURB_M, rng.signed_f32() * PERTURB_M);
            let yaw = rng.signed_f32() * PERTURB_YAW_RAD;
            let turn = crate::math::Rotation::from_rotation_z(yaw);
            let moved = crate::math::Pose::from_parts(
                pose.translation + crate::math::Vector::new(dx, dy, 0.0),
                turn * pose.rotation,
            );
            o.pose = crate::geometry::spec_of(&moved);
        }
        Scenario { spec: self.spec.clone(), scene }
    }

    /// Whether `action` is in the action library.
    pub fn has_action(&self, action: &str) -> bool {
        self.spec.actions.iter().any(|a| a == action)
    }

    fn validate(&self) -> Result<(), ScenarioError> {
        for o in self.spec.objects.iter().filter(|o| o.as_str() != "gripper") {
            if self.scene.object_index(o).is_none() {
                return Err(ScenarioError::Invalid {
                    task: self.spec.id.clone(),
                    message: format!("task object `{o}` is not in scene `{}`", self.scene.name),
                });
            }
        }
        Ok(())
    }
}
