//! The places learned from a recorded demonstration's trajectory (no scene geometry read):
//! a door's hinge fitted to the arc the gripper followed, the space it shuts, and where the
//! steps that name a place leave things; and the PDDL induced with them.

#![cfg(not(target_arch = "wasm32"))] // Native tests.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use demo::DemoFile;
use induce::{Places, induce_with, learn_places, states_with};
use record::{Style, draft, record};

fn demo_of(id: &str, seed: u64) -> DemoFile {
    let task = grading::builtin_task(id).unwrap();
    let rec = record(&task, seed, &Style::human()).unwrap();
    let d = draft(&task, &rec, 1.0);
    let frames = vec![Vec::new(); d.frame_samples.len()];
    d.finish(frames).unwrap()
}

fn first_atoms(f: &DemoFile, places: &induce::LearnedPlaces) -> Vec<String> {
    let states = states_with(&f.demo, &f.annotations, Places::Learned(places)).unwrap();
    states[0].atoms.iter().map(ToString::to_string).collect()
}

#[test]
fn a_doors_hinge_and_the_space_it_shuts_come_from_where_the_gripper_turned_it() {
    let f = demo_of("cooking-prep-1", 0);
    let places = learn_places(&f.demo, &f.annotations).unwrap();
    let text = places.describe().join("\n");
    // The kitchen's fridge door turns about a vertical axis through (0.715, 0.265): the fit
    // finds it from the handle's arc alone.
    let fridge = text.lines().find(|l| l.starts_with("door fridge")).expect(&text);
    assert!(fridge.contains("hinge at (0.71") && fridge.contains(", 0.26"), "{fridge}");
    let first = first_atoms(&f, &places);
    for inside in ["(inside milk fridge)", "(inside eggs fridge)", "(inside flour cabinet)"] {
        assert!(first.contains(&inside.to_string()), "{inside} not in {first:?}");
    }
    // The bread on the open shelf is in front of both doors.
    assert!(!first.iter().any(|a| a.starts_with("(inside bread")), "{first:?}");
    assert!(!first.iter().any(|a| a.starts_with("(open")), "{first:?}");
}

#[test]
fn a_mounted_part_rests_where_the_demo_screws_it_back_and_the_pddl_uses_it() {
    let f = demo_of("oil-cap", 0);
    let places = learn_places(&f.demo, &f.annotations).unwrap();
    let first = first_atoms(&f, &places);
    assert!(first.contains(&"(rests_at cap oil_port)".to_string()), "{first:?}");
    assert!(!first.contains(&"(rests_at cap side_table)".to_string()), "{first:?}");
    let induced = induce_with(&f.demo, &f.annotations, Places::Learned(&places)).unwrap();
    // No predicate of the scene's geometry: no tube, thread, surface or inspection zone.
    for scene_word in ["fastened", "in_tube", "inspecting", "(on "] {
        assert!(!induced.domain.contains(scene_word), "{scene_word} in\n{}", induced.domain);
    }
    assert!(induced.problem.contains("(rests_at cap oil_port)"), "{}", induced.problem);
    // The demonstration is a plan of what was learned.
    let plan: String = f.annotations.steps.iter().map(|s| format!("{}\n", s.step)).collect();
    let (d, p) = (induced.domain.as_str(), induced.problem.as_str());
    let a = pddl::analyze(pddl::Input { domain: d, problem: Some(p), plan: Some(&plan) });
    assert!(!a.has_errors(), "{:?}\n{d}\n{p}", a.diagnostics);
    let (Some(problem), Some(parsed)) = (&a.problem, &a.plan) else { panic!("unparsed") };
    let texts = pddl::Texts { domain: d, problem: p, plan: &plan };
    let v = planner::validate::validate(&a.domain, problem, parsed, texts);
    assert!(v.valid, "{:?}\n{d}\n{p}", v.failure);
}

#[test]
fn an_action_the_robot_could_not_execute_learns_its_preconditions_tolerating_one_odd_sample() {
    let mut f = demo_of("cooking-prep-1", 0);
    // One grasp's segment starts a sample late, on a sample seen from elsewhere (the tool
    // lined up with nothing), as a recogniser's boundary may; the move before it ends right.
    let grasp_eggs = f.annotations.steps.iter_mut().find(|s| s.step == "(grasp eggs)").unwrap();
    grasp_eggs.start += 1;
    let odd = grasp_eggs.start;
    f.demo.trajectory[odd].ee.xyz_m = [0.0, 0.0, 1.6];
    let places = learn_places(&f.demo, &f.annotations).unwrap();
    let grasp = |hints: &induce::Hints| {
        let induced =
            induce::induce_hinted(&f.demo, &f.annotations, Places::Learned(&places), hints)
                .unwrap();
        induced.actions.into_iter().find(|a| a.name == "grasp").unwrap().preconditions
    };
    let strict = grasp(&induce::Hints::default());
    assert!(!strict.contains(&"(at ?i)".to_string()), "{strict:?}");
    let tolerant = grasp(&induce::Hints { tolerant: vec!["grasp".into()] });
    assert!(tolerant.contains(&"(at ?i)".to_string()), "{tolerant:?}");
}
