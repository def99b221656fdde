//! The built-in offline provider end to end on all six tasks: PDDL-ART with it finds a plan
//! that, executed in the simulator, meets the task's success criteria (the paper's C), and
//! the run record stays small (frames referenced, not copied).

#![cfg(not(target_arch = "wasm32"))] // Native tests; see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use pipeline::evaluate::judge;
use pipeline::event::{Event, Stage};
use pipeline::run::at_once;
use pipeline::{BuiltinProvider, Config, Input, NoFrames};

fn block_on<F: Future>(future: F) -> F::Output {
    pipeline::ready::now(future).expect("the provider answers at once")
}

#[test]
fn the_builtin_provider_does_every_task() {
    let mut report = Vec::new();
    for task in sim::builtin_tasks().unwrap() {
        let demo =
            demo::record::record_without_images(&task, 0, &demo::Style::human(), 5.0).unwrap();
        let input = Input::new(&demo, Some(&task));
        let record = at_once(&input, &BuiltinProvider::new(), &Config::default()).unwrap();
        let id = &task.spec.id;
        assert!(record.result.stopped.is_none(), "{id}: {:?}", record.result.stopped);
        let outcome = judge(&task, &record.result.plan, true, false);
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
            task.spec.plan_length,
            json.len() / 1000
        ));
    }
    eprintln!("{}", report.join("\n"));
}

#[test]
fn the_mistakes_mode_makes_direct_plans_wrong_and_says_so() {
    use pipeline::evaluate::{EvalMethod, trial};
    let task = sim::builtin_task("oil-cap").unwrap();
    let demo = demo::record::record_without_images(&task, 0, &demo::Style::human(), 5.0).unwrap();
    let input = Input::new(&demo, Some(&task));
    let right = block_on(trial(EvalMethod::VlmPlan, &input, &BuiltinProvider::new(), &NoFrames, 1))
        .unwrap();
    assert!(right.outcome.aligned);
    let mut failed = 0;
    for seed in 0..8 {
        let provider = pipeline::MistakesProvider::new(seed);
        let t = block_on(trial(EvalMethod::VlmPlan, &input, &provider, &NoFrames, 1)).unwrap();
        assert_ne!(t.outcome.plan, right.outcome.plan, "seed {seed}");
        let Some(Event::Asked { reply: Ok(reply), .. }) = t.events.first() else { panic!() };
        assert!(reply.text.starts_with("Simulated mistake (seed"), "{}", reply.text);
        failed += usize::from(!t.outcome.aligned);
    }
    // Every mistake in this six-step plan breaks it (none is harmless here).
    assert_eq!(failed, 8);
}
