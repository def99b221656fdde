//! What the demonstration achieved: the final literals of the objects it changed (atoms
//! that hold at the end, and atoms that held at some point but no longer do), over the
//! predicates a goal may ask for. Memory atoms are added by [`crate::memory`].

use std::collections::BTreeSet;

use crate::fact::{Fact, FactSet};
use crate::schema::PredTable;

/// The demonstrated goal's literals, and those left out.
#[derive(Clone, Debug, Default)]
pub(crate) struct Achieved {
    /// Literals (atom, value) the goal asks for.
    pub literals: Vec<(Fact, bool)>,
    /// Literals the model predicts but the observed final state contradicts (left out).
    pub contradicted: Vec<(Fact, bool)>,
}

/// The final literals of the changed objects: `states` are the model's states along the
/// demonstration (initial first, final last), `observed_last` the observed final state.
pub(crate) fn achieved(table: &PredTable, states: &[FactSet], observed_last: &FactSet) -> Achieved {
    let mut changed: BTreeSet<u16> = BTreeSet::new();
    let mut ever: BTreeSet<Fact> = BTreeSet::new();
    for w in states.windows(2) {
        for f in w[0].symmetric_difference(&w[1]) {
            let arity = table.get(f.pred).map_or(0, |e| e.arity);
            changed.extend(f.args[..arity.min(2)].iter().copied());
        }
    }
    for s in states {
        ever.extend(s.iter().copied());
    }
    let mut out = Achieved::default();
    let Some(last) = states.last() else { return out };
    let involves_changed = |f: &Fact| {
        let arity = table.get(f.pred).map_or(0, |e| e.arity);
        f.args[..arity.min(2)].iter().any(|a| changed.contains(a))
    };
    for f in &ever {
        if !table.goal_eligible(f.pred) || !involves_changed(f) {
            continue;
        }
        let value = last.contains(f);
        if observed_last.contains(f) == value {
            out.literals.push((*f, value));
        } else {
            out.contradicted.push((*f, value));
        }
    }
    out
}
