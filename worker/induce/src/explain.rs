//! The explanation of an induced model: the PDDL texts with their header, and per action
//! the segments used, the learned preconditions and effects, what was dropped and why; the
//! memory atoms and their verdicts; notes.

use demo::Demo;

use crate::fact::Fact;
use crate::goal::Achieved;
use crate::induced::{Induced, LearnedAction, MemoryNote, ObjectInfo, SegmentUse};
use crate::learner::{Episode, Learned};
use crate::memory::{Memory, Verdict};
use crate::printer::Printer;
use crate::replay::Replay;
use crate::state::atom_of;
use crate::vocabulary::{Observer, Places};

/// Everything the explanation is made from.
pub(crate) struct Parts<'a> {
    /// The demonstration.
    pub demo: &'a Demo,
    /// What the vocabulary knows of the places.
    pub places: Places<'a>,
    /// The vocabulary's observer (the objects, the samples' times).
    pub observer: &'a Observer<'a>,
    /// The observed steps and states.
    pub episode: &'a Episode,
    /// The learned model.
    pub learned: &'a Learned,
    /// The model's replay of the demonstration.
    pub replayed: &'a Replay,
    /// What the demonstration achieved.
    pub achieved: &'a Achieved,
    /// The memory atoms considered.
    pub memories: &'a [Memory],
    /// The goal.
    pub goal: &'a [(Fact, bool)],
    /// The PDDL printer.
    pub printer: &'a Printer<'a>,
}

/// A PDDL name made of `text`: lower case, other characters as `-`, starting with a letter.
pub(crate) fn pddl_name(text: &str, fallback: &str) -> String {
    let s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    if s.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) {
        s
    } else {
        format!("{fallback}{s}")
    }
}

/// The induced PDDL and its explanation.
pub(crate) fn explain(parts: &Parts<'_>) -> Induced {
    let Parts {
        demo,
        places,
        observer,
        episode,
        learned,
        replayed,
        achieved,
        memories,
        goal,
        printer,
    } = *parts;
    let universe = &observer.universe;
    let id = demo.meta.task.id.as_deref().unwrap_or("demo");
    let domain_name = pddl_name(id, "d-");
    let problem_name = format!("{domain_name}-demo");
    let header = vec![
        format!(
            "Induced by pddl-art's built-in offline provider from the {} annotated steps of a demonstration of `{id}`",
            episode.occurrences.len()
        ),
        format!(
            "({} samples; geometric predicates, SAM-style action models, memory predicates).",
            observer.len()
        ),
    ];
    let domain = printer.domain(&domain_name, &header, goal);
    let problem = printer.problem(&problem_name, &domain_name, &header, &episode.init, goal);

    let step_text = |o: usize| episode.occurrences.get(o).map_or(0, |x| x.step + 1);
    let describe = |o: usize, f: &Fact| {
        let atom = atom_of(universe, f).map_or_else(|| printer.fact(f), |a| a.to_string());
        format!("step {}: {atom}", step_text(o))
    };
    let actions = learned
        .schemas
        .iter()
        .enumerate()
        .map(|(k, s)| LearnedAction {
            name: s.name.clone(),
            parameters: printer.parameters(k),
            segments: s
                .occurrences
                .iter()
                .filter_map(|&o| episode.occurrences.get(o))
                .map(|o| SegmentUse {
                    step: o.step + 1,
                    text: o.text.clone(),
                    samples: [o.start, o.end],
                    t_s: [observer.time_s(o.start), observer.time_s(o.end)],
                })
                .collect(),
            preconditions: s.pre.iter().map(|c| printer.condition(k, c)).collect(),
            effects: s.eff.iter().map(|e| printer.effect(k, e)).collect(),
            implied_preconditions: learned
                .redundant
                .get(k)
                .into_iter()
                .flatten()
                .map(|c| printer.condition(k, c))
                .collect(),
            dropped_preconditions: replayed
                .dropped
                .get(k)
                .into_iter()
                .flatten()
                .map(|(c, o)| {
                    format!(
                        "{} (false in the model's replay before step {})",
                        printer.condition(k, c),
                        step_text(*o)
                    )
                })
                .collect(),
            unexplained_changes: learned
                .unexplained
                .iter()
                .filter(|u| learned.schema_of.get(u.occurrence) == Some(&k))
                .map(|u| {
                    let how = if u.became_true { "became true" } else { "became false" };
                    format!("{} {how}", describe(u.occurrence, &u.fact))
                })
                .collect(),
        })
        .collect();
    let memory = memories
        .iter()
        .map(|m| MemoryNote {
            atom: printer.fact(&m.fact),
            steps: m.occurrences.iter().map(|&o| step_text(o)).collect(),
            in_goal: m.verdict == Verdict::Kept,
            reason: match m.verdict {
                Verdict::Kept => "nothing it changes survives to the end in the goal, and plans for the rest of the goal need not do it".to_string(),
                Verdict::Landmark => "nothing it changes survives in the goal, but every plan for the goal must do it anyway".to_string(),
                Verdict::TooManyParameters => "memory atoms take at most two arguments; this step is not remembered".to_string(),
            },
        })
        .collect();
    let mut notes = Vec::new();
    if let (Some(s), Some(named)) = (places.scene(), demo.meta.task.scene.as_deref())
        && !s.name.eq_ignore_ascii_case(named)
    {
        notes.push(format!(
            "the demonstration names scene `{named}`, but scene `{}` was given",
            s.name
        ));
    }
    if let Places::Learned(l) = places {
        notes.push("places learned from the trajectory, not read from a scene: rests_at is where the steps naming a place leave things, and doors are as the gripper turned them".to_string());
        notes.extend(l.describe());
    }
    if matches!(places, Places::Unknown) {
        notes.push("no scene: tubes, mounts, surfaces and containers are unknown; objects are related to each other (on, near), typed by their roles, and actions remember that they were done (done_*) to keep the demonstrated order".to_string());
    }
    for (f, v) in &achieved.contradicted {
        notes.push(format!(
            "left out of the goal: {} (the model predicts it, the observed final state does not)",
            printer.literal(f, *v)
        ));
    }
    let learned_names: Vec<&str> = learned.schemas.iter().map(|s| s.name.as_str()).collect();
    let unlearned_actions = demo
        .meta
        .task
        .actions
        .iter()
        .filter(|a| !learned_names.iter().any(|l| l.eq_ignore_ascii_case(a)))
        .cloned()
        .collect();
    Induced {
        domain,
        problem,
        objects: universe
            .entities
            .iter()
            .map(|e| ObjectInfo { name: e.name.clone(), ty: universe.types.name(e.ty).to_string() })
            .collect(),
        actions,
        memory,
        init: episode.init.iter().map(|f| printer.fact(f)).collect(),
        goal: goal.iter().map(|(f, v)| printer.literal(f, *v)).collect(),
        unlearned_actions,
        notes,
    }
}
