//! The planner and validator in a browser (wasm-bindgen-test, headless Chromium).

#![cfg(target_arch = "wasm32")]

use planner::search::{Budget, Mode, Outcome, Unlimited, search};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

const BLOCKS: &str = include_str!("../test_data/blocks/domain.pddl");
const BLOCKS_8: &str = include_str!("../test_data/blocks/p08.pddl");
const BLOCKS_4: &str = include_str!("../test_data/blocks/p04.pddl");
const BLOCKS_4_PLAN: &str = include_str!("../test_data/blocks/p04.plan");

fn task(d: &str, p: &str) -> (pddl::Analysis, planner::Task) {
    let a = pddl::analyze(pddl::Input { domain: d, problem: Some(p), plan: None });
    assert!(!a.has_errors());
    let t = planner::ground(&a.domain, a.problem.as_ref().expect("problem")).expect("grounds");
    (a, t)
}

#[wasm_bindgen_test]
fn solves_a_benchmark_problem_satisficing_and_optimal() {
    let (a, t) = task(BLOCKS, BLOCKS_8);
    for mode in [Mode::Satisficing, Mode::Optimal] {
        let r = search(&t, mode, Budget::default(), &mut Unlimited);
        let Outcome::Plan { ops, cost } = r.outcome else { panic!("{:?}", r.outcome) };
        assert_eq!(ops.len() as u64, cost);
        if mode == Mode::Optimal {
            assert_eq!(cost, 16);
        }
        let text: String = ops.iter().map(|&o| t.op_name(o) + "\n").collect();
        let plan = pddl::parse_plan(&text).value;
        let texts = pddl::Texts { domain: BLOCKS, problem: BLOCKS_8, plan: &text };
        assert!(
            planner::validate::validate(
                &a.domain,
                a.problem.as_ref().expect("problem"),
                &plan,
                texts
            )
            .valid
        );
    }
}

#[wasm_bindgen_test]
fn validates_a_plan_and_names_the_failing_step() {
    let (a, _) = task(BLOCKS, BLOCKS_4);
    let p = a.problem.as_ref().expect("problem");
    let plan = pddl::parse_plan(BLOCKS_4_PLAN).value;
    let texts = pddl::Texts { domain: BLOCKS, problem: BLOCKS_4, plan: BLOCKS_4_PLAN };
    let v = planner::validate::validate(&a.domain, p, &plan, texts);
    assert!(v.valid, "{:?}", v.failure);
    assert_eq!(v.cost, 6.0);
    let bad = "(unstack c a)\n(stack a b)\n";
    let v = planner::validate::validate(
        &a.domain,
        p,
        &pddl::parse_plan(bad).value,
        pddl::Texts { plan: bad, ..texts },
    );
    match v.failure {
        Some(planner::validate::Failure::Precondition { step, unsatisfied, .. }) => {
            assert_eq!(step, 2);
            assert_eq!(unsatisfied, vec!["(holding a)".to_string()]);
        }
        other => panic!("{other:?}"),
    }
}
