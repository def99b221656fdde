//! Bounded fuzzing: mutated fixtures (bytes deleted, duplicated or inserted, parentheses
//! added or dropped) go through parse, check, ground, search and validation; nothing may
//! panic, and every plan found must validate. Runs a fixed number of cases in CI.

#![cfg(not(target_arch = "wasm32"))] // Native tests (files, proptest); see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use planner::search::{Budget, Mode, Outcome, Unlimited, search};
use proptest::prelude::*;

fn fixtures() -> Vec<(String, String)> {
    [
        ("blocks", "p04"),
        ("gripper", "p04"),
        ("adl", "p01"),
        ("costs", "p01"),
        ("either", "p01"),
        ("disjunctive", "p01"),
    ]
    .iter()
    .map(|(d, p)| common::read(d, p))
    .collect()
}

#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let tokens = prop::sample::select(vec![
        "(",
        ")",
        "?x",
        " - ",
        ":action",
        "(and",
        "(not",
        "0",
        "(= ?x",
        "either",
        ";",
        "\u{e9}",
        "\n",
        ":parameters",
    ]);
    prop_oneof![
        (any::<usize>(), 1usize..20).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 1usize..40).prop_map(|(a, n)| Mutation::Duplicate(a, n)),
        (any::<usize>(), tokens).prop_map(|(a, t)| Mutation::Insert(a, t)),
    ]
}

fn boundary(text: &str, at: usize) -> usize {
    let mut i = at % (text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate(text: &str, m: &Mutation) -> String {
    match *m {
        Mutation::Delete(a, n) => {
            let s = boundary(text, a);
            let e = boundary(text, s + n);
            format!("{}{}", &text[..s], &text[e.max(s)..])
        }
        Mutation::Duplicate(a, n) => {
            let s = boundary(text, a);
            let e = boundary(text, s + n).max(s);
            format!("{}{}{}", &text[..e], &text[s..e], &text[e..])
        }
        Mutation::Insert(a, t) => {
            let s = boundary(text, a);
            format!("{}{t}{}", &text[..s], &text[s..])
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_inputs_never_panic(which in 0usize..6, dm in prop::collection::vec(mutation(), 0..4), pm in prop::collection::vec(mutation(), 0..4)) {
        let fx = fixtures();
        let (d0, p0) = &fx[which];
        let d = dm.iter().fold(d0.clone(), |t, m| mutate(&t, m));
        let p = pm.iter().fold(p0.clone(), |t, m| mutate(&t, m));
        let a = pddl::analyze(pddl::Input { domain: &d, problem: Some(&p), plan: None });
        let srcs = pddl::Sources {
            domain: Some(pddl::SourceFile { name: "d", text: &d }),
            problem: Some(pddl::SourceFile { name: "p", text: &p }),
            plan: None,
        };
        let _ = pddl::render_all(&a.diagnostics, &srcs);
        let _ = serde_json::to_string(&a.diagnostics).unwrap();
        if let (false, Some(prob)) = (a.has_errors(), a.problem.as_ref())
            && let Ok(task) = planner::ground(&a.domain, prob) {
                let budget = Budget { max_expansions: Some(2_000), ..Budget::default() };
                for mode in [Mode::SatisficingFirst, Mode::Optimal] {
                    let r = search(&task, mode, budget, &mut Unlimited);
                    if let Outcome::Plan { ops, .. } = &r.outcome {
                        let text = common::plan_text(&task, ops);
                        let v = common::validate(&a, &d, &p, &text);
                        prop_assert!(v.valid, "plan found but invalid: {:?}\n{text}", v.failure);
                    }
                }
            }
    }

    #[test]
    fn garbage_plans_never_panic(which in 0usize..6, plan in "[()a-z0-9 ?:;\\n\\[\\]-]{0,200}") {
        let fx = fixtures();
        let (d, p) = &fx[which];
        let a = pddl::analyze(pddl::Input { domain: d, problem: Some(p), plan: Some(&plan) });
        let parsed = pddl::parse_plan(&plan);
        let texts = pddl::Texts { domain: d, problem: p, plan: &plan };
        let _ = planner::validate::validate(&a.domain, a.problem.as_ref().unwrap(), &parsed.value, texts);
    }
}
