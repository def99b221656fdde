//! `pddl-art plan DOMAIN PROBLEM [--optimal | --first] [--time-limit S] [--out PLAN] [--json]`.

use std::path::PathBuf;
use std::time::Instant;

use pddl::Input;
use planner::report::PlanReport;
use planner::search::{Budget, LimitKind, Mode, Outcome, Unsolvable};

use crate::check::{io_error, sources};
use crate::exit;
use crate::files::read;
use crate::output::{errln, out, outln};
use crate::watchdog::{Limits, Phase, Watchdog, limit_exit, print_limit_report};

pub struct PlanArgs {
    pub domain: PathBuf,
    pub problem: PathBuf,
    pub optimal: bool,
    pub first: bool,
    pub time_limit: Option<f64>,
    pub max_expansions: Option<u64>,
    pub memory_limit_mib: u64,
    pub out: Option<PathBuf>,
    pub json: bool,
}

pub fn run(args: PlanArgs) -> u8 {
    let start = Instant::now();
    // One deadline for every phase: the limit counts from the start.
    let deadline = args.time_limit.map(|s| start + std::time::Duration::from_secs_f64(s.max(0.0)));
    let watchdog = Watchdog::start(Limits {
        deadline,
        memory_bytes: Some(args.memory_limit_mib << 20),
        json: args.json,
        optimal: args.optimal,
    });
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
    if !args.json && !analysis.diagnostics.is_empty() {
        let n = analysis.diagnostics.len();
        errln!(
            "note: the input has {} (`pddl-art check` shows them)",
            crate::check::plural(n, "warning")
        );
    }
    let parse_secs = start.elapsed().as_secs_f64();
    watchdog.enter(Phase::Grounding);
    let mut control = || match deadline {
        Some(t) if Instant::now() >= t => Some(LimitKind::Time),
        _ => None,
    };
    let memory = Some(args.memory_limit_mib << 20);
    let task = match planner::ground_with(&analysis.domain, problem, &mut control, memory) {
        Ok(t) => t,
        Err(planner::GroundError::Limit(kind)) => {
            if args.json {
                print_limit_report(kind, Phase::Grounding, args.optimal);
            }
            errln!("error: the {kind:?} limit was reached while grounding (no search was started)");
            return limit_exit(kind);
        }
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
    let budget = Budget {
        max_expansions: args.max_expansions,
        max_memory_bytes: Some(args.memory_limit_mib << 20),
    };
    let mode = match (args.optimal, args.first) {
        (true, _) => Mode::Optimal,
        (false, true) => Mode::SatisficingFirst,
        (false, false) => Mode::Satisficing,
    };
    watchdog.enter(Phase::Search);
    let result = planner::search::search(&task, mode, budget, &mut control);
    watchdog.enter(Phase::Done);
    let search_secs = start.elapsed().as_secs_f64() - parse_secs - ground_secs;
    let code = match &result.outcome {
        Outcome::Plan { .. } => exit::OK,
        Outcome::Trivial => exit::OK,
        Outcome::Unsolvable(Unsolvable::RelaxedUnreachable { .. }) => exit::UNSOLVABLE_RELAXED,
        Outcome::Unsolvable(Unsolvable::Exhausted) => exit::UNSOLVABLE_EXHAUSTED,
        Outcome::Limit(kind) => limit_exit(*kind),
    };
    let report = PlanReport::new(&task, &result, args.optimal);
    let plan_text = report.fd_plan(task.uses_costs);
    if let (Some(text), Some(out)) = (&plan_text, &args.out)
        && let Err(e) = std::fs::write(out, text)
    {
        errln!("error: cannot write `{}`: {e}", out.display());
        return exit::INPUT_IO;
    }
    if args.json {
        let mut value = serde_json::to_value(&report).unwrap_or_default();
        value["time_s"] = serde_json::json!({
            "parse": parse_secs,
            "ground": ground_secs,
            "search": search_secs,
            "total": start.elapsed().as_secs_f64(),
        });
        outln!("{}", serde_json::to_string_pretty(&value).unwrap_or_default());
        return code;
    }
    if let Some(text) = &plan_text {
        out!("{text}");
    }
    if let Some(note) = PlanReport::explanation(&result) {
        let prefix = if matches!(result.outcome, Outcome::Trivial) { "note: " } else { "" };
        errln!("{prefix}{note}");
    }
    code
}
