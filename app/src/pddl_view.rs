//! The PDDL view: a version picker; the shown version's domain and problem, highlighted,
//! with the lines it added marked, the lines it removed listed and its diagnostics under
//! their lines; its plan's diff to the previous version's plan.

use std::collections::BTreeSet;

use leptos::prelude::*;

use crate::highlight;
use crate::model::{RunResult, stage_label};
use crate::versions::{PddlVersion, Placed, PlanLine, plan_diff};

/// The version the picker shows: `shown`, or the latest.
fn pick(versions: &[PddlVersion], shown: Option<u64>) -> Option<usize> {
    match shown {
        Some(n) => versions.iter().position(|v| v.number == n).or(versions.len().checked_sub(1)),
        None => versions.len().checked_sub(1),
    }
}

fn version_label(v: &PddlVersion) -> String {
    match &v.corrects {
        Some(check) => {
            format!("version {}: corrects the {}", v.number, stage_label(check).to_lowercase())
        }
        None => format!("version {}: first draft", v.number),
    }
}

/// One file, a line a row: highlighted pieces, added lines marked, diagnostics under their
/// line. Its text content is the file's text with the diagnostics' lines in between.
fn file_view(
    id: &'static str,
    title: String,
    text: String,
    added: BTreeSet<u32>,
    diagnostics: Vec<Placed>,
    removed: Vec<(u32, String)>,
) -> impl IntoView {
    let title_id = format!("{id}-title");
    let lines: Vec<_> = text
        .lines()
        .enumerate()
        .map(|(i, line)| {
            let number = i as u32 + 1;
            let class = if added.contains(&number) { "line added" } else { "line" };
            let pieces = highlight::line(line)
                .into_iter()
                .map(|(class, piece)| match class.css() {
                    Some(css) => view! { <span class=css>{piece.to_owned()}</span> }.into_any(),
                    None => piece.to_owned().into_any(),
                })
                .collect::<Vec<_>>();
            let notes = diagnostics
                .iter()
                .filter(|d| d.line == number)
                .map(|d| {
                    view! {
                        <span class=format!("diag {}", d.severity) data-line=number>
                            {format!("{number}:{}: {}: {}\n", d.col, d.severity, d.message)}
                        </span>
                    }
                })
                .collect::<Vec<_>>();
            view! {
                <span class=class data-line=number>{pieces}"\n"</span>
                {notes}
            }
        })
        .collect();
    let beyond: Vec<_> = diagnostics
        .iter()
        .filter(|d| d.line == 0 || d.line as usize > text.lines().count())
        .map(|d| view! { <li class=format!("diag {}", d.severity)>{format!("{}: {}", d.severity, d.message)}</li> })
        .collect();
    view! {
        <h3 id=title_id.clone()>{title}</h3>
        <pre id=id class="pddl" aria-labelledby=title_id tabindex="0">{lines}</pre>
        {(!beyond.is_empty()).then(|| view! { <ul class="diagnostics">{beyond}</ul> })}
        {(!removed.is_empty()).then(|| view! {
            <details class="removed">
                <summary>{format!("{} line{} removed from the previous version", removed.len(), if removed.len() == 1 { "" } else { "s" })}</summary>
                <pre>{removed.iter().map(|(n, t)| format!("-{n}: {t}\n")).collect::<String>()}</pre>
            </details>
        })}
    }
}

fn plan_diff_view(versions: &[PddlVersion], at: usize) -> Option<impl IntoView + use<>> {
    let plan = versions[at].plan.as_ref()?;
    let (before, old) =
        versions[..at].iter().rev().find_map(|v| Some((v.number, v.plan.as_ref()?)))?;
    let lines = plan_diff(old, plan);
    if lines.iter().all(|l| matches!(l, PlanLine::Same(_))) {
        return Some(view! { <p class="hint" id="plan-diff">{format!("Same plan as version {before}.")}</p> }.into_any());
    }
    let rows = lines
        .into_iter()
        .map(|l| match l {
            PlanLine::Same(s) => view! { <li class="same">{format!("  {s}")}</li> },
            PlanLine::Added(s) => view! { <li class="added">{format!("+ {s}")}</li> },
            PlanLine::Removed(s) => view! { <li class="removed">{format!("- {s}")}</li> },
        })
        .collect::<Vec<_>>();
    Some(
        view! {
            <h4>{format!("Plan change from version {before}")}</h4>
            <ol class="plan-diff" id="plan-diff">{rows}</ol>
        }
        .into_any(),
    )
}

/// The version picker and the shown version (or, for a record without versions, the final
/// files).
pub fn versions_view(
    versions: RwSignal<Vec<PddlVersion>>,
    shown: RwSignal<Option<u64>>,
    result: RunResult,
) -> impl IntoView {
    let picker = move || {
        versions.with(|all| {
            (all.len() > 1).then(|| {
                let at = pick(all, shown.get());
                let options = all
                    .iter()
                    .enumerate()
                    .map(|(i, v)| {
                        view! { <option value=v.number.to_string() selected=Some(i) == at>{version_label(v)}</option> }
                    })
                    .collect::<Vec<_>>();
                view! {
                    <label for="version">"PDDL version"</label>
                    <select
                        id="version"
                        on:change=move |ev| shown.set(event_target_value(&ev).parse().ok())
                    >
                        {options}
                    </select>
                }
            })
        })
    };
    let body = move || {
        versions.with(|all| {
            let Some(at) = pick(all, shown.get()) else {
                return view! {
                    {file_view("domain", "domain.pddl".into(), result.domain.clone(), BTreeSet::new(), vec![], vec![])}
                    {file_view("problem-pddl", "problem.pddl".into(), result.problem.clone(), BTreeSet::new(), vec![], vec![])}
                }
                .into_any();
            };
            let v = &all[at];
            let or_final = |text: &str, last: &str| {
                if text.is_empty() && at + 1 == all.len() { last.to_owned() } else { text.to_owned() }
            };
            let status = match (&v.plan, &v.no_plan) {
                (Some(plan), _) => format!("The planner found a plan of {} steps on version {}.", plan.len(), v.number),
                (None, Some(why)) => format!("No plan on version {}: {why}", v.number),
                (None, None) => format!("The planner did not run on version {}.", v.number),
            };
            view! {
                <p class="hint" id="version-status">{status}</p>
                {plan_diff_view(all, at)}
                {file_view(
                    "domain",
                    format!("domain.pddl (version {})", v.number),
                    or_final(&v.domain, &result.domain),
                    v.added.0.clone(),
                    v.diagnostics.0.clone(),
                    v.removed.0.clone(),
                )}
                {file_view(
                    "problem-pddl",
                    format!("problem.pddl (version {})", v.number),
                    or_final(&v.problem, &result.problem),
                    v.added.1.clone(),
                    v.diagnostics.1.clone(),
                    v.removed.1.clone(),
                )}
            }
            .into_any()
        })
    };
    view! {
        <div class="pddl-view">
            {picker}
            {body}
        </div>
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn version(number: u64) -> PddlVersion {
        PddlVersion { number, ..PddlVersion::default() }
    }

    #[test]
    fn the_picker_shows_the_asked_version_or_the_latest() {
        let all = [version(0), version(1), version(2)];
        assert_eq!(pick(&all, None), Some(2));
        assert_eq!(pick(&all, Some(1)), Some(1));
        assert_eq!(pick(&all, Some(9)), Some(2));
        assert_eq!(pick(&[], None), None);
        let mut corrected = version(1);
        corrected.corrects = Some("initial_state".into());
        assert_eq!(version_label(&corrected), "version 1: corrects the initial state");
        assert_eq!(version_label(&version(0)), "version 0: first draft");
    }
}
