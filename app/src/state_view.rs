//! The state at the cursor: the final plan simulated on the final PDDL ([`PlanStates`],
//! from the worker), shown for the step under the timeline's cursor (or the selected step):
//! the atoms true before it, what it added and deleted, its false preconditions if it could
//! not apply, and which goal literals hold at the plan's end.

use leptos::prelude::*;
use protocol::{PlanStates, Tracks};

use crate::playback::Lane;
use crate::viewer::Viewer;

/// The step shown: the selected one, else the one whose interval on `lane` holds `frame`
/// (the last such, as intervals may touch), else none (before the first step or after the
/// last: the end state is shown).
pub fn step_at(
    tracks: &Tracks,
    selected: Option<usize>,
    lane: Lane,
    frame: usize,
) -> Option<usize> {
    if let Some(s) = selected.filter(|&s| s < tracks.steps.len()) {
        return Some(s);
    }
    tracks.steps.iter().enumerate().rev().find_map(|(i, s)| {
        let [a, b] = match lane {
            Lane::Demo => s.demo?,
            Lane::Execution => s.execution?,
        };
        (a <= frame && frame <= b).then_some(i)
    })
}

/// What the panel shows for `step` (none: the end state).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Shown {
    /// The heading.
    pub title: String,
    /// The atoms true (before the step, or at the end).
    pub atoms: Vec<String>,
    /// Made true by the step.
    pub added: Vec<String>,
    /// Made false by the step.
    pub deleted: Vec<String>,
    /// The step's false preconditions (it could not apply).
    pub unsatisfied: Vec<String>,
    /// Why the robot could not execute the step (the execution stopped there).
    pub refused: Option<String>,
}

/// The panel's content for `step` of `tracks`' states.
pub fn shown_in(tracks: &Tracks, states: &PlanStates, step: Option<usize>) -> Shown {
    let names: Vec<String> = tracks.steps.iter().map(|s| s.step.clone()).collect();
    let refused = step.and_then(|i| tracks.steps.get(i)?.refused.clone());
    Shown { refused, ..shown(states, &names, step) }
}

/// The panel's content for `step` of `states` (the plan's step texts in `names`).
pub fn shown(states: &PlanStates, names: &[String], step: Option<usize>) -> Shown {
    match step.and_then(|i| Some((i, states.steps.get(i)?))) {
        Some((i, s)) => Shown {
            title: format!(
                "Before step {} {}",
                i + 1,
                names.get(i).map(String::as_str).unwrap_or_default()
            ),
            atoms: s.before.clone(),
            added: s.added.clone(),
            deleted: s.deleted.clone(),
            unsatisfied: s.unsatisfied.clone(),
            refused: None,
        },
        None if step.is_some() => Shown {
            title: format!(
                "Step {} was not simulated (an earlier step could not apply)",
                step.unwrap_or_default() + 1
            ),
            ..Shown::default()
        },
        None => {
            Shown { title: "After the plan".into(), atoms: states.end.clone(), ..Shown::default() }
        }
    }
}

/// The state at the cursor, under the timeline.
#[component]
pub fn StatePanel(
    /// The viewer's state.
    viewer: Viewer,
) -> impl IntoView {
    let content = move || {
        viewer.tracks.with(|tracks| {
            let tracks = tracks.as_ref()?;
            let states = tracks.states.as_ref()?;
            let step =
                step_at(tracks, viewer.selected.get(), viewer.lane.get(), viewer.frame.get());
            Some((shown_in(tracks, states, step), states.goals.clone()))
        })
    };
    let list = |class: &'static str, atoms: Vec<String>| {
        view! {
            <ul class=format!("atoms {class}")>
                {atoms.into_iter().map(|a| view! { <li><code>{a}</code></li> }).collect::<Vec<_>>()}
            </ul>
        }
    };
    view! {
        {move || content().map(|(s, goals)| view! {
            <section class="state-at" id="state-at" aria-labelledby="state-title">
                <h3 id="state-title">{format!("State: {}", s.title)}</h3>
                {(!s.unsatisfied.is_empty()).then(|| view! {
                    <p class="mismatch" id="state-unsatisfied">
                        {format!("Not applicable: false preconditions {}", s.unsatisfied.join(" "))}
                    </p>
                })}
                {s.refused.clone().map(|reason| view! {
                    <p class="mismatch" id="state-refused">
                        {format!("The robot cannot execute it: {reason}")}
                    </p>
                })}
                {(!s.added.is_empty() || !s.deleted.is_empty()).then(|| view! {
                    <div class="state-change">
                        {(!s.added.is_empty()).then(|| view! {
                            <span class="hint">"The step adds"</span>{list("added", s.added.clone())}
                        })}
                        {(!s.deleted.is_empty()).then(|| view! {
                            <span class="hint">"It deletes"</span>{list("deleted", s.deleted.clone())}
                        })}
                    </div>
                })}
                <details class="true-atoms">
                    <summary>{format!("{} true atoms", s.atoms.len())}</summary>
                    {list("true", s.atoms)}
                </details>
                <p class="goals" id="state-goals">
                    "Goals at the end: "
                    {goals.into_iter().map(|g| view! {
                        <span class=if g.holds { "goal holds" } else { "goal unmet" }>
                            {format!("{} {}", if g.holds { "✓" } else { "✗" }, g.literal)}
                        </span>
                    }).collect::<Vec<_>>()}
                </p>
            </section>
        })}
    }
}

#[cfg(test)]
mod tests {
    use protocol::{GoalLiteral, StepSpan, StepState};

    use super::*;

    fn tracks() -> Tracks {
        let span = |step: &str, demo, execution| StepSpan {
            step: step.into(),
            demo,
            execution,
            refused: None,
        };
        Tracks {
            camera: scene::Camera::look_at([2.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0], 0.8, 64, 48),
            demo: None,
            execution: None,
            steps: vec![
                span("(a)", Some([2, 5]), Some([0, 3])),
                span("(b)", Some([5, 9]), None),
                span("(c)", None, Some([3, 8])),
            ],
            notes: vec![],
            states: None,
        }
    }

    #[test]
    fn the_step_at_the_cursor_is_the_selected_one_or_the_one_whose_interval_holds_it() {
        let t = tracks();
        assert_eq!(step_at(&t, Some(2), Lane::Demo, 0), Some(2));
        assert_eq!(step_at(&t, Some(7), Lane::Demo, 3), Some(0), "a stale selection is ignored");
        assert_eq!(step_at(&t, None, Lane::Demo, 0), None);
        assert_eq!(step_at(&t, None, Lane::Demo, 3), Some(0));
        assert_eq!(step_at(&t, None, Lane::Demo, 5), Some(1), "touching intervals: the later");
        assert_eq!(step_at(&t, None, Lane::Execution, 6), Some(2));
        assert_eq!(step_at(&t, None, Lane::Execution, 9), None);
    }

    #[test]
    fn a_step_shows_its_state_and_change_and_no_step_the_end() {
        let states = PlanStates {
            steps: vec![StepState {
                before: vec!["(free)".into()],
                added: vec!["(holding a)".into()],
                deleted: vec!["(free)".into()],
                unsatisfied: vec![],
            }],
            end: vec!["(holding a)".into()],
            goals: vec![GoalLiteral { literal: "(holding a)".into(), holds: true }],
        };
        let names = ["(pick a)".to_owned(), "(drop a)".to_owned()];
        let s = shown(&states, &names, Some(0));
        assert_eq!(s.title, "Before step 1 (pick a)");
        assert_eq!(
            (s.atoms, s.added, s.deleted),
            (vec!["(free)".into()], vec!["(holding a)".into()], vec!["(free)".into()])
        );
        assert_eq!(shown(&states, &names, None).atoms, ["(holding a)"]);
        assert!(shown(&states, &names, Some(1)).title.contains("was not simulated"));
    }

    #[test]
    fn a_step_the_robot_refused_says_why() {
        let mut t = tracks();
        t.steps[1].refused = Some("the cap is not reachable".into());
        let states = PlanStates {
            steps: vec![StepState::default(), StepState::default()],
            ..PlanStates::default()
        };
        assert_eq!(
            shown_in(&t, &states, Some(1)).refused.as_deref(),
            Some("the cap is not reachable")
        );
        assert_eq!(shown_in(&t, &states, Some(0)).refused, None);
        assert_eq!(shown_in(&t, &states, None).refused, None);
    }
}
