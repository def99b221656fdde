//! Λ refuses impossible actions in words: the physical reason, naming the objects, and what
//! to do first.

#![cfg(not(target_arch = "wasm32"))] // Native tests.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use sim::{Step, builtin_scenario};

fn failure(task: &str, plan: &[&str]) -> String {
    let scenario = builtin_scenario(task).unwrap();
    let steps: Vec<Step> = plan.iter().map(|s| Step::parse_lowercase(s).unwrap()).collect();
    let ex = scenario.execute(&steps).unwrap();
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
    let scenario = builtin_scenario("check-oil").unwrap();
    let mut world = sim::World::new(&scenario.scene).unwrap();
    let plan: Vec<Step> = ["(move_to dipstick)", "(grasp dipstick)", "(pull_out dipstick)"]
        .iter()
        .map(|s| Step::parse_lowercase(s).unwrap())
        .collect();
    let ex = sim::execute(&mut world, &plan).unwrap();
    assert!(ex.failure.is_none());
    let tcp = world.tcp().translation;
    let mut runner = Runner::new(&mut world, Limits::default());
    runner.run(&Motion::Arc { point: tcp, axis: Vector::X, angle_rad: 1.2 }).unwrap();
    let step = Step::parse_lowercase("(insert dipstick dipstick_tube)").unwrap();
    let why = sim::refine::refine(&world, &step).unwrap_err();
    assert!(
        matches!(why, sim::Refusal::Misaligned { off_rad, .. } if off_rad > 1.1 && off_rad < 1.3),
        "{why:?}"
    );
    let why = why.to_string();
    assert!(
        why.starts_with("`dipstick` is not aligned with `dipstick_tube`: it is held 69° off"),
        "{why}"
    );
}
