//! The inducer in a browser (wasm-bindgen-test, headless Chromium): a recorded check-oil
//! demonstration is induced into PDDL that checks clean, plans, and executes successfully;
//! a demo without annotations gets the clear error.

#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use planner::search::{Budget, Mode, Outcome, Unlimited, search};
use record::draft;
use record::{Style, record};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn check_oil_is_induced_planned_and_executed() {
    let task = grading::builtin_task("check-oil").unwrap();
    let rec = record(&task, 0, &Style::human()).unwrap();
    let d = draft(&task, &rec, 1.0);
    let png = render::Image::filled(512, 384, [40, 40, 40, 255]).to_png().unwrap();
    let frames = vec![png; d.frame_samples.len()];
    let demo::DemoFile { demo, annotations } = d.finish(frames).unwrap();
    let induced = induce::induce(&demo, &annotations, induce::scene_of(&demo).as_ref()).unwrap();
    let a = pddl::analyze(pddl::Input {
        domain: &induced.domain,
        problem: Some(&induced.problem),
        plan: None,
    });
    assert!(!a.has_errors(), "{:?}", a.diagnostics);
    let t = planner::ground(&a.domain, a.problem.as_ref().unwrap()).unwrap();
    let Outcome::Plan { ops, .. } =
        search(&t, Mode::Satisficing, Budget::default(), &mut Unlimited).outcome
    else {
        panic!("no plan");
    };
    let steps: Vec<sim::Step> =
        ops.iter().map(|&o| sim::Step::parse_lowercase(&t.op_name(o)).unwrap()).collect();
    assert_eq!(steps.len(), task.grading.spec.plan_length);
    let g = task.run(&steps).unwrap();
    assert!(g.execution.failure.is_none() && g.success.success, "{:?}", g.success);

    let bare = demo::Annotations::default();
    assert_eq!(induce::induce(&demo, &bare, None).unwrap_err(), induce::InduceError::NoAnnotations);
}
