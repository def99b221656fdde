//! `pddl-art run TASK|DEMO --provider P [--method M] [--start-from DOMAIN PROBLEM] --out DIR`:
//! one PDDL-ART run with live progress; writes `domain.pddl`, `problem.pddl`, `plan` and the
//! run record `run.json` to DIR (and, for a built-in task with `--write-demo`, the demo it
//! recorded, frames rendered).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use engine::{Progress, ProviderSpec, Renderer, RunRequest, Source};
use pipeline::{CancelToken, Config, Event, NoPause, PddlPair};

use crate::edge;
use crate::exit;
use crate::files::read;
use crate::output::{errln, outln};
use crate::sim_inputs;
use crate::status::Status;

/// `pddl-art run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// A built-in task id (a demo is recorded with --seed), or a demo folder or zip.
    source: String,
    /// Who answers: `builtin` (offline, from the demo's data: it finds the demonstrated
    /// steps itself with the action library), `oracle` (offline, reads the demo's annotated
    /// steps, grading data: an upper bound, labelled so), `builtin-mistakes` (`builtin`
    /// with seeded VLM-typical mistakes in its drafts that it repairs from the pipeline's
    /// feedback; seeded by --seed), `replay:RUN.json` (the
    /// replies of a recorded run), or a model through the proxy, e.g. `openai/gpt-4o`,
    /// `anthropic/claude-sonnet-4-5` (with --base-url: any OpenAI-compatible server).
    #[arg(long, value_name = "P", default_value = "builtin")]
    provider: String,
    /// `pddl-art` (both stages), `stage1` (stage 1 only), `zero-shot` (no checks) or
    /// `nl2plan` (the text-only NL2PLAN baseline: needs a model provider).
    #[arg(long, value_name = "M", default_value = "pddl-art")]
    method: String,
    /// Check and correct your own draft instead of generating one.
    #[arg(long, num_args = 2, value_names = ["DOMAIN", "PROBLEM"])]
    start_from: Option<Vec<PathBuf>>,
    /// Where to write the results (created if needed; checked before any work). Files there
    /// that no earlier pddl-art run wrote are not replaced without --force.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Replace `domain.pddl`, `problem.pddl`, `plan`, `run.json` and `demo/` in --out even
    /// if no earlier pddl-art run wrote them.
    #[arg(long)]
    force: bool,
    /// The demo's seed, when SOURCE is a task.
    #[arg(long, value_name = "N", default_value_t = 0)]
    seed: u64,
    /// Correction rounds per check (the paper: 1).
    #[arg(long, value_name = "N", default_value_t = 1)]
    rounds: usize,
    /// Predicate evaluations (stage 2) in flight at once; 1 asks them one after another.
    #[arg(long, value_name = "N", default_value_t = pipeline::run::DEFAULT_CONCURRENCY,
          value_parser = clap::value_parser!(usize))]
    concurrency: usize,
    /// The API root for model providers (default: the pddl-art proxy on loopback).
    #[arg(long, value_name = "URL")]
    base_url: Option<String>,
    /// Print every event as a JSON line instead of the progress lines.
    #[arg(long)]
    events: bool,
    /// For a built-in task: render the recorded demo's frames and write it to DIR/demo
    /// (a provider that looks at images always renders them). Without it an offline run
    /// renders nothing: the demo is reproducible from the task and seed in run.json.
    #[arg(long)]
    write_demo: bool,
}

/// The line an event is said in on stderr, if any (most events are said by their stage's
/// lines; `--events` prints them all).
fn progress_line(e: &Event) -> Option<String> {
    use pipeline::run::event::Event as E;
    Some(match e {
        E::StageStarted { stage } => format!("[{stage:?}] started"),
        E::StageFinished { stage, passed, note, not_run } => {
            let how = match (*passed, *not_run) {
                (_, true) => "did not run",
                (true, false) => "passed",
                (false, false) => "did not pass",
            };
            if note.is_empty() {
                format!("[{stage:?}] {how}")
            } else {
                format!("[{stage:?}] {how}: {note}")
            }
        }
        E::Version { version } => {
            format!("  version {} ({} changed lines)", version.number, version.diff.len())
        }
        E::Correction { check, round } => {
            format!("  correcting the {} (round {round})", check.describe())
        }
        E::Planner { report, .. } if report.ok => format!("  plan: {} steps", report.plan.len()),
        E::Planner { report, .. } => format!("  no plan: {}", report.feedback),
        E::Executed { report, .. } => match &report.failure {
            Some(f) => format!("  execution failed: {f}"),
            None => format!("  executed {} steps", report.steps.len()),
        },
        E::Verdict { mismatches, stage, .. } if !mismatches.is_empty() && stage.is_nl2plan() => {
            format!("  issues: {}", mismatches.join("; "))
        }
        E::Asked {
            question:
                pipeline::Question::Nl2Plan {
                    nl2plan: pipeline::baselines::nl2plan::Nl2PlanStage::Action { action },
                    step: pipeline::baselines::nl2plan::Nl2PlanStep::Draft,
                    ..
                },
            ..
        } => format!("  action `{action}`"),
        E::Verdict { mismatches, step, .. } if !mismatches.is_empty() => {
            let at = step.map(|s| format!(" (step {s})")).unwrap_or_default();
            format!("  mismatches{at}: {}", mismatches.join("; "))
        }
        E::UnusableReply { reason } => format!("  unusable reply: {reason}"),
        E::Unmatched { step, cost_per_sample, .. } => format!(
            "  step {step}: no demonstrated motion resembles it (DTW cost {cost_per_sample:.3}/sample): not cross-validated"
        ),
        E::Asked { reply: Err(e), .. } => format!("  no answer: {e}"),
        E::NotChecked { step, reason, .. } => format!("  step {step}: not checked: {reason}"),
        _ => return None,
    })
}

/// Runs `pddl-art run`.
pub fn run(args: RunArgs) -> u8 {
    let method = match engine::parse_method(&args.method) {
        Ok(method) => method,
        Err(e) => return edge::engine_error(&e, &args.source),
    };
    let config = Config { method, rounds_per_check: args.rounds, concurrency: args.concurrency };
    let spec = match ProviderSpec::parse(&args.provider, args.base_url.is_some()) {
        Ok(p) => p,
        Err(e) => {
            errln!("error: {e}");
            return exit::USAGE;
        }
    };
    if let Err(e) = engine::check_request(method, &spec, args.start_from.is_some()) {
        return edge::engine_error(&e, &args.source);
    }
    if let Err(e) = crate::output_dir::check_run_out(&args.out, args.force) {
        errln!("error: {e}");
        return exit::INPUT_IO;
    }
    let (provider, inputs) = match edge::provider_inputs(&args.provider, args.base_url.as_deref()) {
        Ok(x) => x,
        Err(code) => return code,
    };
    // The demonstration: a built-in task is recorded (frames rendered here), a folder or zip
    // is read.
    let from_task = grading::builtin_task(&args.source).is_ok();
    let source = if from_task {
        Source::Task { id: args.source.clone(), seed: args.seed, style: "human".into(), fps: 5.0 }
    } else {
        match sim_inputs::demo_files(Path::new(&args.source)) {
            Ok(files) => Source::Files(files),
            Err(sim_inputs::FilesError::Io(e)) => {
                errln!("error: {e}");
                return exit::INPUT_IO;
            }
            Err(sim_inputs::FilesError::Archive(e)) => {
                outln!("invalid demo: {e}");
                return exit::DEMO_INVALID;
            }
        }
    };
    let start_from = match &args.start_from {
        Some(paths) if paths.len() == 2 => match (read(&paths[0]), read(&paths[1])) {
            (Ok(d), Ok(p)) => Some(PddlPair { domain: d.text, problem: p.text }),
            (Err(e), _) | (_, Err(e)) => return crate::check::io_error(&e),
        },
        _ => None,
    };
    // Frames: rendered only when something looks at them: a model (the demo's and the
    // execution's), or the demo written with --write-demo. An offline run of a task renders
    // none (rendering the 1,062 frames of cooking prep II took 17 of its 18 s).
    let renderer: Option<Arc<dyn Renderer>> =
        if provider.needs_images() || (from_task && args.write_demo) {
            match edge::CliRenderer::new() {
                Ok(r) => Some(Arc::new(r)),
                Err(code) => return code,
            }
        } else {
            None
        };
    let request = RunRequest { source, provider, config, seed: args.seed, start_from };
    let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(r) => r,
        Err(e) => {
            errln!("error: cannot start the async runtime: {e}");
            return exit::INTERNAL;
        }
    };
    let (events, shown) = (args.events, args.source.clone());
    let mut status = Status::new();
    let mut calls = 0usize;
    let mut sink = move |p: Progress<'_>| {
        match p {
        // Without frames there is no demo worth writing: the CLI says so where it writes.
        Progress::Note(n) if n == engine::NO_FRAMES_NOTE => status.line(&format!(
            "note: {n}; the demo is not written to the output folder (--write-demo renders and writes it)"
        )),
        Progress::Note(n) => status.line(&format!("note: {n}")),
        Progress::Started { provider, method } => {
            status.line(&format!("pddl-art run: {shown} with {provider} ({method})"))
        }
        Progress::Recording { task, seed } => {
            status.line(&format!("recording the expert demonstration of {task} (seed {seed})"))
        }
        Progress::Rendering { done, total } => status.count("rendering frames", done, total),
        Progress::Event(e) if events => {
            status.end();
            outln!("{}", serde_json::to_string(e).unwrap_or_default())
        }
        Progress::Event(e) => {
            if let Event::Asked { question, .. } = e {
                calls += 1;
                status.tally(&format!(
                    "  model calls: {calls}, the latest: {}",
                    question.kind().replace('_', " ")
                ));
            }
            if let Some(line) = progress_line(e) {
                status.line(&line);
            }
        }
    }
    };
    let cancel = CancelToken::new();
    let run =
        runtime.block_on(engine::run(&request, renderer, inputs, &mut sink, &cancel, &NoPause));
    // Ends a counting line on screen before the result is printed.
    drop(sink);
    let output = match run {
        Ok(o) => o,
        Err(e) => return edge::engine_error(&e, &args.source),
    };
    let record = output.record;
    let demo = output.loaded.recorded_with_frames.then_some(&output.loaded);
    if let Err(e) = write_outputs(&args.out, &record, demo) {
        errln!("error: {e}");
        return exit::INPUT_IO;
    }
    if !events {
        match &record.result.stopped {
            Some(why) => outln!("stopped: {why}"),
            None => outln!(
                "final version {}: {} steps",
                record.result.version.unwrap_or(0),
                record.result.plan.len()
            ),
        }
        for s in &record.result.plan {
            outln!("{s}");
        }
        for n in &record.result.not_run {
            match n.step {
                Some(step) => outln!("not run: [{:?}] step {step}: {}", n.stage, n.reason),
                None => outln!("not run: [{:?}] {}", n.stage, n.reason),
            }
        }
        outln!("wrote {}", args.out.display());
    }
    if let Some(failure) = &record.result.model_failure {
        errln!("error: {failure}");
        errln!(
            "note: no plan was written; {}/run.json keeps the run up to the failure",
            args.out.display()
        );
        return exit::VLM_ERROR;
    }
    if record.result.plan.is_empty() { exit::UNSOLVABLE_EXHAUSTED } else { exit::OK }
}

fn write_outputs(
    dir: &Path,
    record: &pipeline::RunRecord,
    demo: Option<&engine::Loaded>,
) -> Result<(), String> {
    let w =
        |name: &str, text: &str| crate::output_dir::write_atomic(&dir.join(name), text.as_bytes());
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    // A run the model broke off has no result: only its record (every version so far is
    // in it) and its demo, and no files or plan that could pass for an answer.
    if record.result.model_failure.is_none() {
        if let Some(files) = &record.result.files {
            w("domain.pddl", &files.domain)?;
            w("problem.pddl", &files.problem)?;
        }
        let plan: String = record.result.plan.iter().map(|s| format!("{s}\n")).collect();
        let plan = if record.result.plan.is_empty() {
            plan
        } else {
            format!("{plan}; cost = {} (unit cost)\n", record.result.plan.len())
        };
        w("plan", &plan)?;
    }
    w("run.json", &record.to_json())?;
    match demo {
        Some(d) => {
            let files =
                demo::write::to_files(&d.demo, &d.annotations).map_err(|e| e.to_string())?;
            sim_inputs::write_demo(&dir.join("demo"), &files)?;
        }
        // A previous run's demo (the folder was checked to hold a run's outputs, or --force)
        // is not this run's: it goes, so that the folder holds one run.
        None if dir.join("demo").exists() => {
            let old = dir.join("demo");
            std::fs::remove_dir_all(&old)
                .map_err(|e| format!("cannot remove the earlier run's `{}`: {e}", old.display()))?;
        }
        None => {}
    }
    Ok(())
}
