//! `pddl-art match DEMO TASK PLAN [--json]`: executes the plan in the task's simulation and
//! finds each executed step's segment of the demo by subsequence DTW on the end-effector
//! trajectory relative to the step's object (the paper's equation (1)).

use std::path::Path;

use demo::align::{align, boundary_error_s};

use crate::exit;
use crate::output::{errln, outln};
use crate::sim_inputs;

/// `pddl-art match`.
pub fn run(demo_path: &Path, task_id: &str, plan_path: &Path, json: bool) -> u8 {
    let demo::DemoFile { demo, annotations } = match sim_inputs::demo(demo_path) {
        Ok(d) => d,
        Err(code) => return code,
    };
    let (task, steps, graded) = match sim_inputs::execute(task_id, plan_path) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let run = graded.execution;
    if run.steps.is_empty() {
        match &run.failure {
            Some(f) => outln!("nothing to match: {f}"),
            None => outln!("nothing to match: the plan is empty"),
        }
        return if run.failure.is_some() { exit::STEP_FAILED } else { exit::USAGE };
    }
    let segments = match align(&demo, &task.scenario.scene, &run, &dtw::Weights::default()) {
        Ok(s) => s,
        Err(e) => {
            errln!("error: cannot match: {e}");
            return exit::DEMO_INVALID;
        }
    };
    // A recorded demo knows where its steps really are: compare when the steps agree.
    let truth: Vec<Option<[usize; 2]>> = segments
        .iter()
        .enumerate()
        .map(|(k, s)| {
            annotations.steps.get(k).filter(|t| t.step == s.step).map(|t| [t.start, t.end])
        })
        .collect();
    if json {
        let list: Vec<serde_json::Value> = segments
            .iter()
            .zip(&truth)
            .map(|(s, t)| {
                let mut v = serde_json::to_value(s).unwrap_or_default();
                if let (Some(t), Some(obj)) = (t, v.as_object_mut()) {
                    obj.insert("annotated".into(), serde_json::json!(t));
                    obj.insert(
                        "boundary_error_s".into(),
                        serde_json::json!(boundary_error_s(&demo, s.demo, *t)),
                    );
                }
                v
            })
            .collect();
        let out = serde_json::json!({
            "demo": demo_path.display().to_string(),
            "task": task.id(),
            "segments": list,
            "failure": run.failure,
        });
        outln!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        let n = steps.len();
        for (k, (s, t)) in segments.iter().zip(&truth).enumerate() {
            let frame = s.frame.as_deref().map_or("world".to_string(), |o| format!("`{o}`"));
            let mut line = format!(
                "step {}/{n} {}: demo samples {}..{} ({:.2}..{:.2} s), cost {:.4} per sample, relative to {frame}",
                k + 1,
                s.step,
                s.demo[0],
                s.demo[1],
                s.demo_t_s[0],
                s.demo_t_s[1],
                s.cost_per_sample
            );
            if let Some(t) = t {
                line += &format!(
                    "; annotated {}..{} (off by {:.2} s)",
                    t[0],
                    t[1],
                    boundary_error_s(&demo, s.demo, *t)
                );
            }
            outln!("{line}");
        }
        if let Some(f) = &run.failure {
            outln!("not matched: {f}");
        }
    }
    if run.failure.is_some() { exit::STEP_FAILED } else { exit::OK }
}
