//! Acceptance: for every built-in task and seeds 0..3, a human-styled demonstration is
//! recorded, PDDL is induced from it, the checker reports no errors, the demonstration is a
//! valid plan of it, the planner finds a non-empty plan, and that plan executed in the
//! simulator meets the task's success criteria (the paper's metric C). Without the scene,
//! the engine tasks still succeed (the kitchen's containers need the scene's interiors).

#![cfg(not(target_arch = "wasm32"))] // Native tests; see web.rs for wasm.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.

use demo::DemoFile;
use grading::{Task, builtin_tasks};
use planner::search::{Budget, Mode, Outcome, Unlimited, search};
use record::draft;
use record::{Style, record};
use sim::Step;

fn demo_of(task: &Task, seed: u64) -> DemoFile {
    let rec = record(task, seed, &Style::human()).unwrap();
    let d = draft(task, &rec, 1.0);
    let png = render::Image::filled(512, 384, [40, 40, 40, 255]).to_png().unwrap();
    let frames = vec![png; d.frame_samples.len()];
    d.finish(frames).unwrap()
}

/// Whether the demonstration's own steps are a valid plan of the induced PDDL (by the
/// planner's validator, which shares no code with the inducer's model).
fn demo_plan_is_valid(demo: &DemoFile, domain: &str, problem: &str) -> Result<(), String> {
    let plan: String = demo.annotations.steps.iter().map(|s| format!("{}\n", s.step)).collect();
    let a = pddl::analyze(pddl::Input { domain, problem: Some(problem), plan: Some(&plan) });
    let (Some(p), Some(parsed)) = (&a.problem, &a.plan) else { return Err("unparsed".into()) };
    let texts = pddl::Texts { domain, problem, plan: &plan };
    let v = planner::validate::validate(&a.domain, p, parsed, texts);
    if v.valid { Ok(()) } else { Err(format!("the demonstration is not a plan: {:?}", v.failure)) }
}

/// The plan the planner finds for the induced PDDL, as simulator steps.
fn plan(domain: &str, problem: &str) -> Result<Vec<Step>, String> {
    let a = pddl::analyze(pddl::Input { domain, problem: Some(problem), plan: None });
    let errors: Vec<String> =
        a.diagnostics.iter().filter(|d| d.is_error()).map(|d| format!("{d:?}")).collect();
    if !errors.is_empty() {
        return Err(format!("checker errors:\n{}", errors.join("\n")));
    }
    let p = a.problem.as_ref().ok_or("no problem")?;
    let task = planner::ground(&a.domain, p).map_err(|e| format!("grounding: {e:?}"))?;
    let result = search(&task, Mode::Satisficing, Budget::default(), &mut Unlimited);
    match result.outcome {
        Outcome::Plan { ops, .. } => ops
            .iter()
            .map(|&o| Step::parse_lowercase(&task.op_name(o)).map_err(|_| task.op_name(o)))
            .collect(),
        other => Err(format!("planner: {other:?}")),
    }
}

/// Induces, plans and executes; the plan's length, or what went wrong.
fn run(task: &Task, demo: &DemoFile, scene: Option<&scene::SceneSpec>) -> Result<usize, String> {
    let induced =
        induce::induce(&demo.demo, &demo.annotations, scene).map_err(|e| e.to_string())?;
    demo_plan_is_valid(demo, &induced.domain, &induced.problem)?;
    let steps = plan(&induced.domain, &induced.problem)
        .map_err(|e| format!("{e}\n{}\n{}", induced.domain, induced.problem))?;
    if steps.is_empty() {
        return Err("empty plan".into());
    }
    let graded = task.run(&steps)?;
    let text: Vec<String> = steps.iter().map(|s| s.to_string()).collect();
    if let Some(f) = &graded.execution.failure {
        return Err(format!("{f}\nplan: {}", text.join(" ")));
    }
    if !graded.success.success {
        let unmet: Vec<&str> =
            graded.success.checks.iter().filter(|c| !c.met).map(|c| c.criterion.as_str()).collect();
        return Err(format!("unmet {}\nplan: {}", unmet.join("; "), text.join(" ")));
    }
    Ok(steps.len())
}

#[test]
fn engine_tasks_succeed_without_the_scene() {
    for task in builtin_tasks().unwrap().iter().filter(|t| t.scenario.spec.domain == "engine") {
        let demo = demo_of(task, 0);
        let n = run(task, &demo, None).unwrap_or_else(|e| panic!("{}: {e}", task.id()));
        assert_eq!(n, task.grading.spec.plan_length, "{}", task.id());
    }
}

#[test]
fn every_task_is_induced_planned_and_executed_successfully() {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for task in builtin_tasks().unwrap() {
        let id = task.id().to_string();
        for seed in 0..3 {
            let demo = demo_of(&task, seed);
            match run(&task, &demo, induce::scene_of(&demo.demo).as_ref()) {
                Ok(n) => report.push(format!(
                    "{id} seed {seed}: plan of {n} steps (expert {})",
                    task.grading.spec.plan_length
                )),
                Err(e) => failures.push(format!("{id} seed {seed}: {e}")),
            }
        }
    }
    eprintln!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n\n"));
}
