//! Memory predicates: where the demonstrated goal does not witness a step (none of its
//! changes survives to the end in the goal: it was undone, as unscrewing a cap that is
//! screwed back, or it changed nothing geometric, as pouring or inspecting), the step's
//! action gets a `done_ACTION` effect and the goal asks for it, unless the step is a
//! landmark of the goal anyway (every plan must contain it, in the delete relaxation).

use crate::fact::{Fact, FactSet};
use crate::learner::{Episode, Learned};
use crate::relaxed::{Ground, ground_actions, reachable};
use crate::schema::{Condition, Effect, Pattern, Term};
use crate::types::Types;

/// Why a step got a memory atom in the goal, or why it did not need one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// The goal asks for the memory atom.
    Kept,
    /// Every plan for the goal contains the step anyway.
    Landmark,
    /// The action has more parameters than memory atoms support.
    TooManyParameters,
}

/// A step the goal did not witness.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Memory {
    /// The schema.
    pub schema: usize,
    /// The arguments.
    pub args: Vec<u16>,
    /// The steps (episode indices) it stands for.
    pub occurrences: Vec<usize>,
    /// The memory atom.
    pub fact: Fact,
    /// The verdict.
    pub verdict: Verdict,
}

/// Whether step `o` changed a goal-eligible literal that stays as it left it to the end.
fn witnessed(learned: &Learned, states: &[FactSet], o: usize, goal: &[(Fact, bool)]) -> bool {
    let (Some(before), Some(after)) = (states.get(o), states.get(o + 1)) else { return false };
    before.symmetric_difference(after).any(|f| {
        let value = after.contains(f);
        learned.table.goal_eligible(f.pred)
            && states[o + 1..].iter().all(|s| s.contains(f) == value)
            && goal.contains(&(*f, value))
    })
}

/// Chooses the memory atoms: adds `done_ACTION` effects to the schemas that need them and
/// returns every unwitnessed step with its verdict; the goal is `goal` plus the kept atoms.
pub(crate) fn choose(
    learned: &mut Learned,
    episode: &Episode,
    states: &[FactSet],
    goal: &[(Fact, bool)],
    object_types: &[usize],
    types: &Types,
) -> Vec<Memory> {
    let mut memories: Vec<Memory> = Vec::new();
    let witnessed_steps: Vec<bool> =
        (0..episode.occurrences.len()).map(|o| witnessed(learned, states, o, goal)).collect();
    for (o, &k) in learned.schema_of.iter().enumerate() {
        let args = &episode.args[o];
        let same = |o2: usize| learned.schema_of[o2] == k && episode.args[o2] == *args;
        if (0..witnessed_steps.len()).any(|o2| same(o2) && witnessed_steps[o2]) {
            continue;
        }
        if let Some(m) = memories.iter_mut().find(|m| m.schema == k && m.args == *args) {
            m.occurrences.push(o);
            continue;
        }
        let too_many = args.len() > 2;
        let arity = args.len().min(2);
        let name = learned.schemas[k].name.clone();
        let pred = learned.table.add_memory(k, &name, arity);
        memories.push(Memory {
            schema: k,
            args: args.clone(),
            occurrences: vec![o],
            fact: Fact {
                pred,
                args: [args.first().copied().unwrap_or(0), args.get(1).copied().unwrap_or(0)],
            },
            verdict: if too_many { Verdict::TooManyParameters } else { Verdict::Kept },
        });
    }
    // The memory effect, on every schema with an unwitnessed step.
    for m in memories.iter().filter(|m| m.verdict == Verdict::Kept) {
        let Some(s) = learned.schemas.get_mut(m.schema) else { continue };
        // Unused slots are `Free`, as the learner writes them.
        let term = |i: usize| if i < m.args.len() { Term::Param(i as u8) } else { Term::Free };
        let pattern =
            Pattern { pred: m.fact.pred, arity: m.args.len() as u8, terms: [term(0), term(1)] };
        if !s.eff.contains(&Effect::Add(pattern)) {
            s.eff.push(Effect::Add(pattern));
        }
    }
    prune_landmarks(learned, &episode.init, goal, object_types, types, &mut memories);
    if memories.iter().all(|m| m.verdict != Verdict::Kept)
        && goal.iter().all(|(f, v)| episode.init.contains(f) == *v)
    {
        // The goal already holds at the start: keep the last step's memory after all.
        if let Some(m) = memories
            .iter_mut()
            .filter(|m| m.verdict == Verdict::Landmark)
            .max_by_key(|m| m.occurrences.last().copied())
        {
            m.verdict = Verdict::Kept;
        }
    }
    // Schemas whose memory atoms are all dropped lose the effect again, unless a
    // precondition asks for it.
    let required: Vec<u16> = learned
        .schemas
        .iter()
        .flat_map(|s| &s.pre)
        .filter_map(|c| match c {
            Condition::Lit { positive: true, pattern } | Condition::Some { pattern } => {
                Some(pattern.pred)
            }
            _ => None,
        })
        .collect();
    for (k, s) in learned.schemas.iter_mut().enumerate() {
        let needed = memories.iter().any(|m| m.schema == k && m.verdict == Verdict::Kept);
        if !needed {
            s.eff.retain(|e| {
                !matches!(e, Effect::Add(p)
                    if learned.table.get(p.pred).is_some_and(|t| t.memory_of == Some(k))
                        && !required.contains(&p.pred))
            });
        }
    }
    memories
}

/// Marks as landmarks the memory atoms whose steps every plan for the rest of the goal
/// contains, latest steps first; a landmark of a goal is one of every larger goal, so a
/// final check that re-adds any that stopped being landmarks keeps the result sound.
fn prune_landmarks(
    learned: &Learned,
    init: &FactSet,
    goal: &[(Fact, bool)],
    object_types: &[usize],
    types: &Types,
    memories: &mut [Memory],
) {
    let Some(ground) = ground_actions(&learned.schemas, object_types, types) else { return };
    let n = object_types.len();
    let index =
        |m: &Memory| ground.iter().position(|g: &Ground| g.schema == m.schema && g.args == m.args);
    let goal_with = |memories: &[Memory], skip: Option<usize>| -> Vec<(Fact, bool)> {
        let mut g = goal.to_vec();
        for (i, m) in memories.iter().enumerate() {
            if m.verdict == Verdict::Kept && Some(i) != skip {
                g.push((m.fact, true));
            }
        }
        g
    };
    let mut order: Vec<usize> = (0..memories.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(memories[i].occurrences.last().copied()));
    for &i in &order {
        if memories[i].verdict != Verdict::Kept {
            continue;
        }
        let Some(g) = index(&memories[i]) else { continue };
        let rest = goal_with(memories, Some(i));
        if !reachable(&learned.schemas, &ground, init, n, &rest, Some(g)) {
            memories[i].verdict = Verdict::Landmark;
        }
    }
    loop {
        let final_goal = goal_with(memories, None);
        let mut restored = false;
        for m in memories.iter_mut().filter(|m| m.verdict == Verdict::Landmark) {
            let still = index(m).is_some_and(|g| {
                !reachable(&learned.schemas, &ground, init, n, &final_goal, Some(g))
            });
            if !still {
                m.verdict = Verdict::Kept;
                restored = true;
            }
        }
        if !restored {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::testing::{demo, point};

    #[test]
    fn a_step_that_changes_nothing_is_remembered_in_the_goal() {
        // Reach for the cube, grasp it, lift it and put it back where it was.
        let mut t = Vec::new();
        for k in 0..10 {
            t.push(point(k, [0.0, 0.0, 0.6 - 0.06 * k as f64], 1.0, [0.0; 3]));
        }
        for k in 10..15 {
            t.push(point(k, [0.0; 3], 1.0 - 0.15 * (k - 9) as f64, [0.0; 3]));
        }
        for k in 15..30 {
            let z = 0.2 * (1.0 - ((k as f64 - 22.0) / 7.0).powi(2)).max(0.0);
            t.push(point(k, [0.0, 0.0, z], 0.25, [0.0, 0.0, z]));
        }
        let d =
            demo(t, &[("(move_to cube)", 0, 9), ("(grasp cube)", 9, 14), ("(shake cube)", 14, 29)]);
        let induced = crate::induce(&d.demo, &d.annotations, None).unwrap();
        assert!(induced.goal.contains(&"(done_shake cube)".to_string()), "{:?}", induced.goal);
        let shake = induced.memory.iter().find(|m| m.atom == "(done_shake cube)").unwrap();
        assert!(shake.in_goal && shake.steps == [3]);
        // Reaching and grasping are forced by shaking: no memory for them.
        assert!(induced.memory.iter().filter(|m| m.in_goal).count() == 1, "{:?}", induced.memory);
    }
}
