//! The browser entry points in a browser: JSON in the `pddl-art --json` formats.

#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

const DOMAIN: &str = include_str!("../../planner/test_data/gripper/domain.pddl");
const PROBLEM: &str = include_str!("../../planner/test_data/gripper/p04.pddl");

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).expect("valid JSON")
}

#[wasm_bindgen_test]
fn plan_check_and_validate_return_json() {
    let v = json(&pddl_art_web::plan(DOMAIN, PROBLEM, true, 0.0));
    assert_eq!(v["status"], "plan");
    assert_eq!(v["length"], 11);
    let steps: Vec<&str> =
        v["plan"].as_array().expect("plan").iter().filter_map(|s| s.as_str()).collect();
    let plan = steps.join("\n");
    let v = json(&pddl_art_web::validate(DOMAIN, PROBLEM, &plan));
    assert_eq!(v["valid"], true);
    let v = json(&pddl_art_web::check(
        "(define (domain d) (:predicates (p)) (:action a :effect (q)))",
        None,
    ));
    assert_eq!(v["ok"], false);
    assert_eq!(v["diagnostics"][0]["code"], "undeclared_predicate");
    let text = pddl_art_web::check_text(
        "(define (domain d) (:predicates (p)) (:action a :effect (q)))",
        None,
    );
    assert!(text.starts_with("domain.pddl:1:"), "{text}");
}
