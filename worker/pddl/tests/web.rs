//! The parser and checker in a browser (wasm-bindgen-test, headless Chromium).

#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

const DOMAIN: &str = include_str!("../test_data/err/0017_undeclared_predicate.pddl");

#[wasm_bindgen_test]
fn a_domain_with_an_error_has_its_line_and_column() {
    let a = pddl::analyze(pddl::Input { domain: DOMAIN, problem: None, plan: None });
    let errors: Vec<_> = a.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert_eq!(errors.len(), 1);
    let d = errors[0];
    assert_eq!(d.kind, pddl::DiagnosticKind::UndeclaredPredicate);
    assert_eq!((d.location.start.line, d.location.start.col), (12, 50));
    assert_eq!(&DOMAIN[d.location.span.range()], "hand-empty");
    let text = pddl::render(
        d,
        &pddl::Sources {
            domain: Some(pddl::SourceFile { name: "domain.pddl", text: DOMAIN }),
            ..Default::default()
        },
    );
    assert!(
        text.starts_with("domain.pddl:12:50: error: undeclared predicate `hand-empty`"),
        "{text}"
    );
}

#[wasm_bindgen_test]
fn the_printer_round_trips_in_the_browser() {
    let ok = include_str!("../test_data/ok/0004_adl_features.pddl");
    let d = pddl::parse_domain(ok).value;
    let printed = pddl::print_domain(&d);
    assert_eq!(pddl::parse_domain(&printed).value, d);
}
