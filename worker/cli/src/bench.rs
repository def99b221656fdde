//! `pddl-art bench`: the planner on a benchmark set, side by side with Fast Downward when it
//! is installed, and the parser's throughput.
//!
//! Each instance runs as its own `pddl-art plan` process, so wall times include process
//! start-up as Fast Downward's do; with `--fd` both planners run in the same invocation,
//! interleaved, and the ratios compare like with like.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use pddl::Input;

use crate::exit;
use crate::output::{errln, outln};

pub const AFTER_HELP: &str = "\
Examples:
  pddl-art bench ../shared/benchmarks/instances.tsv
  pddl-art bench ../shared/benchmarks/instances.tsv --optimal --time-limit 60
  pddl-art bench ../shared/benchmarks/instances.tsv \\
      --fd venv/lib/python3.11/site-packages/up_fast_downward/downward/fast-downward.py \\
      --fd-python venv/bin/python --runs 3
  pddl-art bench --parse ../shared/benchmarks

INSTANCES is a TSV file of `domain<TAB>domain-file<TAB>problem-file` lines (paths relative to
the file; `#` lines are comments), as ../shared/benchmarks/instances.tsv.";

#[derive(clap::Args)]
pub struct BenchArgs {
    /// The instance list (TSV: domain, domain file, problem file).
    #[arg(required_unless_present_any = ["parse", "tasks"])]
    instances: Option<PathBuf>,
    /// Optimal planning (A* with LM-cut; Fast Downward: astar(lmcut())).
    #[arg(long)]
    optimal: bool,
    /// Satisficing: pddl-art returns its first plan (`plan --first`), as lama-first does,
    /// less its loops, detours and redundant steps, without searching further.
    #[arg(long, conflicts_with = "optimal")]
    first: bool,
    /// Per-run time limit in seconds.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    time_limit: f64,
    /// Fast Downward's `fast-downward.py`, to run it on every instance too.
    #[arg(long, value_name = "PATH")]
    fd: Option<PathBuf>,
    /// The Python that runs Fast Downward.
    #[arg(long, value_name = "PYTHON", default_value = "python3")]
    fd_python: PathBuf,
    /// VAL's `Validate`, to check every plan with VAL as well.
    #[arg(long, value_name = "PATH")]
    val: Option<PathBuf>,
    /// Runs per instance and planner; medians are reported.
    #[arg(long, value_name = "N", default_value_t = 1)]
    runs: usize,
    /// Also write the table as CSV here.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Measure parser throughput on every `.pddl` file under this folder instead.
    #[arg(long, value_name = "FOLDER", conflicts_with = "instances")]
    parse: Option<PathBuf>,
    /// Evaluate PDDL-ART and the baselines on these built-in tasks instead (`all`: the
    /// paper's six; `extra`: five more in the same scenes; or ids separated by commas): the
    /// paper's Table II (F, T, C per task and method).
    #[arg(long, value_name = "TASKS", conflicts_with_all = ["instances", "parse"])]
    tasks: Option<String>,
    /// With --tasks: the methods (`all`, or vlm-plan, vlm-plan-cot, nl2plan, zero-shot,
    /// stage1, pddl-art; methods the provider cannot answer are `n/a`).
    #[arg(long, value_name = "METHODS", default_value = "all")]
    methods: String,
    /// With --tasks: trials per task and method (trial k uses a demo recorded with seed k).
    #[arg(long, value_name = "N", default_value_t = 10)]
    trials: usize,
    /// With --tasks: who answers (`builtin`, a model through the proxy, ...; see `pddl-art run`).
    #[arg(long, value_name = "P", default_value = "builtin")]
    provider: String,
    /// With --tasks: the API root for model providers.
    #[arg(long, value_name = "URL")]
    base_url: Option<String>,
    /// With --tasks: also write results.md, results.csv and results.json here.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// With --tasks: trials run at a time.
    #[arg(long, value_name = "J", default_value_t = 2)]
    jobs: usize,
    /// With --tasks: record each trial's demonstration, and judge its plans, in the task's
    /// scene with the free objects placed elsewhere (seeded by the trial number).
    #[arg(long)]
    perturbed: bool,
    /// With --tasks: correction rounds per check.
    #[arg(long, value_name = "N", default_value_t = 1)]
    rounds: usize,
}

pub fn run(args: BenchArgs) -> u8 {
    if let Some(tasks) = &args.tasks {
        return crate::evaluation::run(&crate::evaluation::EvalArgs {
            tasks: tasks.clone(),
            methods: args.methods.clone(),
            trials: args.trials,
            provider: args.provider.clone(),
            base_url: args.base_url.clone(),
            out: args.out.clone(),
            jobs: args.jobs,
            rounds: args.rounds,
            perturbed: args.perturbed,
        });
    }
    if let Some(folder) = &args.parse {
        return bench_parse(folder);
    }
    let Some(list) = &args.instances else { return exit::USAGE };
    let text = match std::fs::read_to_string(list) {
        Ok(t) => t,
        Err(e) => {
            errln!("error: cannot read `{}`: {e}", list.display());
            return exit::INPUT_IO;
        }
    };
    let base = list.parent().unwrap_or(Path::new("."));
    let instances: Vec<(String, PathBuf, PathBuf)> = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .filter_map(|l| {
            let cols: Vec<&str> = l.split('\t').collect();
            (cols.len() >= 3).then(|| (cols[0].to_string(), base.join(cols[1]), base.join(cols[2])))
        })
        .collect();
    if instances.is_empty() {
        errln!("error: `{}` lists no instances", list.display());
        return exit::INPUT_ERRORS;
    }
    let me = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            errln!("error: cannot find the pddl-art executable: {e}");
            return exit::INTERNAL;
        }
    };
    let tmp = std::env::temp_dir().join(format!("pddl-art-bench-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&tmp) {
        errln!("error: cannot create `{}`: {e}", tmp.display());
        return exit::INPUT_IO;
    }
    let mode = match (args.optimal, args.first) {
        (true, _) => "optimal: A* with LM-cut",
        (false, true) => "satisficing, first plan",
        (false, false) => "satisficing, first plan made shorter",
    };
    let fd_config = if args.optimal { "astar(lmcut())" } else { "lama-first" };
    outln!(
        "# pddl-art bench: {} instances, {mode}, {} run(s) each, {} s limit",
        instances.len(),
        args.runs,
        args.time_limit
    );
    if args.fd.is_some() {
        outln!("# Fast Downward: {fd_config}, same machine, interleaved with pddl-art");
    }
    outln!();
    outln!(
        "| instance | solved | length | wall s | search s | valid | FD solved | FD length | FD wall s | FD search s | wall ratio |"
    );
    outln!("|---|---|---|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    // (plans compared with VAL, agreements, invalid ones among them)
    let mut agreement = (0usize, 0usize, 0usize);
    for (i, (_, domain, problem)) in instances.iter().enumerate() {
        let name = problem.strip_prefix(base).unwrap_or(problem).display().to_string();
        let mut ours = Vec::new();
        let mut fd = Vec::new();
        for _ in 0..args.runs {
            ours.push(run_ours(&me, domain, problem, &args));
            if let Some(fd_path) = &args.fd {
                fd.push(run_fd(
                    &args.fd_python,
                    fd_path,
                    domain,
                    problem,
                    &args,
                    &tmp.join(format!("fd{i}")),
                ));
            }
        }
        let o = median_run(ours);
        let f = (!fd.is_empty()).then(|| median_run(fd));
        let valid = match &o.plan {
            Some(plan) => Some(check_plan(domain, problem, plan, args.val.as_deref(), &tmp)),
            None => None,
        };
        // With VAL at hand, also compare verdicts on broken variants of the plans found.
        if let Some(val) = args.val.as_deref() {
            let plans = o.plan.iter().chain(f.as_ref().and_then(|f| f.plan.as_ref()));
            for plan in plans {
                for variant in variants(plan) {
                    let (ours, theirs) = check_plan(domain, problem, &variant, Some(val), &tmp);
                    agreement.0 += 1;
                    agreement.1 += usize::from(Some(ours) == theirs);
                    agreement.2 += usize::from(!ours);
                    if Some(ours) != theirs {
                        errln!("validator disagrees with VAL on {name}:\n{variant}");
                    }
                }
            }
        }
        let row = Row { name, ours: o, fd: f, valid };
        outln!("{}", row.markdown());
        rows.push(row);
    }
    let _ = std::fs::remove_dir_all(&tmp);
    summary(&rows, args.optimal);
    if agreement.0 > 0 {
        outln!(
            "validator vs VAL: same verdict on {}/{} plans ({} of them invalid: steps dropped, swapped or cut)",
            agreement.1,
            agreement.0,
            agreement.2
        );
    }
    if let Some(path) = &args.csv {
        let mut csv = String::from(
            "instance,solved,length,wall_s,search_s,valid,fd_solved,fd_length,fd_wall_s,fd_search_s\n",
        );
        for r in &rows {
            csv.push_str(&r.csv());
        }
        if let Err(e) = std::fs::write(path, csv) {
            errln!("error: cannot write `{}`: {e}", path.display());
            return exit::INPUT_IO;
        }
    }
    exit::OK
}

/// One planner run.
#[derive(Clone, Debug, Default)]
struct RunResult {
    solved: bool,
    length: Option<usize>,
    wall_s: f64,
    search_s: Option<f64>,
    plan: Option<String>,
}

struct Row {
    name: String,
    ours: RunResult,
    fd: Option<RunResult>,
    /// (our validator, VAL if used)
    valid: Option<(bool, Option<bool>)>,
}

fn fmt_opt<T: std::fmt::Display>(x: Option<T>) -> String {
    x.map_or_else(|| "-".to_string(), |v| v.to_string())
}

impl Row {
    fn markdown(&self) -> String {
        let o = &self.ours;
        let valid = match self.valid {
            None => "-".to_string(),
            Some((ours, None)) => if ours { "yes" } else { "NO" }.to_string(),
            Some((ours, Some(val))) => format!(
                "{} / VAL {}",
                if ours { "yes" } else { "NO" },
                if val { "yes" } else { "NO" }
            ),
        };
        let (fs, fl, fw, fss, ratio) = match &self.fd {
            None => ("-".into(), "-".into(), "-".into(), "-".into(), "-".into()),
            Some(f) => (
                yes_no(f.solved),
                fmt_opt(f.length),
                format!("{:.3}", f.wall_s),
                f.search_s.map_or("-".into(), |s| format!("{s:.4}")),
                format!("{:.3}", o.wall_s / f.wall_s.max(1e-9)),
            ),
        };
        format!(
            "| {} | {} | {} | {:.3} | {} | {valid} | {fs} | {fl} | {fw} | {fss} | {ratio} |",
            self.name,
            yes_no(o.solved),
            fmt_opt(o.length),
            o.wall_s,
            o.search_s.map_or("-".into(), |s| format!("{s:.4}")),
        )
    }

    fn csv(&self) -> String {
        let o = &self.ours;
        let f = self.fd.clone().unwrap_or_default();
        format!(
            "{},{},{},{:.4},{},{},{},{},{:.4},{}\n",
            self.name,
            u8::from(o.solved),
            fmt_opt(o.length),
            o.wall_s,
            fmt_opt(o.search_s),
            self.valid.map_or("-".into(), |(v, _)| u8::from(v).to_string()),
            if self.fd.is_some() { u8::from(f.solved).to_string() } else { "-".into() },
            fmt_opt(f.length),
            f.wall_s,
            fmt_opt(f.search_s),
        )
    }
}

fn yes_no(b: bool) -> String {
    if b { "yes" } else { "no" }.to_string()
}

/// The run with the median wall time (solved runs first).
fn median_run(mut runs: Vec<RunResult>) -> RunResult {
    runs.sort_by(|a, b| b.solved.cmp(&a.solved).then(a.wall_s.total_cmp(&b.wall_s)));
    let n_solved = runs.iter().filter(|r| r.solved).count().max(1);
    runs.swap_remove((n_solved - 1) / 2)
}

fn run_ours(me: &Path, domain: &Path, problem: &Path, args: &BenchArgs) -> RunResult {
    let mut cmd = Command::new(me);
    cmd.arg("plan")
        .arg(domain)
        .arg(problem)
        .arg("--json")
        .arg("--time-limit")
        .arg(args.time_limit.to_string());
    if args.optimal {
        cmd.arg("--optimal");
    }
    if args.first {
        cmd.arg("--first");
    }
    let start = Instant::now();
    let out = cmd.output();
    let wall_s = start.elapsed().as_secs_f64();
    let Ok(out) = out else { return RunResult { wall_s, ..RunResult::default() } };
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_default();
    let solved = matches!(json["status"].as_str(), Some("plan" | "trivial"));
    let steps: Option<Vec<String>> = json["plan"]
        .as_array()
        .map(|a| a.iter().filter_map(|s| s.as_str().map(str::to_string)).collect());
    RunResult {
        solved,
        length: json["length"].as_u64().map(|l| l as usize),
        wall_s,
        search_s: json["time_s"]["search"].as_f64(),
        plan: steps.map(|s| s.join("\n") + "\n"),
    }
}

fn run_fd(
    python: &Path,
    fd: &Path,
    domain: &Path,
    problem: &Path,
    args: &BenchArgs,
    dir: &Path,
) -> RunResult {
    let _ = std::fs::create_dir_all(dir);
    let mut cmd = Command::new(python);
    cmd.current_dir(dir)
        .arg(abs(fd))
        .arg("--overall-time-limit")
        .arg(format!("{}s", args.time_limit.ceil()));
    if args.optimal {
        cmd.arg(abs(domain)).arg(abs(problem)).arg("--search").arg("astar(lmcut())");
    } else {
        cmd.arg("--alias").arg("lama-first").arg(abs(domain)).arg(abs(problem));
    }
    let start = Instant::now();
    let out = cmd.output();
    let wall_s = start.elapsed().as_secs_f64();
    let Ok(out) = out else { return RunResult { wall_s, ..RunResult::default() } };
    let log = String::from_utf8_lossy(&out.stdout);
    let length = log.lines().find_map(|l| {
        l.split("Plan length: ").nth(1)?.split_whitespace().next()?.parse::<usize>().ok()
    });
    let search_s = log.lines().find_map(|l| {
        l.split("Search time: ").nth(1)?.trim_end_matches('s').trim().parse::<f64>().ok()
    });
    let plan = std::fs::read_to_string(dir.join("sas_plan")).ok();
    let _ = std::fs::remove_file(dir.join("sas_plan"));
    RunResult {
        solved: out.status.code() == Some(0) && length.is_some(),
        length,
        wall_s,
        search_s,
        plan,
    }
}

fn abs(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Our validator's verdict, and VAL's if it is given.
fn check_plan(
    domain: &Path,
    problem: &Path,
    plan: &str,
    val: Option<&Path>,
    tmp: &Path,
) -> (bool, Option<bool>) {
    let (Ok(d), Ok(p)) = (std::fs::read_to_string(domain), std::fs::read_to_string(problem)) else {
        return (false, None);
    };
    let analysis = pddl::analyze(Input { domain: &d, problem: Some(&p), plan: None });
    let parsed = pddl::parse_plan(plan);
    let ours = match &analysis.problem {
        Some(prob) if !analysis.has_errors() && !parsed.has_errors() => {
            let texts = pddl::Texts { domain: &d, problem: &p, plan };
            planner::validate::validate(&analysis.domain, prob, &parsed.value, texts).valid
        }
        _ => false,
    };
    let val_verdict = val.map(|v| {
        let file = tmp.join("plan.txt");
        if std::fs::write(&file, plan).is_err() {
            return false;
        }
        Command::new(v)
            .arg(domain)
            .arg(problem)
            .arg(&file)
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).contains("Plan valid"))
            .unwrap_or(false)
    });
    (ours, val_verdict)
}

/// The plan itself and broken variants of it: one step dropped (at several places), two
/// neighbouring steps swapped, the second half cut off.
fn variants(plan: &str) -> Vec<String> {
    let steps: Vec<&str> = plan.lines().map(str::trim).filter(|l| l.starts_with('(')).collect();
    let n = steps.len();
    let join = |s: &[&str]| s.iter().map(|l| format!("{l}\n")).collect::<String>();
    let mut out = vec![join(&steps)];
    if n == 0 {
        return out;
    }
    let mut drops: Vec<usize> = vec![0, n / 3, n / 2, (2 * n) / 3, n - 1];
    drops.dedup();
    for k in drops {
        let mut v = steps.clone();
        v.remove(k);
        out.push(join(&v));
    }
    if n >= 2 {
        let mut v = steps.clone();
        v.swap(n / 2 - 1, n / 2);
        out.push(join(&v));
        out.push(join(&steps[..n / 2]));
    }
    out
}

fn median(mut xs: Vec<f64>) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    Some(if n % 2 == 1 { xs[n / 2] } else { (xs[n / 2 - 1] + xs[n / 2]) / 2.0 })
}

fn summary(rows: &[Row], optimal: bool) {
    let n = rows.len();
    let solved = rows.iter().filter(|r| r.ours.solved).count();
    let valid = rows.iter().filter(|r| r.valid.is_some_and(|(v, _)| v)).count();
    let total_len: usize = rows.iter().filter_map(|r| r.ours.length).sum();
    let wall = median(rows.iter().map(|r| r.ours.wall_s).collect());
    // Unsolved runs count as infinitely slow for the median search time.
    let search = median(
        rows.iter()
            .map(|r| {
                if r.ours.solved { r.ours.search_s.unwrap_or(f64::INFINITY) } else { f64::INFINITY }
            })
            .collect(),
    );
    outln!();
    outln!(
        "pddl-art: solved {solved}/{n}, valid plans {valid}/{solved}, total length {total_len}, median wall {:.3} s, median search {:.4} s",
        wall.unwrap_or(0.0),
        search.unwrap_or(0.0)
    );
    let fd_rows: Vec<&Row> = rows.iter().filter(|r| r.fd.is_some()).collect();
    if fd_rows.is_empty() {
        return;
    }
    let fd = |r: &Row| r.fd.clone().unwrap_or_default();
    let fd_solved = fd_rows.iter().filter(|r| fd(r).solved).count();
    let fd_len: usize = fd_rows.iter().filter_map(|r| fd(r).length).sum();
    let fd_wall = median(fd_rows.iter().map(|r| fd(r).wall_s).collect());
    let fd_search =
        median(
            fd_rows
                .iter()
                .map(|r| {
                    if fd(r).solved {
                        fd(r).search_s.unwrap_or(f64::INFINITY)
                    } else {
                        f64::INFINITY
                    }
                })
                .collect(),
        );
    let ratios = median(fd_rows.iter().map(|r| r.ours.wall_s / fd(r).wall_s.max(1e-9)).collect());
    outln!(
        "Fast Downward: solved {fd_solved}/{n}, total length {fd_len}, median wall {:.3} s, median search {:.4} s",
        fd_wall.unwrap_or(0.0),
        fd_search.unwrap_or(0.0)
    );
    outln!(
        "median wall ratio pddl-art / FD: {:.3} (ratio of medians {:.3}); median search ratio {:.3}",
        ratios.unwrap_or(0.0),
        wall.unwrap_or(0.0) / fd_wall.unwrap_or(1.0).max(1e-9),
        search.unwrap_or(0.0) / fd_search.unwrap_or(1.0).max(1e-9)
    );
    // Per instance, over the instances either solved: search-time ratio pddl-art / FD, an
    // instance only pddl-art solved counting as 0 and one only FD solved as infinite.
    // Times under 0.1 ms count as 0.1 ms on both sides (FD prints whole microseconds).
    let search_of = |r: &RunResult| r.search_s.unwrap_or(f64::INFINITY).max(1e-4);
    let per_instance = median(
        fd_rows
            .iter()
            .filter_map(|r| match (r.ours.solved, fd(r).solved) {
                (true, true) => Some(search_of(&r.ours) / search_of(&fd(r))),
                (true, false) => Some(0.0),
                (false, true) => Some(f64::INFINITY),
                (false, false) => None,
            })
            .collect(),
    );
    let both: Vec<&&Row> = fd_rows.iter().filter(|r| r.ours.solved && fd(r).solved).collect();
    let (len_ours, len_fd): (usize, usize) = both
        .iter()
        .map(|r| (r.ours.length.unwrap_or(0), fd(r).length.unwrap_or(0)))
        .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    outln!(
        "per instance (either solved): median search ratio pddl-art / FD {:.3}; on the {} both solved, total length {len_ours} vs FD {len_fd}",
        per_instance.unwrap_or(f64::NAN),
        both.len()
    );
    if optimal {
        let both: Vec<&&Row> = fd_rows.iter().filter(|r| r.ours.solved && fd(r).solved).collect();
        let equal = both.iter().filter(|r| r.ours.length == fd(r).length).count();
        outln!(
            "plan lengths equal to Fast Downward's on {equal}/{} instances both solved",
            both.len()
        );
    }
}

fn bench_parse(folder: &Path) -> u8 {
    let mut files = Vec::new();
    collect_pddl(folder, &mut files);
    files.sort();
    let mut problems = Vec::new();
    let mut domains = Vec::new();
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else { continue };
        let head: String = text.chars().take(400).collect::<String>().to_ascii_lowercase();
        if head.contains("(domain") {
            domains.push(text);
        } else {
            problems.push(text);
        }
    }
    let bytes: usize = problems.iter().map(String::len).sum();
    if bytes == 0 {
        errln!("error: no problem files under `{}`", folder.display());
        return exit::INPUT_ERRORS;
    }
    // The problems, concatenated into one text of many `(define (problem ...))` forms.
    let all = problems.join("\n");
    let mut rounds = 0usize;
    let mut defs = 0usize;
    let mut parse_secs = 0.0;
    let mut drop_secs = 0.0;
    let wall = Instant::now();
    while wall.elapsed().as_secs_f64() < 2.0 || rounds < 3 {
        let t = Instant::now();
        let parsed = pddl::parse_pddl_all(&all, pddl::FileRole::Problem);
        parse_secs += t.elapsed().as_secs_f64();
        defs = parsed.value.len();
        let t = Instant::now();
        drop(parsed);
        drop_secs += t.elapsed().as_secs_f64();
        rounds += 1;
    }
    let mb = (all.len() * rounds) as f64 / 1e6;
    outln!(
        "parse: {} problem files ({} definitions), {:.1} MB concatenated, {rounds} rounds: {:.0} MB/s parsing, {:.0} MB/s parsing and freeing the trees",
        problems.len(),
        defs,
        all.len() as f64 / 1e6,
        mb / parse_secs,
        mb / (parse_secs + drop_secs)
    );
    let start = Instant::now();
    let mut n_checked = 0;
    for d in &domains {
        let a = pddl::analyze(Input { domain: d, problem: None, plan: None });
        n_checked += usize::from(!a.has_errors());
    }
    outln!(
        "check: {n_checked}/{} domains without errors in {:.3} s",
        domains.len(),
        start.elapsed().as_secs_f64()
    );
    exit::OK
}

fn collect_pddl(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            collect_pddl(&p, out);
        } else if p.extension().is_some_and(|x| x == "pddl") {
            out.push(p);
        }
    }
}
