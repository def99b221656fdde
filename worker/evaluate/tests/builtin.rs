//! The built-in offline provider end to end on all six tasks: PDDL-ART with it finds a plan
//! that, executed in the simulator, meets the task's success criteria (the paper's C), and
//! the run record stays small (frames referenced, not copied); the mistakes mode breaks
//! direct plans and says so; NL2PLAN is declined by the built-in provider and not scored.

#![cfg(not(target_arch = "wasm32"))] // Native tests; see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use evaluate::{EvalMethod, judge, trial};
use pipeline::run::at_once;
use pipeline::{BuiltinProvider, Config, Input, NoFrames};
use pipeline::{Event, Stage};

fn block_on<F: Future>(future: F) -> F::Output {
    pipeline::run::ready::now(future).expect("the provider answers at once")
}

#[test]
fn the_builtin_provider_does_every_task() {
    let mut report = Vec::new();
    for task in grading::builtin_tasks().unwrap() {
        let demo::DemoFile { demo, annotations } =
            record::record_without_images(&task, 0, &record::Style::human(), 5.0).unwrap();
        let input = Input::new(&demo, Some(&task.scenario));
        let provider = BuiltinProvider::oracle(annotations);
        let record = at_once(&input, &provider, &Config::default()).unwrap();
        let id = task.id();
        assert!(record.result.stopped.is_none(), "{id}: {:?}", record.result.stopped);
        let outcome = judge(&task, &record.result.plan, false);
        assert!(
            outcome.aligned,
            "{id}: plan {:?} fails: {:?} {:?}",
            outcome.plan, outcome.failure, outcome.unmet
        );
        for stage in [
            Stage::Syntax,
            Stage::Feasibility,
            Stage::InitialState,
            Stage::PlanSemantics,
            Stage::Execution,
        ] {
            let passed = record.events.iter().any(
                |e| matches!(e, Event::StageFinished { stage: s, passed: true, .. } if *s == stage),
            );
            assert!(passed, "{id}: {stage:?} did not pass");
        }
        let json = record.to_json();
        assert!(json.len() < 3_000_000, "{id}: the record is {} bytes", json.len());
        report.push(format!(
            "{id}: {} steps (expert {}), record {} kB",
            record.result.plan.len(),
            task.grading.spec.plan_length,
            json.len() / 1000
        ));
    }
    eprintln!("{}", report.join("\n"));
}

#[test]
fn the_mistakes_mode_makes_direct_plans_wrong_and_says_so() {
    let task = grading::builtin_task("oil-cap").unwrap();
    let demo::DemoFile { demo, annotations } =
        record::record_without_images(&task, 0, &record::Style::human(), 5.0).unwrap();
    let input = Input::new(&demo, Some(&task.scenario));
    let builtin = BuiltinProvider::oracle(annotations.clone());
    let right = block_on(trial(EvalMethod::VlmPlan, &task, &input, &builtin, &NoFrames, 1));
    assert!(right.outcome.aligned);
    let mut failed = 0;
    let recognizing = std::sync::Arc::new(BuiltinProvider::recognizing());
    for seed in 0..8 {
        let provider = pipeline::MistakesProvider::new(seed, recognizing.clone());
        let t = block_on(trial(EvalMethod::VlmPlan, &task, &input, &provider, &NoFrames, 1));
        assert_ne!(t.outcome.plan, right.outcome.plan, "seed {seed}");
        let Some(Event::Asked { reply: Ok(reply), .. }) = t.events.first() else { panic!() };
        assert!(reply.text.starts_with("Simulated mistake (seed"), "{}", reply.text);
        failed += usize::from(!t.outcome.aligned);
    }
    // Every mistake in this six-step plan breaks it (none is harmless here).
    assert_eq!(failed, 8);
}

#[test]
fn the_builtin_provider_declines_nl2plan_and_the_trial_is_not_scored() {
    let task = grading::builtin_task("check-oil").unwrap();
    let demo::DemoFile { demo, annotations } =
        record::record_without_images(&task, 0, &record::Style::human(), 5.0).unwrap();
    let input = Input::new(&demo, Some(&task.scenario));
    let provider = BuiltinProvider::oracle(annotations);
    let t = block_on(trial(
        EvalMethod::Pddl(pipeline::Method::Nl2Plan),
        &task,
        &input,
        &provider,
        &NoFrames,
        1,
    ));
    let why = t.outcome.unanswered.as_deref().unwrap();
    assert!(why.contains("text-only"), "{why}");
    let mut score = evaluate::Score::default();
    score.add(&t.outcome);
    assert_eq!((score.trials, score.unanswered), (0, 1));
    assert_eq!(score.cells(), ["n/a", "n/a", "n/a"]);
    // A method it does answer is scored.
    let t = block_on(trial(
        EvalMethod::Pddl(pipeline::Method::PddlArt),
        &task,
        &input,
        &provider,
        &NoFrames,
        1,
    ));
    assert_eq!(t.outcome.unanswered, None);
    assert!(t.outcome.aligned);
}
