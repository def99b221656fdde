//! Replaying the demonstration in the learned model: from the observed initial state, each
//! annotated step is applied by its schema. A precondition that fails on the way (the
//! model's state drifted from the observed one where an effect could not be expressed) is
//! dropped, so the demonstration itself is always a valid plan of the learned model.

use crate::fact::FactSet;
use crate::learner::{Episode, Learned};
use crate::schema::Condition;

/// The model's states along the demonstration.
#[derive(Clone, Debug)]
pub(crate) struct Replay {
    /// The state before each step and, last, the final state (`len = steps + 1`).
    pub states: Vec<FactSet>,
    /// Preconditions dropped, per schema, with the step where they failed.
    pub dropped: Vec<Vec<(Condition, usize)>>,
}

/// Replays `episode` in `learned`, dropping the preconditions that fail.
pub(crate) fn replay(learned: &mut Learned, episode: &Episode, n_objects: usize) -> Replay {
    let mut dropped: Vec<Vec<(Condition, usize)>> = vec![Vec::new(); learned.schemas.len()];
    let mut state = episode.init.clone();
    let mut states = Vec::with_capacity(episode.occurrences.len() + 1);
    for (o, &k) in learned.schema_of.iter().enumerate() {
        let args = &episode.args[o];
        let Some(schema) = learned.schemas.get_mut(k) else { continue };
        let (keep, fail): (Vec<Condition>, Vec<Condition>) = std::mem::take(&mut schema.pre)
            .into_iter()
            .partition(|c| c.holds(args, &state, n_objects));
        schema.pre = keep;
        dropped[k].extend(fail.into_iter().map(|c| (c, o)));
        let next = schema.apply(args, &state, n_objects);
        states.push(std::mem::replace(&mut state, next));
    }
    states.push(state);
    Replay { states, dropped }
}
