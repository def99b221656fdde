//! The heart of pddl-art's built-in offline provider: PDDL induced from a demonstration's
//! data, deterministically and without a model. A geometric predicate vocabulary is
//! evaluated on the trajectory's samples ([`states`]); a SAM-style learner turns the
//! annotated action segments into lifted action schemas (preconditions from the states
//! before, effects from the changes across), memory predicates are added where the goal
//! would not witness a step, and the problem is the demonstration's initial state and what
//! it achieved ([`induce`]). The demonstration is always a valid plan of the result.
//!
//! With a built-in scene ([`scene_of`]) the vocabulary knows its tubes, threaded mounts,
//! surfaces, container interiors, doors and inspection zone, and types come from the kinds
//! of objects and places. Without one it relates objects to each other, types objects by the
//! roles they play in the steps, and every action remembers that it was done, so that the
//! demonstrated order of each object's actions becomes a precondition.
//!
//! **API boundary.** Values in, values out: no I/O, clock or threads; compiles for
//! `wasm32-unknown-unknown`. Nothing panics on any input.

mod entity;
mod error;
mod explain;
mod fact;
mod geometry;
mod goal;
mod induced;
mod learned;
mod learner;
mod memory;
mod predicate;
mod printer;
pub mod recognize;
mod relaxed;
mod replay;
mod schema;
mod state;
mod steps;
#[cfg(test)]
mod testing;
mod tracker;
mod types;
pub mod vocabulary;

use demo::{Annotations, Demo};
use scene::SceneSpec;

pub use entity::MAX_OBJECTS;
pub use error::InduceError;
pub use induced::{Induced, LearnedAction, MemoryNote, ObjectInfo, SegmentUse};
pub use learned::{LearnedPlaces, learn_places};
pub use predicate::Predicate;
pub use recognize::{Recognition, RecognizeError, Recognized, Recognizer, recognize};
pub use state::{Atom, State, states, states_with};
pub use vocabulary::Places;

use crate::fact::Fact;
use crate::learner::{Episode, learn};
use crate::memory::Verdict;
use crate::printer::Printer;
use crate::steps::{occurrences, step_names};
use crate::vocabulary::Observer;

/// The built-in scene a demonstration names (`demo.meta.task.scene`), if there is one.
pub fn scene_of(demo: &Demo) -> Option<SceneSpec> {
    demo.meta.task.scene.as_deref().and_then(|name| sim::scenario::builtin_scene(name).ok())
}

/// Induces a PDDL domain and problem from `demo` and its annotated action segments
/// (`annotations`, grading data the caller hands over explicitly), with the static places of
/// `scene` (normally [`scene_of`] the demo) when given.
pub fn induce(
    demo: &Demo,
    annotations: &Annotations,
    scene: Option<&SceneSpec>,
) -> Result<Induced, InduceError> {
    induce_with(demo, annotations, Places::from_scene(scene))
}

/// [`induce`] with what the vocabulary knows of the places: the scene's static geometry, or
/// what the demonstration's own trajectory showed of them ([`learn_places`]).
pub fn induce_with(
    demo: &Demo,
    annotations: &Annotations,
    places: Places<'_>,
) -> Result<Induced, InduceError> {
    induce_hinted(demo, annotations, places, &Hints::default())
}

/// What feedback on an earlier draft tells the inducer.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Hints {
    /// Actions a plan of the earlier draft executed where the robot could not: they learn
    /// their preconditions tolerating one odd boundary observation among their occurrences
    /// (an atom that held before all of at least three occurrences but one is required).
    pub tolerant: Vec<String>,
}

/// [`induce_with`], told by `hints` what feedback on an earlier draft said.
pub fn induce_hinted(
    demo: &Demo,
    annotations: &Annotations,
    places: Places<'_>,
    hints: &Hints,
) -> Result<Induced, InduceError> {
    let occurrences = occurrences(demo, annotations)?;
    let names = step_names(annotations);
    let observer = Observer::new(demo, annotations, places, &names)?;
    let universe = &observer.universe;
    let n = universe.len();
    let mut args = Vec::with_capacity(occurrences.len());
    for o in &occurrences {
        let mut a = Vec::with_capacity(o.args.len());
        for name in &o.args {
            let Some(i) = universe.find(name) else {
                return Err(InduceError::BadName { step: o.step + 1, name: name.clone() });
            };
            a.push(i as u16);
        }
        args.push(a);
    }
    let last_sample = observer.len().saturating_sub(1);
    let episode = Episode {
        pre: occurrences.iter().map(|o| observer.observe(o.start)).collect(),
        post: occurrences.iter().map(|o| observer.observe(o.end)).collect(),
        init: observer.observe(0),
        last: observer.observe(last_sample),
        occurrences,
        args,
    };
    let mut learned = learn(universe, &episode, matches!(places, Places::Unknown), &hints.tolerant);
    let replayed = replay::replay(&mut learned, &episode, n);
    let achieved = goal::achieved(&learned.table, &replayed.states, &episode.last);
    let object_types: Vec<usize> = universe.entities.iter().map(|e| e.ty).collect();
    let memories = memory::choose(
        &mut learned,
        &episode,
        &replayed.states,
        &achieved.literals,
        &object_types,
        &universe.types,
    );
    let mut goal = achieved.literals.clone();
    goal.extend(memories.iter().filter(|m| m.verdict == Verdict::Kept).map(|m| (m.fact, true)));
    let printed_facts: Vec<Fact> =
        episode.init.iter().copied().chain(goal.iter().map(|(f, _)| *f)).collect();
    let printer = Printer::new(universe, &learned.table, &learned.schemas, printed_facts.iter());

    Ok(explain::explain(&explain::Parts {
        demo,
        places,
        observer: &observer,
        episode: &episode,
        learned: &learned,
        replayed: &replayed,
        achieved: &achieved,
        memories: &memories,
        goal: &goal,
        printer: &printer,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::stacking;

    #[test]
    fn a_synthetic_stacking_demo_becomes_a_solvable_model() {
        let f = stacking();
        let induced = induce(&f.demo, &f.annotations, None).unwrap();
        let place = induced.actions.iter().find(|a| a.name == "place").unwrap();
        // Without a scene, the roles tell the cube from the plate.
        assert_eq!(place.parameters, ["?i1 - item1", "?i2 - item2"]);
        for e in ["(hand_empty)", "(not (holding ?i1))", "(on ?i1 ?i2)"] {
            assert!(place.effects.contains(&e.to_string()), "{e} not in {:?}", place.effects);
        }
        let grasp = induced.actions.iter().find(|a| a.name == "grasp").unwrap();
        assert!(grasp.preconditions.contains(&"(at ?i)".to_string()), "{:?}", grasp.preconditions);
        assert!(induced.goal.contains(&"(on cube plate)".to_string()), "{:?}", induced.goal);
        assert!(induced.unlearned_actions.contains(&"release".to_string()));
        // Every step is forced by the goal: no memory atom is needed.
        assert!(induced.memory.iter().all(|m| !m.in_goal), "{:?}", induced.memory);
        // The demonstration is a valid plan of the model (checked by the planner's own,
        // independent validator).
        let plan = "(move_to cube)\n(grasp cube)\n(place cube plate)\n";
        let (d, p) = (induced.domain.as_str(), induced.problem.as_str());
        let a = pddl::analyze(pddl::Input { domain: d, problem: Some(p), plan: Some(plan) });
        assert!(a.diagnostics.is_empty(), "{:?}\n{d}\n{p}", a.diagnostics);
        let (Some(problem), Some(parsed)) = (&a.problem, &a.plan) else { panic!("unparsed") };
        let texts = pddl::Texts { domain: d, problem: p, plan };
        let v = planner::validate::validate(&a.domain, problem, parsed, texts);
        assert!(v.valid, "{:?}", v.failure);
    }

    #[test]
    fn actions_without_arguments_and_unknown_places_are_fine() {
        let mut f = stacking();
        f.annotations.steps[0].step = "(wave)".into();
        f.annotations.steps[2].step = "(place cube shelf)".into();
        let induced = induce(&f.demo, &f.annotations, None).unwrap();
        assert!(induced.objects.iter().any(|o| o.name == "shelf" && o.ty == "place"));
        let a = pddl::analyze(pddl::Input {
            domain: &induced.domain,
            problem: Some(&induced.problem),
            plan: None,
        });
        assert!(!a.has_errors(), "{:?}\n{}\n{}", a.diagnostics, induced.domain, induced.problem);
    }

    #[test]
    fn pddl_names_are_made_safe() {
        assert_eq!(explain::pddl_name("check-oil", "d-"), "check-oil");
        assert_eq!(explain::pddl_name("My Task #1", "d-"), "my-task--1");
        assert_eq!(explain::pddl_name("1st", "d-"), "d-1st");
    }
}
