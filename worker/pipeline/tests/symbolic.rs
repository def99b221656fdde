//! A plan step resolves to the ground operator that runs it, not to an arbitrary one of the
//! same name: on a domain whose precondition has an `exists` with several witnesses and on
//! one with an `or`, the plan's symbolic trajectory lists, for every step, preconditions
//! that hold where the step runs; the planner's operators and the text plan resolved by name
//! give the same trajectory; and the lifted validator accepts the plan.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use pipeline::PddlPair;
use pipeline::checks::feasibility;
use pipeline::checks::symbolic::Symbolic;

fn fixture(name: &str) -> PddlPair {
    let (domain, problem) = match name {
        "exists" => (
            include_str!("fixtures/lookup/exists-domain.pddl"),
            include_str!("fixtures/lookup/exists-problem.pddl"),
        ),
        _ => (
            include_str!("fixtures/lookup/or-domain.pddl"),
            include_str!("fixtures/lookup/or-problem.pddl"),
        ),
    };
    PddlPair { domain: domain.into(), problem: problem.into() }
}

/// Checks the lookup on fixture `name`, whose step `variant_step` (from 1) has several
/// operators of its name; returns that step's preconditions.
fn check(name: &str, variant_step: usize) -> Vec<String> {
    let files = fixture(name);
    let planned = feasibility::check(&files, &mut || false).unwrap();
    assert!(planned.report.ok, "{name}: {}", planned.report.feedback);
    let task = &planned.task;
    let plan = &planned.report.plan;

    // The step really is ambiguous by name, and an operator at an end of its name (what a
    // map from names keeps) does not run it.
    let step_name = planner::resolve::step_key(&plan[variant_step - 1]);
    let same_name: Vec<u32> = (0..task.ops.len() as u32)
        .filter(|&k| planner::resolve::step_key(&task.op_name(k)) == step_name)
        .collect();
    assert!(same_name.len() >= 2, "{name}: {step_name} has {} operators", same_name.len());
    let ran = planned.ops[variant_step - 1];
    assert_ne!(same_name.last(), Some(&ran), "{name}");

    // The planner's operators and the text resolved by name agree.
    let sym = Symbolic::new(task, &planned.ops).unwrap();
    let by_text = planner::resolve_plan(task, plan).unwrap();
    assert_eq!(sym, Symbolic::new(task, &by_text).unwrap(), "{name}");

    // Every listed precondition holds where its step runs.
    for (k, step) in sym.steps.iter().enumerate() {
        for pre in &step.preconditions {
            let literal = pddl::Literal::parse(pre).unwrap();
            let (value, _) = sym.value_at(&literal.atom.to_string(), k).unwrap();
            assert_eq!(
                value,
                literal.positive,
                "{name}: step {} `{}` needs {pre}",
                k + 1,
                step.step
            );
        }
    }

    // The lifted validator (which evaluates `exists` and `or` itself) accepts the plan.
    let analysis = pddl::analyze(pddl::Input {
        domain: &files.domain,
        problem: Some(&files.problem),
        plan: None,
    });
    let text: String = plan.iter().map(|s| format!("{s}\n")).collect();
    let parsed = pddl::parse_plan(&text);
    let texts = pddl::Texts { domain: &files.domain, problem: &files.problem, plan: &text };
    let v = planner::validate::validate(
        &analysis.domain,
        analysis.problem.as_ref().unwrap(),
        &parsed.value,
        texts,
    );
    assert!(v.valid, "{name}: {:?}", v.failure);
    sym.steps[variant_step - 1].preconditions.clone()
}

#[test]
fn a_multi_witness_exists_resolves_to_the_witness_that_holds() {
    let pre = check("exists", 2);
    assert!(pre.contains(&"(on mat side_table)".to_string()), "{pre:?}");
}

#[test]
fn an_or_resolves_to_the_disjunct_that_holds() {
    let pre = check("or", 1);
    assert_eq!(pre, ["(latched box)"]);
}
