//! `pddl-art plan DOMAIN PROBLEM [--optimal] [--time-limit S] [--out PLAN] [--json]`.

use std::path::PathBuf;
use std::time::Instant;

use pddl::{CostKind, Input, Plan, PlanStep};
use planner::search::{Budget, LimitKind, Mode, Outcome, Unsolvable};

use crate::check::{io_error, sources};
use crate::exit;
use crate::files::read;
use crate::output::{errln, out, outln};

pub struct PlanArgs {
    pub domain: PathBuf,
    pub problem: PathBuf,
    pub optimal: bool,
    pub time_limit: Option<f64>,
    pub max_expansions: Option<u64>,
    pub memory_limit_mib: u64,
    pub out: Option<PathBuf>,
    pub json: bool,
}

pub fn run(args: PlanArgs) -> u8 {
    let start = Instant::now();
    let d = match read(&args.domain) {
        Ok(f) => f,
        Err(e) => return io_error(&e),
    };
    let p = match read(&args.problem) {
        Ok(f) => f,
        Err(e) => return io_error(&e),
    };
    let analysis = pddl::analyze(Input { domain: &d.text, problem: Some(&p.text), plan: None });
    if analysis.has_errors() {
        let srcs = sources(&d, Some(&p), None);
        for diag in analysis.diagnostics.iter().filter(|x| x.is_error()) {
            errln!("{}", pddl::render(diag, &srcs));
        }
        errln!("error: the input has errors; no plan was searched for (see `pddl-art check`)");
        return exit::INPUT_ERRORS;
    }
    let Some(problem) = analysis.problem.as_ref() else { return exit::INPUT_ERRORS };
    let parse_secs = start.elapsed().as_secs_f64();
    let task = match planner::ground(&analysis.domain, problem) {
        Ok(t) => t,
        Err(e) => {
            let diag = e.to_diagnostic(&d.text, &p.text);
            errln!("{}", pddl::render(&diag, &sources(&d, Some(&p), None)));
            return match e {
                planner::GroundError::TooLarge { .. } => exit::LIMIT_MEMORY,
                _ => exit::INPUT_UNSUPPORTED,
            };
        }
    };
    let ground_secs = start.elapsed().as_secs_f64() - parse_secs;
    let deadline = args.time_limit.map(|s| start + std::time::Duration::from_secs_f64(s.max(0.0)));
    let mut control = || match deadline {
        Some(t) if Instant::now() >= t => Some(LimitKind::Time),
        _ => None,
    };
    let budget = Budget {
        max_expansions: args.max_expansions,
        max_memory_bytes: Some(args.memory_limit_mib << 20),
    };
    let mode = if args.optimal { Mode::Optimal } else { Mode::Satisficing };
    let result = planner::search::search(&task, mode, budget, &mut control);
    let search_secs = start.elapsed().as_secs_f64() - parse_secs - ground_secs;
    let (status, code) = match &result.outcome {
        Outcome::Plan { .. } => ("plan", exit::OK),
        Outcome::Trivial => ("trivial", exit::OK),
        Outcome::Unsolvable(Unsolvable::RelaxedUnreachable { .. }) => {
            ("unsolvable", exit::UNSOLVABLE_RELAXED)
        }
        Outcome::Unsolvable(Unsolvable::Exhausted) => ("unsolvable", exit::UNSOLVABLE_EXHAUSTED),
        Outcome::Limit(LimitKind::Time) => ("limit", exit::LIMIT_TIME),
        Outcome::Limit(LimitKind::Memory) => ("limit", exit::LIMIT_MEMORY),
        Outcome::Limit(LimitKind::Nodes) => ("limit", exit::LIMIT_NODES),
        Outcome::Limit(LimitKind::Cancelled) => ("limit", exit::LIMIT_CANCELLED),
    };
    let ops: &[u32] = match &result.outcome {
        Outcome::Plan { ops, .. } => ops,
        _ => &[],
    };
    let plan = Plan {
        steps: ops
            .iter()
            .map(|&o| {
                let op = &task.ops[o as usize];
                PlanStep {
                    action: pddl::Name::new(
                        task.actions[op.action as usize].as_str(),
                        pddl::Span::default(),
                    ),
                    args: op
                        .args
                        .iter()
                        .map(|&a| {
                            pddl::Name::new(
                                task.objects[a as usize].as_str(),
                                pddl::Span::default(),
                            )
                        })
                        .collect(),
                    span: pddl::Span::default(),
                }
            })
            .collect(),
        stated_cost: None,
    };
    let cost: u64 = ops.iter().map(|&o| u64::from(task.ops[o as usize].cost)).sum();
    let kind = if task.uses_costs { CostKind::General } else { CostKind::Unit };
    let has_plan = matches!(result.outcome, Outcome::Plan { .. } | Outcome::Trivial);
    let plan_text = plan.to_fd_format(cost as f64, kind);
    if let (true, Some(out)) = (has_plan, &args.out)
        && let Err(e) = std::fs::write(out, &plan_text)
    {
        errln!("error: cannot write `{}`: {e}", out.display());
        return exit::INPUT_IO;
    }
    if args.json {
        let reason = match &result.outcome {
            Outcome::Unsolvable(u) => serde_json::to_value(u).unwrap_or_default(),
            Outcome::Limit(l) => serde_json::to_value(l).unwrap_or_default(),
            Outcome::Trivial => serde_json::json!("the goal already holds in the initial state"),
            Outcome::Plan { .. } => serde_json::Value::Null,
        };
        let steps: Vec<String> = plan.steps.iter().map(pddl::plan::step_text).collect();
        let out = serde_json::json!({
            "status": status,
            "reason": reason,
            "plan": if has_plan { serde_json::json!(steps) } else { serde_json::Value::Null },
            "length": if has_plan { serde_json::json!(steps.len()) } else { serde_json::Value::Null },
            "cost": if has_plan { serde_json::json!(cost) } else { serde_json::Value::Null },
            "optimal": args.optimal,
            "search": result.stats,
            "ground": task.stats,
            "time_s": { "parse": parse_secs, "ground": ground_secs, "search": search_secs, "total": start.elapsed().as_secs_f64() },
        });
        outln!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return code;
    }
    match &result.outcome {
        Outcome::Plan { .. } => out!("{plan_text}"),
        Outcome::Trivial => {
            out!("{plan_text}");
            errln!("note: the goal already holds in the initial state: the plan is empty");
        }
        Outcome::Unsolvable(Unsolvable::RelaxedUnreachable { facts }) => {
            errln!("unsolvable: the goal cannot be reached even ignoring delete effects");
            if !facts.is_empty() {
                errln!("  unreachable goal facts: {}", facts.join(" "));
            }
        }
        Outcome::Unsolvable(Unsolvable::Exhausted) => {
            errln!(
                "unsolvable: the search explored all {} reachable states",
                result.stats.registered
            );
        }
        Outcome::Limit(l) => {
            let what = match l {
                LimitKind::Time => "time limit",
                LimitKind::Memory => "memory limit",
                LimitKind::Nodes => "expansion limit",
                LimitKind::Cancelled => "cancellation",
            };
            errln!(
                "no plan: the search stopped at the {what} after {} expansions",
                result.stats.expanded
            );
        }
    }
    code
}
