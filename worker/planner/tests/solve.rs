//! The planner on the project's fixtures: satisficing plans are valid, optimal plans are as
//! cheap as an independent uniform-cost search finds, special outcomes are recognised, and
//! search is deterministic and stoppable.

#![cfg(not(target_arch = "wasm32"))] // Native tests (files, proptest); see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use common::{optimal_cost, plan_text, read, task, validate};
use planner::search::{Budget, LimitKind, Mode, Outcome, Unlimited, Unsolvable, search};

const SOLVABLE: &[(&str, &str)] = &[
    ("blocks", "p04"),
    ("blocks", "p08"),
    ("gripper", "p04"),
    ("adl", "p01"),
    ("costs", "p01"),
    ("either", "p01"),
    ("disjunctive", "p01"),
];

#[test]
fn satisficing_plans_are_valid() {
    for &(dir, prob) in SOLVABLE {
        let (d, p) = read(dir, prob);
        let (a, t) = task(&d, &p);
        for mode in [Mode::Satisficing, Mode::SatisficingFirst] {
            let r = search(&t, mode, Budget::default(), &mut Unlimited);
            let Outcome::Plan { ops, cost } = &r.outcome else {
                panic!("{dir}/{prob}: {:?}", r.outcome)
            };
            let v = validate(&a, &d, &p, &plan_text(&t, ops));
            assert!(v.valid, "{dir}/{prob} {mode:?}: {:?}", v.failure);
            assert_eq!(
                v.cost as u64, *cost,
                "{dir}/{prob}: validator and planner disagree on the cost"
            );
        }
    }
}

#[test]
fn optimal_plans_are_optimal() {
    for &(dir, prob) in SOLVABLE {
        let (d, p) = read(dir, prob);
        let (a, t) = task(&d, &p);
        let r = search(&t, Mode::Optimal, Budget::default(), &mut Unlimited);
        let Outcome::Plan { ops, cost } = &r.outcome else {
            panic!("{dir}/{prob}: {:?}", r.outcome)
        };
        assert_eq!(Some(*cost), optimal_cost(&t), "{dir}/{prob}");
        assert!(validate(&a, &d, &p, &plan_text(&t, ops)).valid, "{dir}/{prob}");
        // The heuristic is admissible at the start.
        assert!(r.stats.initial_h.unwrap() <= *cost, "{dir}/{prob}");
    }
}

#[test]
fn action_costs_pick_the_cheap_detour() {
    let (d, p) = read("costs", "p01");
    let (_, t) = task(&d, &p);
    let r = search(&t, Mode::Optimal, Budget::default(), &mut Unlimited);
    let Outcome::Plan { ops, cost } = r.outcome else { panic!() };
    assert_eq!(cost, 6);
    assert_eq!(ops.len(), 3);
    assert!(t.uses_costs);
}

#[test]
fn goal_true_initially_is_trivial() {
    let (d, p) = read("disjunctive", "trivial");
    let (_, t) = task(&d, &p);
    for mode in [Mode::Satisficing, Mode::Optimal] {
        assert_eq!(search(&t, mode, Budget::default(), &mut Unlimited).outcome, Outcome::Trivial);
    }
}

#[test]
fn unsolvable_tasks_say_why() {
    let (d, p) = read("unsolvable", "relaxed");
    let (_, t) = task(&d, &p);
    for mode in [Mode::Satisficing, Mode::Optimal] {
        let r = search(&t, mode, Budget::default(), &mut Unlimited);
        assert_eq!(
            r.outcome,
            Outcome::Unsolvable(Unsolvable::RelaxedUnreachable {
                facts: vec!["(at vault)".into()]
            })
        );
    }
    let (d, p) = read("unsolvable", "exhausted");
    let (_, t) = task(&d, &p);
    for mode in [Mode::Satisficing, Mode::Optimal] {
        let r = search(&t, mode, Budget::default(), &mut Unlimited);
        assert_eq!(r.outcome, Outcome::Unsolvable(Unsolvable::Exhausted), "{mode:?}");
    }
}

#[test]
fn search_is_deterministic() {
    for &(dir, prob) in SOLVABLE {
        let (d, p) = read(dir, prob);
        let (_, t1) = task(&d, &p);
        let (_, t2) = task(&d, &p);
        for mode in [Mode::Satisficing, Mode::Optimal] {
            let a = search(&t1, mode, Budget::default(), &mut Unlimited);
            let b = search(&t2, mode, Budget::default(), &mut Unlimited);
            assert_eq!(a.outcome, b.outcome, "{dir}/{prob} {mode:?}");
            assert_eq!(a.stats, b.stats, "{dir}/{prob} {mode:?}");
        }
    }
}

#[test]
fn budgets_and_cancellation_stop_the_search() {
    let (d, p) = read("blocks", "p08");
    let (_, t) = task(&d, &p);
    let tiny = Budget { max_expansions: Some(3), ..Budget::default() };
    for mode in [Mode::Optimal, Mode::SatisficingFirst] {
        let r = search(&t, mode, tiny, &mut Unlimited);
        assert_eq!(r.outcome, Outcome::Limit(LimitKind::Nodes), "{mode:?}");
        assert!(r.stats.expanded <= 3);
    }
    let mut cancel = || Some(LimitKind::Cancelled);
    for mode in [Mode::Optimal, Mode::Satisficing] {
        let r = search(&t, mode, Budget::default(), &mut cancel);
        assert_eq!(r.outcome, Outcome::Limit(LimitKind::Cancelled), "{mode:?}");
    }
    let no_memory = Budget { max_memory_bytes: Some(1), ..Budget::default() };
    assert_eq!(
        search(&t, Mode::Optimal, no_memory, &mut Unlimited).outcome,
        Outcome::Limit(LimitKind::Memory)
    );
}

#[test]
fn derived_predicates_are_planned_with() {
    // Recursive reachability through open doors, and a quiet alarm derived by negation over
    // it: the plan must open d12 and d23 but not d24 before the visit, then close d12.
    let (d, p) = read("derived", "p01");
    let (a, t) = task(&d, &p);
    assert!(t.has_axioms());
    assert_eq!(optimal_cost(&t), Some(4));
    for mode in [Mode::SatisficingFirst, Mode::Satisficing, Mode::Optimal] {
        let r = search(&t, mode, Budget::default(), &mut Unlimited);
        let Outcome::Plan { ops, cost } = &r.outcome else { panic!("{mode:?}: {:?}", r.outcome) };
        let text = plan_text(&t, ops);
        assert!(validate(&a, &d, &p, &text).valid, "{mode:?}:\n{text}");
        assert!(!text.contains("d24"), "{mode:?} opened the alarm's door:\n{text}");
        if mode != Mode::SatisficingFirst {
            assert_eq!(*cost, 4, "{mode:?}:\n{text}");
        }
    }
    // The validator derives too: with d24 open the alarm is not quiet, and the visit fails.
    let loud = "(open d12 r1 r2)\n(open d24 r2 r4)\n(open d23 r2 r3)\n(visit r3)\n(close d12)\n";
    let v = validate(&a, &d, &p, loud);
    assert!(!v.valid);
    let Some(planner::validate::Failure::Precondition { step, unsatisfied, .. }) = &v.failure
    else {
        panic!("{:?}", v.failure)
    };
    assert_eq!(*step, 4);
    assert!(unsatisfied.iter().any(|u| u.contains("quiet")), "{unsatisfied:?}");
}

#[test]
fn loops_are_cut_out_of_plans() {
    let (d, p) = read("derived", "p01");
    let (a, t) = task(&d, &p);
    let steps = ["(open d12 r1 r2)", "(open d24 r2 r4)", "(close d24)", "(open d23 r2 r3)"];
    let steps: Vec<String> =
        steps.iter().chain(&["(visit r3)", "(close d12)"]).map(|s| s.to_string()).collect();
    let ops = planner::resolve_plan(&t, &steps).unwrap();
    let cut = planner::search::improve::remove_loops(&t, &ops);
    let text = plan_text(&t, &cut);
    assert_eq!(cut.len(), 4, "{text}");
    assert!(!text.contains("d24"), "{text}");
    assert!(validate(&a, &d, &p, &text).valid, "{text}");
}

#[test]
fn derived_predicates_that_need_their_own_negation_are_rejected_clearly() {
    let d = "(define (domain d) (:requirements :derived-predicates :negative-preconditions)
             (:predicates (p) (q))
             (:derived (q) (not (q))) (:action a :parameters () :effect (p)))";
    let p = "(define (problem x) (:domain d) (:init) (:goal (q)))";
    let a = pddl::analyze(pddl::Input { domain: d, problem: Some(p), plan: None });
    assert!(!a.has_errors(), "{:?}", a.diagnostics);
    let err = planner::ground(&a.domain, a.problem.as_ref().unwrap()).unwrap_err();
    assert!(err.to_string().contains("not stratifiable"), "{err}");
}

#[test]
fn lm_cut_is_admissible_on_every_reachable_state() {
    for &(dir, prob) in &[("blocks", "p04"), ("gripper", "p04"), ("adl", "p01"), ("costs", "p01")] {
        let (d, p) = read(dir, prob);
        let (_, t) = task(&d, &p);
        let mut h = planner::heuristics::lm_cut::LmCut::new(&t);
        for s in common::reachable_states(&t, 300) {
            let mut sub = t.clone();
            sub.init =
                (0..t.n_facts() as u32).filter(|&f| planner::search::state::holds(&s, f)).collect();
            let opt = optimal_cost(&sub);
            match (h.evaluate(&s), opt) {
                (Some(v), Some(o)) => assert!(v <= o, "{dir}/{prob}: h = {v} > h* = {o}"),
                (None, Some(o)) => panic!("{dir}/{prob}: dead end claimed, but h* = {o}"),
                _ => {}
            }
        }
    }
}

#[test]
fn stubborn_sets_keep_an_optimal_successor() {
    use planner::search::state::{apply, holds, is_goal};
    let mut pruned_any = false;
    for &(dir, prob) in &[
        ("blocks", "p04"),
        ("gripper", "p04"),
        ("costs", "p01"),
        ("either", "p01"),
        ("disjunctive", "p01"),
    ] {
        let (d, p) = read(dir, prob);
        let (_, t) = task(&d, &p);
        let h_star = |s: &[u64]| {
            let mut sub = t.clone();
            sub.init = (0..t.n_facts() as u32).filter(|&f| holds(s, f)).collect();
            optimal_cost(&sub)
        };
        let mut succ = planner::search::successors::SuccessorGenerator::new(&t);
        let mut stubborn = planner::search::stubborn::StubbornSets::new(&t);
        for s in common::reachable_states(&t, 120) {
            let Some(hs) = h_star(&s) else { continue };
            if is_goal(&t, &s) {
                continue;
            }
            let mut ops = Vec::new();
            succ.applicable(&t, &s, &mut ops);
            let all = ops.len();
            stubborn.prune(&t, &s, &mut ops);
            pruned_any |= ops.len() < all;
            let mut next = Vec::new();
            let best = ops
                .iter()
                .filter_map(|&o| {
                    apply(&t.ops[o as usize], &s, &mut next);
                    h_star(&next).map(|h| h + u64::from(t.ops[o as usize].cost))
                })
                .min();
            assert_eq!(best, Some(hs), "{dir}/{prob}: pruning lost every optimal successor");
        }
    }
    assert!(pruned_any, "stubborn sets never pruned anything");
}
