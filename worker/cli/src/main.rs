//! `pddl-art`: the native worker. Checks PDDL, plans, validates plans, and benchmarks the
//! planner; all file reading and printing happens here, the engine crates take values.

mod bench;
mod check;
mod demos;
mod edge;
mod evaluation;
mod exit;
mod files;
mod output;
mod output_dir;
mod plan;
mod render_frame;
mod run_cmd;
mod segments;
mod sim_inputs;
mod status;
mod tasks;
mod validate;
mod vlm;
mod watchdog;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

const ABOUT: &str = "Check PDDL with precise diagnostics, find plans, validate plans.";

const LONG_ABOUT: &str = "\
pddl-art checks PDDL domains and problems (every error with its line, column, a caret and a \
hint), finds plans with its own planner (greedy best-first search with FF, or A* with LM-cut \
for optimal plans), and validates plans step by step.

Examples:
  pddl-art check domain.pddl problem.pddl
  pddl-art plan domain.pddl problem.pddl --out plan.txt
  pddl-art plan domain.pddl problem.pddl --optimal --time-limit 60 --json
  pddl-art validate domain.pddl problem.pddl plan.txt";

#[derive(Parser)]
#[command(name = "pddl-art", version, about = ABOUT, long_about = LONG_ABOUT, after_help = exit::TABLE)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a domain, and a problem against it, and print every diagnostic.
    #[command(after_help = exit::TABLE)]
    Check {
        /// The domain file (it may also hold the problem).
        domain: PathBuf,
        /// The problem file.
        problem: Option<PathBuf>,
        /// Print the diagnostics as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Find a plan and print it in Fast Downward's format.
    #[command(after_help = exit::TABLE)]
    Plan {
        /// The domain file.
        domain: PathBuf,
        /// The problem file.
        problem: PathBuf,
        /// Find a cheapest plan (A* with LM-cut) instead of any plan, fast.
        #[arg(long)]
        optimal: bool,
        /// Return the first plan found (as Fast Downward's lama-first), less its loops,
        /// detours and redundant steps, without searching further.
        #[arg(long, conflicts_with = "optimal")]
        first: bool,
        /// Stop after this many seconds (exit code 30).
        #[arg(long, value_name = "S")]
        time_limit: Option<f64>,
        /// Stop after this many expansions (exit code 32).
        #[arg(long, value_name = "N")]
        max_expansions: Option<u64>,
        /// Search memory budget in MiB (exit code 31).
        #[arg(long, value_name = "MIB", default_value_t = 4096)]
        memory_limit: u64,
        /// Also write the plan to this file.
        #[arg(long, value_name = "PLAN")]
        out: Option<PathBuf>,
        /// Print a JSON object (status, plan, length, cost, statistics) instead.
        #[arg(long)]
        json: bool,
    },
    /// Validate a plan: simulate it and report the first failing step or unmet goal.
    #[command(after_help = exit::TABLE)]
    Validate {
        /// The domain file.
        domain: PathBuf,
        /// The problem file.
        problem: PathBuf,
        /// The plan, in Fast Downward's format.
        plan: PathBuf,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print a domain and/or problem in canonical form (standard PDDL that Fast Downward and
    /// VAL read unchanged).
    #[command(after_help = exit::TABLE)]
    Fmt {
        /// The file (a domain, a problem, or both).
        file: PathBuf,
    },
    /// Run the planner on a benchmark set and compare with Fast Downward.
    #[command(after_help = bench::AFTER_HELP)]
    Bench(bench::BenchArgs),
    /// List the built-in tasks (id, domain, difficulty, plan lengths, objects).
    #[command(after_help = exit::TABLE)]
    Tasks {
        /// Print a JSON list (id, name, domain, objects, plan_length, ...).
        #[arg(long)]
        json: bool,
    },
    /// Record or check demonstrations.
    #[command(after_help = exit::TABLE)]
    Demo(demos::DemoArgs),
    /// Execute a plan in a task's simulation: per-step results and the success criteria.
    #[command(after_help = exit::TABLE)]
    Exec {
        /// The task id (see `pddl-art tasks`).
        task: String,
        /// The plan, in Fast Downward's format (`(action arg ...)` per line).
        plan: PathBuf,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Render a picture: state K of a task's expert execution (30 per second, 0 = the
    /// initial state), or frame K of a demo folder or zip.
    #[command(after_help = exit::TABLE)]
    Render {
        /// A task id, or a demo folder or zip.
        source: String,
        /// Which state (task) or frame (demo).
        #[arg(long, value_name = "K", default_value_t = 0)]
        frame: usize,
        /// The PNG to write.
        #[arg(long, value_name = "PNG")]
        out: PathBuf,
    },
    /// Find each executed plan step's segment of a demo by subsequence DTW.
    #[command(after_help = exit::TABLE)]
    Match {
        /// The demo folder or zip.
        demo: PathBuf,
        /// The task whose simulation executes the plan.
        task: String,
        /// The plan, in Fast Downward's format.
        plan: PathBuf,
        /// Print the segments as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run PDDL-ART on a task or a demo: generate PDDL, check and correct it, and write the
    /// final files, the plan and the run record.
    #[command(after_help = exit::TABLE)]
    Run(run_cmd::RunArgs),
    /// Talk to a vision-language model through the proxy or an OpenAI-compatible server.
    #[command(after_help = vlm::AFTER_HELP)]
    Vlm(vlm::VlmArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { exit::USAGE } else { exit::OK };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let code = match cli.command {
        Command::Check { domain, problem, json } => check::run(&domain, problem.as_deref(), json),
        Command::Plan {
            domain,
            problem,
            optimal,
            first,
            time_limit,
            max_expansions,
            memory_limit,
            out,
            json,
        } => plan::run(plan::PlanArgs {
            domain,
            problem,
            optimal,
            first,
            time_limit,
            max_expansions,
            memory_limit_mib: memory_limit,
            out,
            json,
        }),
        Command::Validate { domain, problem, plan, json } => {
            validate::run(&domain, &problem, &plan, json)
        }
        Command::Fmt { file } => check::fmt(&file),
        Command::Bench(args) => bench::run(args),
        Command::Tasks { json } => tasks::list(json),
        Command::Demo(args) => demos::run(args),
        Command::Exec { task, plan, json } => tasks::exec(&task, &plan, json),
        Command::Render { source, frame, out } => render_frame::run(&source, frame, &out),
        Command::Match { demo, task, plan, json } => segments::run(&demo, &task, &plan, json),
        Command::Run(args) => run_cmd::run(args),
        Command::Vlm(args) => vlm::run(args),
    };
    ExitCode::from(code)
}
