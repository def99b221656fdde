//! Learned action schemas: lifted preconditions and effects over an action's parameters
//! (with at most one universally quantified variable), and the predicate table they use.

use crate::fact::{Fact, FactSet};
use crate::predicate::Predicate;
use crate::types::TypeId;

/// An argument of a lifted atom: one of the action's parameters or the quantified variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) enum Term {
    /// The action's parameter with this index.
    Param(u8),
    /// The universally quantified variable.
    Free,
}

/// A lifted atom.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct Pattern {
    /// The predicate (table index).
    pub pred: u16,
    /// How many of `terms` are used.
    pub arity: u8,
    /// The arguments.
    pub terms: [Term; 2],
}

impl Pattern {
    /// The used terms.
    pub(crate) fn terms(&self) -> &[Term] {
        &self.terms[..usize::from(self.arity).min(2)]
    }

    /// The ground atom for parameter values `args` and quantified value `z`.
    pub(crate) fn ground(&self, args: &[u16], z: u16) -> Fact {
        let mut out = [0u16; 2];
        for (slot, t) in self.terms().iter().enumerate() {
            out[slot] = match t {
                Term::Param(i) => args.get(usize::from(*i)).copied().unwrap_or(0),
                Term::Free => z,
            };
        }
        Fact { pred: self.pred, args: out }
    }
}

/// A precondition.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Condition {
    /// An atom over the parameters holds (or does not).
    Lit {
        /// Whether it must hold.
        positive: bool,
        /// The atom (no quantified variable).
        pattern: Pattern,
    },
    /// For every object `?z` other than the listed parameters, the atom does not hold.
    NoneOf {
        /// The atom (with the quantified variable).
        pattern: Pattern,
        /// Parameters `?z` may equal without the atom mattering.
        except: Vec<u8>,
    },
    /// Some object `?z` other than the parameters makes the atom hold.
    Some {
        /// The atom (with the quantified variable).
        pattern: Pattern,
    },
    /// For every object `?z`, if `antecedent` holds then `consequent` holds (or does not).
    Implies {
        /// The condition (with the quantified variable).
        antecedent: Pattern,
        /// Whether the consequent must hold.
        positive: bool,
        /// The consequence (with the quantified variable).
        consequent: Pattern,
    },
}

/// An effect.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Effect {
    /// The atom becomes true.
    Add(Pattern),
    /// The atom becomes false.
    Del(Pattern),
    /// For every object `?z` other than the listed parameters, the atom becomes false.
    DelAll {
        /// The atom (with the quantified variable).
        pattern: Pattern,
        /// Parameters `?z` is kept from.
        except: Vec<u8>,
    },
}

/// A learned action.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Schema {
    /// Its name.
    pub name: String,
    /// Its parameters' types.
    pub params: Vec<TypeId>,
    /// Its preconditions.
    pub pre: Vec<Condition>,
    /// Its effects.
    pub eff: Vec<Effect>,
    /// The occurrences (indices into the demonstration's annotated steps, in order) it was
    /// learned from.
    pub occurrences: Vec<usize>,
}

/// A predicate the learned model uses.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PredEntry {
    /// Its PDDL name.
    pub name: String,
    /// Its arity.
    pub arity: usize,
    /// The geometric predicate it is, if any.
    pub geo: Option<Predicate>,
    /// The schema whose memory it is, if it is a memory predicate.
    pub memory_of: Option<usize>,
}

/// The predicates: the geometric ones in [`Predicate::ALL`] order, then memory predicates.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PredTable {
    /// The predicates.
    pub entries: Vec<PredEntry>,
}

impl PredTable {
    /// The geometric vocabulary.
    pub(crate) fn geometric() -> PredTable {
        PredTable {
            entries: Predicate::ALL
                .iter()
                .map(|p| PredEntry {
                    name: p.name().to_string(),
                    arity: p.arity(),
                    geo: Some(*p),
                    memory_of: None,
                })
                .collect(),
        }
    }

    /// Adds the memory predicate of schema `schema` (named `done_ACTION`) and returns its
    /// index.
    pub(crate) fn add_memory(&mut self, schema: usize, action: &str, arity: usize) -> u16 {
        if let Some(i) = self.entries.iter().position(|e| e.memory_of == Some(schema)) {
            return i as u16;
        }
        let mut name = format!("done_{action}");
        while self.entries.iter().any(|e| e.name == name) {
            name.push('_');
        }
        self.entries.push(PredEntry { name, arity, geo: None, memory_of: Some(schema) });
        (self.entries.len() - 1) as u16
    }

    /// The entry of predicate `pred`.
    pub(crate) fn get(&self, pred: u16) -> Option<&PredEntry> {
        self.entries.get(usize::from(pred))
    }

    /// Whether a goal may ask for predicate `pred` as part of the demonstrated final state
    /// (memory predicates enter the goal only through [`crate::memory`]).
    pub(crate) fn goal_eligible(&self, pred: u16) -> bool {
        self.get(pred).and_then(|e| e.geo).is_some_and(Predicate::goal_eligible)
    }
}

/// Whether `except` lets `z` escape: `z` is one of the listed parameters' values.
fn excepted(except: &[u8], args: &[u16], z: u16) -> bool {
    except.iter().any(|&i| args.get(usize::from(i)) == Some(&z))
}

impl Condition {
    /// Whether the condition holds in `state` for parameter values `args`, with
    /// `n_objects` objects to quantify over.
    pub(crate) fn holds(&self, args: &[u16], state: &FactSet, n_objects: usize) -> bool {
        match self {
            Condition::Lit { positive, pattern } => {
                state.contains(&pattern.ground(args, 0)) == *positive
            }
            Condition::NoneOf { pattern, except } => (0..n_objects as u16)
                .filter(|&z| !excepted(except, args, z))
                .all(|z| !state.contains(&pattern.ground(args, z))),
            Condition::Some { pattern } => (0..n_objects as u16)
                .filter(|z| !args.contains(z))
                .any(|z| state.contains(&pattern.ground(args, z))),
            Condition::Implies { antecedent, positive, consequent } => {
                (0..n_objects as u16).all(|z| {
                    !state.contains(&antecedent.ground(args, z))
                        || state.contains(&consequent.ground(args, z)) == *positive
                })
            }
        }
    }
}

impl Schema {
    /// The state after applying the action (deletions first, then additions, as in PDDL).
    pub(crate) fn apply(&self, args: &[u16], state: &FactSet, n_objects: usize) -> FactSet {
        let mut next = state.clone();
        for e in &self.eff {
            match e {
                Effect::Del(p) => {
                    next.remove(&p.ground(args, 0));
                }
                Effect::DelAll { pattern, except } => {
                    for z in (0..n_objects as u16).filter(|&z| !excepted(except, args, z)) {
                        next.remove(&pattern.ground(args, z));
                    }
                }
                Effect::Add(_) => {}
            }
        }
        for e in &self.eff {
            if let Effect::Add(p) = e {
                next.insert(p.ground(args, 0));
            }
        }
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fact::pred_id;

    fn at(t: Term) -> Pattern {
        Pattern { pred: pred_id(Predicate::At), arity: 1, terms: [t, Term::Param(0)] }
    }

    #[test]
    fn quantified_conditions_and_effects_skip_their_exceptions() {
        let state: FactSet = [Fact::geo(Predicate::At, &[2])].into_iter().collect();
        let none = Condition::NoneOf { pattern: at(Term::Free), except: vec![0] };
        assert!(none.holds(&[2], &state, 4));
        assert!(!none.holds(&[1], &state, 4));
        let schema = Schema {
            name: "move_to".into(),
            params: vec![0],
            pre: vec![],
            eff: vec![
                Effect::Add(at(Term::Param(0))),
                Effect::DelAll { pattern: at(Term::Free), except: vec![0] },
            ],
            occurrences: vec![],
        };
        let next = schema.apply(&[3], &state, 4);
        assert_eq!(next.into_iter().collect::<Vec<_>>(), vec![Fact::geo(Predicate::At, &[3])]);
    }
}
