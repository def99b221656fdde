//! Golden tests: every `test_data/err/NNNN_name.pddl` (domain, optionally problem, optionally
//! a sibling `.plan`) must produce at least one error, and every `test_data/ok/*.pddl` none;
//! the rendered diagnostics of each must equal the sibling `.txt`. Run with
//! `UPDATE_EXPECT=1` to rewrite the expectations after a deliberate change.

#![cfg(not(target_arch = "wasm32"))] // Native tests (files, proptest); see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use pddl::{Input, SourceFile, Sources};

fn cases(dir: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("test_data").join(dir);
    let mut out: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap_or_else(|e| panic!("{}: {e}", root.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "pddl"))
        .collect();
    out.sort();
    out
}

/// Renders every diagnostic of a case, and returns the rendering and the codes seen.
fn run_case(path: &Path) -> (String, Vec<pddl::Diagnostic>) {
    let text = std::fs::read_to_string(path).unwrap();
    let plan_path = path.with_extension("plan");
    let plan = std::fs::read_to_string(&plan_path).ok();
    let analysis = pddl::analyze(Input { domain: &text, problem: None, plan: plan.as_deref() });
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let plan_name = plan_path.file_name().unwrap().to_string_lossy().to_string();
    let sources = Sources {
        domain: Some(SourceFile { name: &name, text: &text }),
        problem: None,
        plan: plan.as_deref().map(|t| SourceFile { name: &plan_name, text: t }),
    };
    let mut rendered = pddl::render_all(&analysis.diagnostics, &sources);
    if rendered.is_empty() {
        rendered.push_str("(no diagnostics)\n");
    }
    (rendered, analysis.diagnostics)
}

fn check_expectation(path: &Path, rendered: &str) -> Option<String> {
    let expect_path = path.with_extension("txt");
    if std::env::var_os("UPDATE_EXPECT").is_some() {
        std::fs::write(&expect_path, rendered).unwrap();
        return None;
    }
    let expected = std::fs::read_to_string(&expect_path).unwrap_or_default();
    (expected != rendered).then(|| {
        format!(
            "{}: rendered diagnostics differ from {} (UPDATE_EXPECT=1 rewrites)\n--- expected\n{expected}\n--- got\n{rendered}",
            path.display(),
            expect_path.display()
        )
    })
}

#[test]
fn err_cases_fail_as_expected() {
    let mut failures = Vec::new();
    let mut codes = BTreeSet::new();
    let cases = cases("err");
    assert!(cases.len() >= 30, "too few error cases");
    for path in cases {
        let (rendered, diags) = run_case(&path);
        if !diags.iter().any(pddl::Diagnostic::is_error) {
            failures.push(format!("{}: expected at least one error, got none", path.display()));
        }
        codes.extend(diags.iter().map(|d| d.kind.code()));
        failures.extend(check_expectation(&path, &rendered));
    }
    // Every syntax, semantic and plan error the checker knows has a golden case.
    for code in [
        "empty_input",
        "unexpected_token",
        "unclosed_paren",
        "extra_close_paren",
        "expected_name",
        "expected_variable",
        "invalid_number",
        "invalid_character",
        "too_deep",
        "unknown_section",
        "unknown_keyword",
        "duplicate_section",
        "unknown_requirement",
        "trailing_text",
        "unsupported_construct",
        "undeclared_predicate",
        "undeclared_type",
        "undeclared_object",
        "undeclared_constant",
        "undeclared_variable",
        "undeclared_function",
        "arity_mismatch",
        "type_mismatch",
        "duplicate_declaration",
        "cyclic_type",
        "domain_name_mismatch",
        "non_ground_init",
        "unknown_action",
        "plan_arity",
        "plan_type_mismatch",
    ] {
        if !codes.contains(code) {
            failures.push(format!("no golden case produces `{code}`"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn ok_cases_have_no_errors() {
    let mut failures = Vec::new();
    let mut codes = BTreeSet::new();
    for path in cases("ok") {
        let (rendered, diags) = run_case(&path);
        if let Some(e) = diags.iter().find(|d| d.is_error()) {
            failures.push(format!("{}: unexpected error: {}", path.display(), e.message));
        }
        codes.extend(diags.iter().map(|d| d.kind.code()));
        failures.extend(check_expectation(&path, &rendered));
    }
    for code in ["undeclared_requirement", "suspicious"] {
        if !codes.contains(code) {
            failures.push(format!("no ok case produces the warning `{code}`"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn diagnostics_serialise_with_code_range_and_position() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("test_data/err/0017_undeclared_predicate.pddl");
    let (_, diags) = run_case(&path);
    let json = serde_json::to_value(&diags[0]).unwrap();
    assert_eq!(json["code"], "undeclared_predicate");
    assert_eq!(json["severity"], "error");
    assert_eq!(json["location"]["file"], "domain");
    assert_eq!(json["location"]["start"]["line"], 12);
    assert_eq!(json["location"]["start"]["col"], 50);
    let span = &json["location"]["span"];
    assert_eq!(
        span["end"].as_u64().unwrap() - span["start"].as_u64().unwrap(),
        "hand-empty".len() as u64
    );
    assert!(json["hints"][0].as_str().unwrap().contains("did you mean `handempty`?"));
    let back: pddl::Diagnostic = serde_json::from_value(json).unwrap();
    assert_eq!(back, diags[0]);
}
