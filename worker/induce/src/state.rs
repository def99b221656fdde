//! Symbolic states of a demonstration: the geometric atoms that hold at each trajectory
//! sample, by name.

use demo::{Annotations, Demo};
use pddl::GroundAtom;
use scene::SceneSpec;
use serde::Serialize;

use crate::entity::Universe;
use crate::error::InduceError;
use crate::fact::{Fact, FactSet};
use crate::predicate::Predicate;
use crate::steps::step_names;
use crate::vocabulary::{Observer, Places};

/// A ground atom of the geometric vocabulary, by name: `(on milk counter)`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct Atom {
    /// The predicate.
    pub predicate: Predicate,
    /// The objects, in the predicate's order.
    pub args: Vec<String>,
}

impl std::fmt::Display for Atom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}", self.predicate.name())?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        f.write_str(")")
    }
}

/// The atoms that hold at one trajectory sample.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct State {
    /// The sample's index.
    pub sample: usize,
    /// Its time, seconds.
    pub t_s: f64,
    /// The atoms that hold, sorted.
    pub atoms: Vec<Atom>,
}

impl State {
    /// Whether the atom written `text` (`(on milk counter)` or `on milk counter`, any case)
    /// holds; text that is neither form holds nothing.
    pub fn holds(&self, text: &str) -> bool {
        GroundAtom::parse(text)
            .or_else(|_| GroundAtom::parse_bare(text))
            .is_ok_and(|atom| self.holds_atom(&atom))
    }

    /// Whether `atom` holds (names compared in any case).
    pub fn holds_atom(&self, atom: &GroundAtom) -> bool {
        self.atoms.iter().any(|a| {
            a.predicate.name().eq_ignore_ascii_case(&atom.name)
                && a.args.len() == atom.args.len()
                && a.args.iter().zip(&atom.args).all(|(x, y)| x.eq_ignore_ascii_case(y))
        })
    }
}

/// The atom of a geometric fact, by name (`None` for memory facts).
pub(crate) fn atom_of(universe: &Universe, f: &Fact) -> Option<Atom> {
    let predicate = *Predicate::ALL.get(usize::from(f.pred))?;
    let args = f.args[..predicate.arity()]
        .iter()
        .map(|&i| universe.name(usize::from(i)).to_string())
        .collect();
    Some(Atom { predicate, args })
}

/// Named atoms of a fact set.
pub(crate) fn atoms_of(universe: &Universe, facts: &FactSet) -> Vec<Atom> {
    let mut atoms: Vec<Atom> = facts.iter().filter_map(|f| atom_of(universe, f)).collect();
    atoms.sort();
    atoms
}

/// The geometric atoms that hold at every sample of `demo`'s trajectory, over its task
/// objects and the places its annotated steps (`annotations`) name (the scene's static places
/// are known when `scene` is given; without one, objects are related to each other instead,
/// and typed by the roles they play in the steps).
pub fn states(
    demo: &Demo,
    annotations: &Annotations,
    scene: Option<&SceneSpec>,
) -> Result<Vec<State>, InduceError> {
    states_with(demo, annotations, Places::from_scene(scene))
}

/// [`states`] with what the vocabulary knows of the places: the scene's, or those learned
/// from a demonstration ([`crate::learn_places`], applied here to any trajectory, such as an
/// execution's).
pub fn states_with(
    demo: &Demo,
    annotations: &Annotations,
    places: Places<'_>,
) -> Result<Vec<State>, InduceError> {
    let names = step_names(annotations);
    let observer = Observer::new(demo, annotations, places, &names)?;
    Ok((0..observer.len())
        .map(|k| State {
            sample: k,
            t_s: observer.time_s(k),
            atoms: atoms_of(&observer.universe, &observer.observe(k)),
        })
        .collect())
}
