//! `pddl-art validate DOMAIN PROBLEM PLAN [--json]`.

use std::path::Path;

use pddl::{FileRole, Input, Texts};
use planner::validate::{Failure, validate};

use crate::check::{files_json, io_error, plural, sources};
use crate::exit;
use crate::files::read;
use crate::output::outln;

pub fn run(domain: &Path, problem: &Path, plan: &Path, json: bool) -> u8 {
    let (d, p, pl) = match (read(domain), read(problem), read(plan)) {
        (Ok(d), Ok(p), Ok(pl)) => (d, p, pl),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => return io_error(&e),
    };
    let srcs = sources(&d, Some(&p), Some(&pl));
    let analysis = pddl::analyze(Input { domain: &d.text, problem: Some(&p.text), plan: None });
    let plan_parse = pddl::parse_plan(&pl.text);
    let mut input_errors: Vec<&pddl::Diagnostic> =
        analysis.diagnostics.iter().filter(|x| x.is_error()).collect();
    input_errors.extend(plan_parse.diagnostics.iter().filter(|x| x.is_error()));
    if !input_errors.is_empty() {
        if json {
            let out = serde_json::json!({
                "valid": false,
                "error": "the input has errors",
                "files": files_json(&d, Some(&p)),
                "diagnostics": input_errors,
            });
            outln!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        } else {
            for diag in &input_errors {
                outln!("{}", pddl::render(diag, &srcs));
            }
            let in_plan = input_errors.iter().all(|x| x.location.file == FileRole::Plan);
            let what = if in_plan { "the plan file" } else { "the domain or problem" };
            outln!("cannot validate: {what} has {}", plural(input_errors.len(), "error"));
        }
        return exit::INPUT_ERRORS;
    }
    let Some(problem_ast) = analysis.problem.as_ref() else { return exit::INPUT_ERRORS };
    let texts = Texts { domain: &d.text, problem: &p.text, plan: &pl.text };
    let v = validate(&analysis.domain, problem_ast, &plan_parse.value, texts);
    let n_steps = plan_parse.value.steps.len();
    if json {
        let out = serde_json::json!({
            "valid": v.valid,
            "steps": n_steps,
            "steps_applied": v.steps_applied,
            "cost": v.cost,
            "failure": v.failure,
            "files": { "domain": d.name, "problem": p.name, "plan": pl.name },
            "diagnostics": v.diagnostics,
        });
        outln!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        for diag in &v.diagnostics {
            outln!("{}", pddl::render(diag, &srcs));
        }
        match &v.failure {
            None => outln!(
                "plan valid: {}, cost {}",
                plural(n_steps, "step"),
                pddl::plan::format_number(v.cost)
            ),
            Some(Failure::Malformed) => {
                outln!("plan invalid: it does not fit the domain and problem")
            }
            Some(Failure::Precondition { step, action, .. }) => {
                outln!("plan invalid: step {step} of {n_steps}, `{action}`, is not applicable")
            }
            Some(Failure::Effect { step, .. }) => {
                outln!("plan invalid: step {step} of {n_steps} has effects that cannot be applied")
            }
            Some(Failure::Goal { unsatisfied }) => {
                outln!(
                    "plan invalid: the goal does not hold after the plan ({} unmet)",
                    unsatisfied.len()
                )
            }
        }
    }
    if v.valid { exit::OK } else { exit::PLAN_INVALID }
}
