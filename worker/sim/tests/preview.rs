//! A step's preview is the tool path its execution records, bit for bit.

use sim::execute::Exact;
use sim::{Step, Stepper, World, builtin_scenario, execute, sample::pose7};

#[test]
fn a_preview_is_the_executed_tool_path_bit_for_bit() {
    for (task, plan) in [
        ("check-oil", &["(move_to dipstick)", "(grasp dipstick)", "(pull_out dipstick)"][..]),
        ("cooking-prep-1", &["(move_to fridge)", "(open fridge)", "(move_to butter)"][..]),
    ] {
        let scenario = builtin_scenario(task).unwrap();
        let plan: Vec<Step> = plan.iter().map(|s| Step::parse_lowercase(s).unwrap()).collect();
        let run = execute(&mut World::new(&scenario.scene).unwrap(), &plan).unwrap();
        assert!(run.failure.is_none(), "{:?}", run.failure);
        let mut world = World::new(&scenario.scene).unwrap();
        let mut stepper = Stepper::new(&mut world);
        for (step, record) in plan.iter().zip(&run.steps) {
            let previewed: Vec<_> =
                stepper.preview(step).unwrap().iter().map(|(p, g)| (pose7(p), *g)).collect();
            let executed: Vec<_> =
                run.samples[record.start..=record.end].iter().map(|s| (s.tcp, s.gripper)).collect();
            assert_eq!(previewed, executed, "{task}: {step}");
            stepper.run(step, &mut Exact).unwrap().unwrap();
        }
        let (samples, steps) = stepper.finish();
        assert_eq!((samples, steps), (run.samples, run.steps), "{task}: the same execution");
    }
}

#[test]
fn a_refused_step_is_refused_by_its_preview_too_and_changes_nothing() {
    let scenario = builtin_scenario("check-oil").unwrap();
    let mut world = World::new(&scenario.scene).unwrap();
    let mut stepper = Stepper::new(&mut world);
    let pull = Step::parse_lowercase("(pull_out dipstick)").unwrap();
    let refused = stepper.preview(&pull).unwrap_err();
    let before = stepper.samples().len();
    assert_eq!(stepper.run(&pull, &mut Exact).unwrap().unwrap_err(), refused);
    assert_eq!(stepper.samples().len(), before);
    assert!(stepper.steps().is_empty());
}

#[test]
fn a_perturbation_moves_the_free_objects_only_and_reproducibly() {
    for task in ["oil-change", "cooking-prep-2"] {
        let scenario = builtin_scenario(task).unwrap();
        let a = scenario.perturbed(4);
        assert_eq!(a.scene, scenario.perturbed(4).scene, "{task}: the same seed, the same scene");
        assert_ne!(a.scene, scenario.perturbed(5).scene, "{task}");
        for (o, p) in scenario.scene.objects.iter().zip(&a.scene.objects) {
            let d = (o.pose.xyz_m[0] - p.pose.xyz_m[0]).hypot(o.pose.xyz_m[1] - p.pose.xyz_m[1]);
            if o.mounted_on.is_some() {
                assert_eq!(o.pose, p.pose, "{task}: {} is mounted", o.name);
            } else {
                assert!(d <= sim::scenario::PERTURB_M * 2f32.sqrt() + 1e-6, "{task}: {}", o.name);
                assert_eq!(
                    o.pose.xyz_m[2], p.pose.xyz_m[2],
                    "{task}: {} stays at its height",
                    o.name
                );
            }
        }
    }
}
