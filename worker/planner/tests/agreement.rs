//! The lifted validator and the ground task agree: random plans (random walks through the
//! ground task, some with an inapplicable step spliced in) are valid for the validator
//! exactly when they are executable in the ground task and reach its goal. The two are
//! independent implementations of PDDL's semantics, so this checks both.

#![cfg(not(target_arch = "wasm32"))] // Native tests (files, proptest); see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

mod common;

use common::{plan_text, read, task, validate};
use planner::search::state::{applicable, apply, initial_state, is_goal};
use planner::task::{OpId, Task};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Executes `plan` by name in the ground task: a step is applicable if some operator with
/// its name is (operators split from one action share the name).
fn ground_verdict(task: &Task, plan: &[OpId]) -> bool {
    let names: Vec<String> = plan.iter().map(|&o| task.op_name(o)).collect();
    let Ok(ops) = planner::resolve_plan(task, &names) else { return false };
    let mut state = initial_state(task);
    let mut next = Vec::new();
    for o in ops {
        apply(&task.ops[o as usize], &state, &mut next);
        std::mem::swap(&mut state, &mut next);
    }
    // A disjunctive goal is reached through an artificial operator.
    is_goal(task, &state)
        || task.ops.iter().any(|op| {
            op.artificial && applicable(op, &state) && {
                apply(op, &state, &mut next);
                is_goal(task, &next)
            }
        })
}

fn random_plan(task: &Task, rng: &mut Rng, len: usize, splice: bool) -> Vec<OpId> {
    let mut state = initial_state(task);
    let mut next = Vec::new();
    let mut plan = Vec::new();
    for step in 0..len {
        if splice && step == len / 2 {
            let real: Vec<usize> =
                (0..task.ops.len()).filter(|&i| !task.ops[i].artificial).collect();
            plan.push(real[rng.below(real.len())] as OpId);
            continue;
        }
        let options: Vec<usize> = (0..task.ops.len())
            .filter(|&i| !task.ops[i].artificial && applicable(&task.ops[i], &state))
            .collect();
        if options.is_empty() || (is_goal(task, &state) && rng.below(3) == 0) {
            break;
        }
        let o = options[rng.below(options.len())];
        apply(&task.ops[o], &state, &mut next);
        std::mem::swap(&mut state, &mut next);
        plan.push(o as OpId);
    }
    plan
}

#[test]
fn validator_agrees_with_the_ground_task() {
    let fixtures = [
        ("blocks", "p04"),
        ("gripper", "p04"),
        ("adl", "p01"),
        ("costs", "p01"),
        ("either", "p01"),
        ("disjunctive", "p01"),
    ];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut n_valid = 0;
    let mut n_invalid = 0;
    for (dir, prob) in fixtures {
        let (d, p) = read(dir, prob);
        let (a, t) = task(&d, &p);
        // Include plans that reach the goal: the planner's, and random walks.
        let found = planner::search::search(
            &t,
            planner::search::Mode::Satisficing,
            Default::default(),
            &mut planner::search::Unlimited,
        );
        let mut plans: Vec<Vec<OpId>> = Vec::new();
        if let planner::search::Outcome::Plan { ops, .. } = found.outcome {
            plans.push(ops);
        }
        for i in 0..150 {
            let len = 1 + rng.below(30);
            plans.push(random_plan(&t, &mut rng, len, i % 3 == 0));
        }
        for plan in plans {
            let text = plan_text(&t, &plan);
            let expected = ground_verdict(&t, &plan);
            let v = validate(&a, &d, &p, &text);
            assert_eq!(
                v.valid, expected,
                "{dir}/{prob}: validator says {:?} for\n{text}",
                v.failure
            );
            if expected { n_valid += 1 } else { n_invalid += 1 }
        }
    }
    // Both verdicts were exercised.
    assert!(n_valid >= 6 && n_invalid >= 100, "valid {n_valid}, invalid {n_invalid}");
}
