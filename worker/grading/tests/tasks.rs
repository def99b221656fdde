//! The six graded tasks and the five extra ones: expert plans and the reference PDDL's plans succeed; removing or
//! reordering a step fails with a reason; nothing teleports or is lost; executions are
//! bit-identical to the golden digests.

#![cfg(not(target_arch = "wasm32"))] // Native tests (planner, files); see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use grading::{Graded, Task, builtin_tasks, extra_tasks};
use planner::search::{Budget, Mode, Outcome, Unlimited, search};
use sim::{Execution, Step, digest};

/// The paper's six, then the extra five.
fn all_tasks() -> Vec<Task> {
    builtin_tasks().unwrap().into_iter().chain(extra_tasks().unwrap()).collect()
}

fn verdict(graded: &Graded) -> Result<(), String> {
    if let Some(f) = &graded.execution.failure {
        return Err(f.to_string());
    }
    let unmet: Vec<&str> =
        graded.success.checks.iter().filter(|c| !c.met).map(|c| c.criterion.as_str()).collect();
    if unmet.is_empty() { Ok(()) } else { Err(format!("unmet: {}", unmet.join("; "))) }
}

/// Every sample-to-sample motion is physical (no teleport) and every object stays in the
/// scene (nothing lost).
fn assert_consistent(task: &Task, ex: &Execution) {
    for (k, w) in ex.samples.windows(2).enumerate() {
        for (i, (a, b)) in w[0].objects.iter().zip(&w[1].objects).enumerate() {
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            assert!(
                d < 0.1,
                "{}: `{}` jumped {d:.3} m between samples {k} and {}",
                task.id(),
                task.scenario.scene.objects[i].name,
                k + 1
            );
        }
    }
    let last = ex.samples.last().unwrap();
    for (i, o) in last.objects.iter().enumerate() {
        assert!(
            o[2] > -0.01 && o[0].abs() < 2.0 && o[1].abs() < 2.0,
            "{}: `{}` left the scene: {o:?}",
            task.id(),
            task.scenario.scene.objects[i].name
        );
    }
}

#[test]
fn expert_plans_succeed_and_are_physical() {
    for task in all_tasks() {
        let graded = task.run(&task.expert_steps().unwrap()).unwrap();
        assert_eq!(verdict(&graded), Ok(()), "{}", task.id());
        let ex = &graded.execution;
        assert_eq!(ex.steps.len(), task.grading.spec.plan_length);
        assert_consistent(&task, ex);
        for (r, s) in ex.steps.iter().zip(&task.grading.spec.expert_plan) {
            assert_eq!(&r.step, s);
            assert!(r.start < r.end, "{}: {} has no motion", task.id(), r.step);
        }
    }
}

fn reference_plan(task: &Task, mode: Mode) -> Vec<Step> {
    let a = pddl::analyze(pddl::Input {
        domain: task.grading.reference_domain,
        problem: Some(task.grading.reference_problem),
        plan: None,
    });
    assert!(!a.has_errors(), "{}: {:#?}", task.id(), a.diagnostics);
    assert_eq!(
        a.diagnostics.len(),
        0,
        "{}: reference PDDL has warnings: {:#?}",
        task.id(),
        a.diagnostics
    );
    let t = planner::ground(&a.domain, a.problem.as_ref().unwrap()).unwrap();
    let r = search(&t, mode, Budget::default(), &mut Unlimited);
    let Outcome::Plan { ops, .. } = r.outcome else { panic!("{}: {:?}", task.id(), r.outcome) };
    ops.iter().map(|&o| Step::parse_lowercase(&t.op_name(o)).unwrap()).collect()
}

#[test]
fn reference_pddl_plans_succeed() {
    for task in all_tasks() {
        // A* with LM-cut needs about 9 s (release) on cooking prep II's 12 items; the
        // satisficing plan covers it.
        let modes: &[Mode] = if task.id() == "cooking-prep-2" {
            &[Mode::Satisficing]
        } else {
            &[Mode::Satisficing, Mode::Optimal]
        };
        for &mode in modes {
            let plan = reference_plan(&task, mode);
            let graded = task.run(&plan).unwrap();
            assert_eq!(verdict(&graded), Ok(()), "{} {mode:?}: {plan:?}", task.id());
            assert_consistent(&task, &graded.execution);
            if mode == Mode::Optimal {
                assert!(
                    plan.len() <= task.grading.spec.plan_length,
                    "{}: the expert plan is not minimal",
                    task.id()
                );
            }
        }
    }
}

#[test]
fn removing_or_reordering_a_step_fails_with_a_reason() {
    for task in all_tasks() {
        let plan = task.expert_steps().unwrap();
        let mut variants = Vec::new();
        for k in 0..plan.len() {
            let mut v = plan.clone();
            let gone = v.remove(k);
            variants.push((format!("without step {} {gone}", k + 1), v));
        }
        for k in 0..plan.len() - 1 {
            if plan[k] != plan[k + 1] {
                let mut v = plan.clone();
                v.swap(k, k + 1);
                variants.push((format!("with steps {} and {} swapped", k + 1, k + 2), v));
            }
        }
        for (what, v) in variants {
            let graded = task.run(&v).unwrap();
            let why = verdict(&graded).expect_err(&format!("{} {what} still succeeds", task.id()));
            assert!(why.len() > 20, "{} {what}: reason too thin: {why}", task.id());
            assert_consistent(&task, &graded.execution);
        }
    }
}

/// The golden digests: `task-id digest` per line, of the expert plan's execution.
const GOLDEN: &str = include_str!("golden/digests.txt");

#[test]
fn executions_match_the_golden_digests() {
    let mut got = String::new();
    for task in all_tasks() {
        let ex = task.scenario.execute(&task.expert_steps().unwrap()).unwrap();
        let again = task.scenario.execute(&task.expert_steps().unwrap()).unwrap();
        assert_eq!(digest(&ex.samples), digest(&again.samples), "{}: not deterministic", task.id());
        got.push_str(&format!("{} {:016x}\n", task.id(), digest(&ex.samples)));
    }
    if std::env::var_os("UPDATE_EXPECT").is_some() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/digests.txt");
        std::fs::write(path, &got).unwrap();
        return;
    }
    assert_eq!(got, GOLDEN, "digests changed (UPDATE_EXPECT=1 rewrites them if that is intended)");
}
