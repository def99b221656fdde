//! The six tasks: expert plans and the reference PDDL's plans succeed; removing or
//! reordering a step fails with a reason; impossible actions are refused in words; nothing
//! teleports or is lost; executions are bit-identical to the golden digests.

#![cfg(not(target_arch = "wasm32"))] // Native tests (planner, files); see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use planner::search::{Budget, Mode, Outcome, Unlimited, search};
use sim::{Execution, Step, Task, builtin_task, builtin_tasks, digest};

fn verdict(ex: &Execution) -> Result<(), String> {
    if let Some(f) = &ex.failure {
        return Err(f.to_string());
    }
    let unmet: Vec<&str> =
        ex.success.checks.iter().filter(|c| !c.met).map(|c| c.criterion.as_str()).collect();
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
                task.spec.id,
                task.scene.objects[i].name,
                k + 1
            );
        }
    }
    let last = ex.samples.last().unwrap();
    for (i, o) in last.objects.iter().enumerate() {
        assert!(
            o[2] > -0.01 && o[0].abs() < 2.0 && o[1].abs() < 2.0,
            "{}: `{}` left the scene: {o:?}",
            task.spec.id,
            task.scene.objects[i].name
        );
    }
}

#[test]
fn expert_plans_succeed_and_are_physical() {
    for task in builtin_tasks().unwrap() {
        let ex = task.execute(&task.expert_steps().unwrap()).unwrap();
        assert_eq!(verdict(&ex), Ok(()), "{}", task.spec.id);
        assert_eq!(ex.steps.len(), task.spec.plan_length);
        assert_consistent(&task, &ex);
        for (r, s) in ex.steps.iter().zip(&task.spec.expert_plan) {
            assert_eq!(&r.step, s);
            assert!(r.start < r.end, "{}: {} has no motion", task.spec.id, r.step);
        }
    }
}

fn reference_plan(task: &Task, mode: Mode) -> Vec<Step> {
    let a = pddl::analyze(pddl::Input {
        domain: task.reference_domain,
        problem: Some(task.reference_problem),
        plan: None,
    });
    assert!(!a.has_errors(), "{}: {:#?}", task.spec.id, a.diagnostics);
    assert_eq!(
        a.diagnostics.len(),
        0,
        "{}: reference PDDL has warnings: {:#?}",
        task.spec.id,
        a.diagnostics
    );
    let t = planner::ground(&a.domain, a.problem.as_ref().unwrap()).unwrap();
    let r = search(&t, mode, Budget::default(), &mut Unlimited);
    let Outcome::Plan { ops, .. } = r.outcome else { panic!("{}: {:?}", task.spec.id, r.outcome) };
    ops.iter().map(|&o| Step::parse(&t.op_name(o)).unwrap()).collect()
}

#[test]
fn reference_pddl_plans_succeed() {
    for task in builtin_tasks().unwrap() {
        // A* with LM-cut needs about 9 s (release) on cooking prep II's 12 items; the
        // satisficing plan covers it.
        let modes: &[Mode] = if task.spec.id == "cooking-prep-2" {
            &[Mode::Satisficing]
        } else {
            &[Mode::Satisficing, Mode::Optimal]
        };
        for &mode in modes {
            let plan = reference_plan(&task, mode);
            let ex = task.execute(&plan).unwrap();
            assert_eq!(verdict(&ex), Ok(()), "{} {mode:?}: {plan:?}", task.spec.id);
            assert_consistent(&task, &ex);
            if mode == Mode::Optimal {
                assert!(
                    plan.len() <= task.spec.plan_length,
                    "{}: the expert plan is not minimal",
                    task.spec.id
                );
            }
        }
    }
}

#[test]
fn removing_or_reordering_a_step_fails_with_a_reason() {
    for task in builtin_tasks().unwrap() {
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
            let ex = task.execute(&v).unwrap();
            let why = verdict(&ex).expect_err(&format!("{} {what} still succeeds", task.spec.id));
            assert!(why.len() > 20, "{} {what}: reason too thin: {why}", task.spec.id);
            assert_consistent(&task, &ex);
        }
    }
}

fn failure(task: &str, plan: &[&str]) -> String {
    let task = builtin_task(task).unwrap();
    let steps: Vec<Step> = plan.iter().map(|s| Step::parse(s).unwrap()).collect();
    let ex = task.execute(&steps).unwrap();
    assert_consistent(&task, &ex);
    ex.failure.expect("the plan should fail").to_string()
}

#[test]
fn impossible_actions_are_refused_in_words() {
    let cases: &[(&str, &[&str], &str)] = &[
        (
            "check-oil",
            &["(move_to dipstick)", "(grasp dipstick)", "(grasp dipstick)"],
            "step 3, `(grasp dipstick)`, cannot be executed: the gripper already holds `dipstick`: release or place it first",
        ),
        (
            "oil-cap",
            &["(move_to cap)", "(unscrew cap)"],
            "step 2, `(unscrew cap)`, cannot be executed: the gripper does not hold `cap`: grasp it first",
        ),
        (
            "oil-cap",
            &["(move_to cap)", "(grasp cap)", "(unscrew cap)", "(unscrew cap)"],
            "step 4, `(unscrew cap)`, cannot be executed: `cap` is not screwed on anything",
        ),
        (
            "oil-change",
            &["(move_to oil_container)", "(grasp oil_container)", "(pour oil_container oil_port)"],
            "step 3, `(pour oil_container oil_port)`, cannot be executed: `oil_port` is closed by `cap`: unscrew it first",
        ),
        (
            "check-oil",
            &["(move_to dipstick)", "(grasp dipstick)", "(move_to cap)"],
            "step 3, `(move_to cap)`, cannot be executed: the gripper holds `dipstick`, which is still fixed in `dipstick_tube`: pull it out first",
        ),
        (
            "check-oil",
            &["(move_to spoon)"],
            "step 1, `(move_to spoon)`, cannot be executed: there is no `spoon` in the scene",
        ),
        (
            "check-oil",
            &["(insert dipstick)"],
            "step 1, `(insert dipstick)`, cannot be executed: `insert` takes 2 arguments, but 1 was given",
        ),
        (
            "cooking-prep-1",
            &["(move_to milk)"],
            "step 1, `(move_to milk)`, cannot be executed: `milk` is inside `fridge`, whose door is closed: open it first",
        ),
        (
            "cooking-prep-1",
            &["(move_to bread)", "(grasp bread)", "(open fridge)"],
            "step 3, `(open fridge)`, cannot be executed: the gripper already holds `bread`: release or place it first",
        ),
        (
            "cooking-prep-1",
            &["(fly_to fridge)"],
            "step 1, `(fly_to fridge)`, cannot be executed: the robot has no action `fly_to`",
        ),
    ];
    for (task, plan, want) in cases {
        let got = failure(task, plan);
        assert!(got.starts_with(want), "{task} {plan:?}:\n got: {got}\nwant: {want}");
    }
}

#[test]
fn a_misaligned_dipstick_is_not_inserted() {
    use rapier3d::math::Vector;
    use sim::motion::{Limits, Motion, Runner};
    let task = builtin_task("check-oil").unwrap();
    let mut world = sim::World::new(&task.scene).unwrap();
    let plan: Vec<Step> = ["(move_to dipstick)", "(grasp dipstick)", "(pull_out dipstick)"]
        .iter()
        .map(|s| Step::parse(s).unwrap())
        .collect();
    let ex = sim::execute(&mut world, &plan, &Default::default()).unwrap();
    assert!(ex.failure.is_none());
    let tcp = world.tcp().translation;
    let mut runner = Runner::new(&mut world, Limits::default());
    runner.run(&Motion::Arc { point: tcp, axis: Vector::X, angle_rad: 1.2 }).unwrap();
    let why = sim::refine::refine(&world, &Step::parse("(insert dipstick dipstick_tube)").unwrap())
        .unwrap_err();
    assert!(
        why.starts_with("`dipstick` is not aligned with `dipstick_tube`: it is held 69° off"),
        "{why}"
    );
}

/// The golden digests: `task-id digest` per line, of the expert plan's execution.
const GOLDEN: &str = include_str!("golden/digests.txt");

#[test]
fn executions_match_the_golden_digests() {
    let mut got = String::new();
    for task in builtin_tasks().unwrap() {
        let ex = task.execute(&task.expert_steps().unwrap()).unwrap();
        let again = task.execute(&task.expert_steps().unwrap()).unwrap();
        assert_eq!(
            digest(&ex.samples),
            digest(&again.samples),
            "{}: not deterministic",
            task.spec.id
        );
        got.push_str(&format!("{} {:016x}\n", task.spec.id, digest(&ex.samples)));
    }
    if std::env::var_os("UPDATE_EXPECT").is_some() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/digests.txt");
        std::fs::write(path, &got).unwrap();
        return;
    }
    assert_eq!(got, GOLDEN, "digests changed (UPDATE_EXPECT=1 rewrites them if that is intended)");
}
