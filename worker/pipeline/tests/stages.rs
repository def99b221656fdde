//! Every stage of Algorithm 1 runs, and none is skipped in silence: on the six tasks and the
//! five extra ones, with the built-in provider and with the simulated-mistakes mode, the run
//! record holds a finished event for every stage and no check that did not run, and stage 7
//! (cross-validation) evaluates predicates of every executed step that has a matched demo
//! segment, up to the step whose mismatch it corrects (Algorithm 1's `break`).

#![cfg(not(target_arch = "wasm32"))] // Native tests; the pipeline's wasm tests are in web.rs.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use demo::Annotations;
use pipeline::checks::cross_validation::MAX_MATCH_COST;
use pipeline::run::at_once;
use pipeline::{BuiltinProvider, Config, Input, Method, MistakesProvider, Provider, Question};
use pipeline::{Event, Stage};

/// Seeds of the simulated-mistakes mode tried on every task.
const MISTAKE_SEEDS: std::ops::Range<u64> = 0..3;

/// What one run's record says about its stages; `Err` names what is wrong.
fn cross_validated_steps(record: &pipeline::RunRecord) -> Result<usize, String> {
    for stage in Method::PddlArt.stages() {
        let finished = record.events.iter().any(
            |e| matches!(e, Event::StageFinished { stage: s, not_run: false, .. } if s == stage),
        );
        if !finished {
            return Err(format!("{stage:?} has no finished event that ran"));
        }
    }
    if !record.result.not_run.iter().all(|n| n.step.is_some()) {
        return Err(format!("checks did not run: {:?}", record.result.not_run));
    }
    // Stage 7: every matched step up to the corrected one has a verdict from a question with
    // at least one predicate.
    let mut matched = Vec::new();
    let mut verdicts = Vec::new();
    let mut corrected_at = None;
    for e in &record.events {
        match e {
            Event::Segment { step, segment } if segment.cost_per_sample <= MAX_MATCH_COST => {
                matched.push(*step)
            }
            Event::Asked {
                question: Question::EvaluatePredicates { step, preconditions, effects, .. },
                ..
            } if preconditions.is_empty() && effects.is_empty() => {
                return Err(format!("step {step}: a predicate question with no predicates"));
            }
            Event::Verdict {
                stage: Stage::CrossValidation, step: Some(step), mismatches, ..
            } => {
                verdicts.push(*step);
                if !mismatches.is_empty() && corrected_at.is_none() {
                    corrected_at = Some(*step);
                }
            }
            _ => {}
        }
    }
    if matched.is_empty() {
        return Err("no executed step matched a demo segment".into());
    }
    let missing: Vec<usize> = matched
        .into_iter()
        .filter(|s| corrected_at.is_none_or(|c| *s <= c) && !verdicts.contains(s))
        .collect();
    if !missing.is_empty() {
        return Err(format!("matched steps {missing:?} were not cross-validated"));
    }
    Ok(verdicts.len())
}

/// Runs every provider on every task; the lines of the report and the failures.
fn check_all(tasks: &[grading::Task]) -> (Vec<String>, Vec<String>) {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for task in tasks {
        let demo::DemoFile { demo, annotations } =
            record::record_without_images(task, 0, &record::Style::human(), 5.0).unwrap();
        let input = Input::new(&demo, Some(&task.scenario));
        let mut full_mistake_runs = 0;
        for (name, provider) in &providers(&annotations) {
            let record = at_once(&input, provider.as_ref(), &Config::default()).unwrap();
            let id = task.id();
            // A simulated mistake the feedback does not localise is not repaired, and the
            // run may stop at the check that found it: that is what the mode measures.
            if name.starts_with("builtin-mistakes")
                && let Some(why) = &record.result.stopped
            {
                report.push(format!("{id} ({name}): stopped, the mistake not repaired: {why}"));
                continue;
            }
            match cross_validated_steps(&record) {
                Ok(n) => {
                    full_mistake_runs += usize::from(name.starts_with("builtin-mistakes"));
                    report.push(format!("{id} ({name}): {n} steps cross-validated"));
                }
                Err(e) => failures.push(format!("{id} ({name}): {e}")),
            }
        }
        if full_mistake_runs == 0 {
            failures
                .push(format!("{}: no simulated-mistakes run went through every stage", task.id()));
        }
    }
    (report, failures)
}

/// The providers run on a demo with `annotations`: the oracle, and the simulated mistakes
/// over one recognising built-in provider (it recognises the demo's steps once).
fn providers(annotations: &Annotations) -> Vec<(String, Box<dyn Provider>)> {
    let mut out: Vec<(String, Box<dyn Provider>)> =
        vec![("oracle".into(), Box::new(BuiltinProvider::oracle(annotations.clone())))];
    let builtin = std::sync::Arc::new(BuiltinProvider::recognizing());
    for seed in MISTAKE_SEEDS {
        let provider = MistakesProvider::new(seed, builtin.clone());
        out.push((format!("builtin-mistakes seed {seed}"), Box::new(provider)));
    }
    out
}

#[test]
fn every_stage_runs_on_the_six_tasks() {
    let (report, failures) = check_all(&grading::builtin_tasks().unwrap());
    eprintln!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_stage_runs_on_the_extra_tasks() {
    let (report, failures) = check_all(&common::new_tasks());
    eprintln!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_run_without_a_scene_says_which_checks_did_not_run() {
    let task = grading::builtin_task("check-oil").unwrap();
    let demo::DemoFile { demo, annotations } =
        record::record_without_images(&task, 0, &record::Style::human(), 5.0).unwrap();
    let input = Input::new(&demo, None);
    let record =
        at_once(&input, &BuiltinProvider::oracle(annotations), &Config::default()).unwrap();
    let not_run: Vec<Stage> = record.result.not_run.iter().map(|n| n.stage).collect();
    assert_eq!(not_run, [Stage::Execution, Stage::CrossValidation], "{:?}", record.result);
    for stage in not_run {
        let ended = record.events.iter().any(|e| {
            matches!(e, Event::StageFinished { stage: s, passed: false, not_run: true, note }
                if *s == stage && !note.is_empty())
        });
        assert!(ended, "{stage:?}");
    }
}
