//! Golden tests for the validator: each `test_data/validate/NNNN_name.pddl` (domain and
//! problem) with its `.plan` renders the diagnostics in `.txt` (`UPDATE_EXPECT=1` rewrites);
//! names ending in `_valid` must validate, all others must not.

#![cfg(not(target_arch = "wasm32"))] // Native tests (files, proptest); see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use std::path::Path;

use pddl::{Input, SourceFile, Sources, Texts};

#[test]
fn validator_goldens() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("test_data/validate");
    let mut cases: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "pddl"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 8);
    let mut failures = Vec::new();
    let mut codes = std::collections::BTreeSet::new();
    for path in cases {
        let text = std::fs::read_to_string(&path).unwrap();
        let plan = std::fs::read_to_string(path.with_extension("plan")).unwrap();
        let a = pddl::analyze(Input { domain: &text, problem: None, plan: None });
        assert!(!a.has_errors(), "{}: {:?}", path.display(), a.diagnostics);
        let parsed = pddl::parse_plan(&plan);
        let v = planner::validate::validate(
            &a.domain,
            a.problem.as_ref().unwrap(),
            &parsed.value,
            Texts { domain: &text, problem: &text, plan: &plan },
        );
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        if v.valid != stem.ends_with("_valid") {
            failures.push(format!("{stem}: valid = {}, failure = {:?}", v.valid, v.failure));
        }
        let name = format!("{stem}.pddl");
        let plan_name = format!("{stem}.plan");
        let sources = Sources {
            domain: Some(SourceFile { name: &name, text: &text }),
            problem: Some(SourceFile { name: &name, text: &text }),
            plan: Some(SourceFile { name: &plan_name, text: &plan }),
        };
        codes.extend(v.diagnostics.iter().map(|d| d.kind.code()));
        let mut rendered = pddl::render_all(&v.diagnostics, &sources);
        rendered.push_str(&format!(
            "valid: {}, steps applied: {}, cost: {}\n",
            v.valid, v.steps_applied, v.cost
        ));
        let expect_path = path.with_extension("txt");
        if std::env::var_os("UPDATE_EXPECT").is_some() {
            std::fs::write(&expect_path, &rendered).unwrap();
        } else if std::fs::read_to_string(&expect_path).unwrap_or_default() != rendered {
            failures.push(format!(
                "{stem}: output differs from {}:\n{rendered}",
                expect_path.display()
            ));
        }
    }
    for code in ["precondition_false", "goal_unmet", "invalid_effect", "unknown_action"] {
        if !codes.contains(code) {
            failures.push(format!("no validator case produces `{code}`"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
