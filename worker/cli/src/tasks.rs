//! `pddl-art tasks [--json]` and `pddl-art exec TASK PLAN [--json]`: the built-in tasks, and
//! running a plan in the simulator through Λ with per-step results and the success criteria.

use std::path::Path;

use crate::exit;
use crate::output::{errln, outln};
use crate::sim_inputs;

/// `pddl-art tasks`.
pub fn list(json: bool) -> u8 {
    // The paper's six first (in its order), then the extra ones.
    let tasks = match grading::builtin_tasks().and_then(|mut t| {
        t.extend(grading::extra_tasks()?);
        Ok(t)
    }) {
        Ok(t) => t,
        Err(e) => {
            errln!("error: the built-in tasks are broken (a bug in pddl-art): {e}");
            return exit::INTERNAL;
        }
    };
    if json {
        let list: Vec<serde_json::Value> = tasks
            .iter()
            .map(|t| {
                let (s, g) = (&t.scenario.spec, &t.grading.spec);
                serde_json::json!({
                    "id": s.id,
                    "name": s.name,
                    "domain": s.domain,
                    "difficulty": s.difficulty,
                    "scene": s.scene,
                    "objects": s.objects,
                    "actions": s.actions,
                    "plan_length": g.plan_length,
                    "paper_plan_length": g.paper_plan_length,
                    "set": if g.paper_plan_length.is_some() { "paper" } else { "extra" },
                    "description": s.description,
                    "expert_plan": g.expert_plan,
                })
            })
            .collect();
        outln!("{}", serde_json::to_string_pretty(&list).unwrap_or_default());
        return exit::OK;
    }
    outln!("{:<16} {:<10} {:<7} {:>5} {:>6}  objects", "id", "domain", "level", "plan", "paper");
    for t in &tasks {
        let (s, g) = (&t.scenario.spec, &t.grading.spec);
        outln!(
            "{:<16} {:<10} {:<7} {:>5} {:>6}  {}",
            s.id,
            s.domain,
            s.difficulty,
            g.plan_length,
            g.paper_plan_length.map_or_else(|| "-".to_string(), |n| n.to_string()),
            s.objects.join(", ")
        );
    }
    exit::OK
}

/// `pddl-art exec TASK PLAN`.
pub fn exec(task_id: &str, plan_path: &Path, json: bool) -> u8 {
    let (task, steps, graded) = match sim_inputs::execute(task_id, plan_path) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let grading::Graded { execution: run, success } = graded;
    let code = if run.failure.is_some() {
        exit::STEP_FAILED
    } else if !success.success {
        exit::TASK_UNMET
    } else {
        exit::OK
    };
    let t = |k: usize| run.samples.get(k).map_or(0.0, |s| f64::from(s.t_s));
    if json {
        let steps_json: Vec<serde_json::Value> = run
            .steps
            .iter()
            .map(|s| {
                serde_json::json!({
                    "step": s.step,
                    "ok": true,
                    "samples": [s.start, s.end],
                    "t_s": [t(s.start), t(s.end)],
                })
            })
            .collect();
        let out = serde_json::json!({
            "task": task.id(),
            "plan": plan_path.display().to_string(),
            "executed": run.failure.is_none(),
            "success": success.success && run.failure.is_none(),
            "steps": steps_json,
            "failure": run.failure,
            "criteria": success.checks,
            "samples": run.samples.len(),
            "duration_s": run.samples.len().checked_sub(1).map_or(0.0, t),
        });
        outln!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return code;
    }
    let n = steps.len();
    for (k, s) in run.steps.iter().enumerate() {
        let secs = t(s.end) - t(s.start);
        outln!("step {}/{n} {}: ok ({secs:.1} s, samples {}..{})", k + 1, s.step, s.start, s.end);
    }
    if let Some(f) = &run.failure {
        outln!("step {}/{n} {}: FAILED: {}", f.step, f.action, f.reason);
        if f.step < n {
            outln!("steps {}..{n} were not run", f.step + 1);
        }
    }
    outln!("success criteria:");
    for c in &success.checks {
        let when = c.at_sample.map(|k| format!(" (at {:.1} s)", t(k))).unwrap_or_default();
        outln!("  [{}] {}{when}", if c.met { "met" } else { "not met" }, c.criterion);
    }
    let met = success.checks.iter().filter(|c| c.met).count();
    match (&run.failure, success.success) {
        (Some(f), _) => outln!(
            "plan failed at step {} of {n}; {met} of {} criteria met",
            f.step,
            success.checks.len()
        ),
        (None, true) => {
            outln!("task done: {n} steps executed, all {} criteria met", success.checks.len())
        }
        (None, false) => outln!(
            "task not done: {n} steps executed, {met} of {} criteria met",
            success.checks.len()
        ),
    }
    code
}
