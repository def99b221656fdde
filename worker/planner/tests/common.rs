//! Shared helpers for the planner's integration tests.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::collections::{HashMap, VecDeque};
use std::path::Path;

use planner::search::state::{applicable, initial_state, is_goal, successor};
use planner::task::{OpId, Task};

/// A fixture's domain and problem texts.
pub fn read(dir: &str, problem: &str) -> (String, String) {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("test_data").join(dir);
    let d = std::fs::read_to_string(base.join("domain.pddl")).unwrap();
    let p = std::fs::read_to_string(base.join(format!("{problem}.pddl"))).unwrap();
    (d, p)
}

/// Parses, checks (no errors allowed) and grounds.
pub fn task(d: &str, p: &str) -> (pddl::Analysis, Task) {
    let a = pddl::analyze(pddl::Input { domain: d, problem: Some(p), plan: None });
    assert!(!a.has_errors(), "{:#?}", a.diagnostics);
    let t = planner::ground(&a.domain, a.problem.as_ref().unwrap()).unwrap();
    (a, t)
}

/// The cheapest plan cost by uniform-cost search over the ground task (an independent
/// reference for small tasks), or `None` if the goal is unreachable.
pub fn optimal_cost(task: &Task) -> Option<u64> {
    let init = initial_state(task);
    let mut best: HashMap<Vec<u64>, u64> = HashMap::new();
    let mut queue = std::collections::BinaryHeap::new();
    best.insert(init.clone(), 0);
    queue.push(std::cmp::Reverse((0u64, init)));
    let mut next = Vec::new();
    while let Some(std::cmp::Reverse((g, s))) = queue.pop() {
        if best.get(&s).is_some_and(|&b| b < g) {
            continue;
        }
        if is_goal(task, &s) {
            return Some(g);
        }
        for op in &task.ops {
            if applicable(op, &s) {
                successor(task, op, &s, &mut next);
                let ng = g + u64::from(op.cost);
                if best.get(&next).is_none_or(|&b| ng < b) {
                    best.insert(next.clone(), ng);
                    queue.push(std::cmp::Reverse((ng, next.clone())));
                }
            }
        }
    }
    None
}

/// The plan as Fast Downward prints it.
pub fn plan_text(task: &Task, ops: &[OpId]) -> String {
    ops.iter().map(|&o| task.op_name(o) + "\n").collect()
}

/// Validates a plan text with the lifted validator.
pub fn validate(a: &pddl::Analysis, d: &str, p: &str, plan: &str) -> planner::validate::Validation {
    let parsed = pddl::parse_plan(plan);
    assert!(!parsed.has_errors(), "{:?}", parsed.diagnostics);
    let texts = pddl::Texts { domain: d, problem: p, plan };
    planner::validate::validate(&a.domain, a.problem.as_ref().unwrap(), &parsed.value, texts)
}

/// Breadth-first reachable states, for small tasks (cap on the count).
pub fn reachable_states(task: &Task, cap: usize) -> Vec<Vec<u64>> {
    let init = initial_state(task);
    let mut seen = std::collections::HashSet::new();
    let mut queue = VecDeque::from([init.clone()]);
    seen.insert(init);
    let mut out = Vec::new();
    let mut next = Vec::new();
    while let Some(s) = queue.pop_front() {
        out.push(s.clone());
        if out.len() >= cap {
            break;
        }
        for op in &task.ops {
            if applicable(op, &s) {
                successor(task, op, &s, &mut next);
                if seen.insert(next.clone()) {
                    queue.push_back(next.clone());
                }
            }
        }
    }
    out
}
