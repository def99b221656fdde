//! A ground atom in compact form (predicate and object indices), and sets of them.

use std::collections::BTreeSet;

use crate::predicate::Predicate;

/// A ground atom: a predicate (an index into the inducer's predicate table: the geometric
/// predicates in [`Predicate::ALL`] order, then the memory predicates) and up to two object
/// indices (unused slots are 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct Fact {
    /// The predicate.
    pub pred: u16,
    /// The arguments.
    pub args: [u16; 2],
}

/// A state: the atoms that hold.
pub(crate) type FactSet = BTreeSet<Fact>;

/// The table index of a geometric predicate.
pub(crate) fn pred_id(p: Predicate) -> u16 {
    Predicate::ALL.iter().position(|q| *q == p).map_or(0, |i| i as u16)
}

impl Fact {
    /// A geometric atom.
    pub(crate) fn geo(p: Predicate, args: &[usize]) -> Fact {
        Fact::new(pred_id(p), args)
    }

    /// An atom of table predicate `pred`.
    pub(crate) fn new(pred: u16, args: &[usize]) -> Fact {
        let a = |k: usize| args.get(k).map_or(0, |&x| x as u16);
        Fact { pred, args: [a(0), a(1)] }
    }
}
