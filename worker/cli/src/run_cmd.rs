//! `pddl-art run TASK|DEMO --provider P [--method M] [--start-from DOMAIN PROBLEM] --out DIR`:
//! one PDDL-ART run with live progress; writes `domain.pddl`, `problem.pddl`, `plan` and the
//! run record `run.json` to DIR (and, for a built-in task, the demo it recorded).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use pipeline::event::Event;
use pipeline::{
    CancelToken, Config, FrameRef, FrameSource, Input, Method, PddlPair, Provider, TaskText,
};

use crate::exit;
use crate::files::read;
use crate::output::{errln, outln};
use crate::render_frame::Frames;
use crate::sim_inputs;

/// `pddl-art run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// A built-in task id (a demo is recorded with --seed), or a demo folder or zip.
    source: String,
    /// Who answers: `builtin` (offline, from the demo's data), `builtin-mistakes` (the same,
    /// with seeded VLM-typical mistakes in its drafts that it repairs only from the
    /// pipeline's feedback; seeded by --seed), `replay:RUN.json` (the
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
    /// Where to write the results (created if needed).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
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
}

/// Demo frames from the demo; execution frames rendered on demand.
struct CliFrames<'a> {
    demo: &'a demo::Demo,
    renderer: Option<Mutex<Frames<'a>>>,
}

impl FrameSource for CliFrames<'_> {
    fn png(&self, frame: FrameRef, execution: Option<&sim::Execution>) -> Option<Vec<u8>> {
        match frame {
            FrameRef::Demo { index, .. } => self.demo.frames.get(index).map(|f| f.png.clone()),
            FrameRef::Execution { sample } => {
                let s = execution?.samples.get(sample)?;
                let mut r = self.renderer.as_ref()?.lock().ok()?;
                r.png(s).ok()
            }
        }
    }
}

fn progress(e: &Event) {
    use pipeline::event::Event as E;
    match e {
        E::StageStarted { stage } => errln!("[{stage:?}] started"),
        E::StageFinished { stage, passed, note, not_run } => {
            let how = match (*passed, *not_run) {
                (_, true) => "did not run",
                (true, false) => "passed",
                (false, false) => "did not pass",
            };
            if note.is_empty() {
                errln!("[{stage:?}] {how}");
            } else {
                errln!("[{stage:?}] {how}: {note}");
            }
        }
        E::Version { version } => {
            errln!("  version {} ({} changed lines)", version.number, version.diff.len())
        }
        E::Correction { check, round } => {
            errln!("  correcting the {} (round {round})", check.describe())
        }
        E::Planner { report, .. } if report.ok => errln!("  plan: {} steps", report.plan.len()),
        E::Planner { report, .. } => errln!("  no plan: {}", report.feedback),
        E::Executed { report, .. } => match &report.failure {
            Some(f) => errln!("  execution failed: {f}"),
            None => errln!("  executed {} steps", report.steps.len()),
        },
        E::Verdict { mismatches, stage, .. } if !mismatches.is_empty() && stage.is_nl2plan() => {
            errln!("  issues: {}", mismatches.join("; "));
        }
        E::Asked {
            question:
                pipeline::Question::Nl2Plan {
                    nl2plan: pipeline::nl2plan::Nl2PlanStage::Action { action },
                    step: pipeline::nl2plan::Nl2PlanStep::Draft,
                    ..
                },
            ..
        } => errln!("  action `{action}`"),
        E::Verdict { mismatches, step, .. } if !mismatches.is_empty() => {
            let at = step.map(|s| format!(" (step {s})")).unwrap_or_default();
            errln!("  mismatches{at}: {}", mismatches.join("; "));
        }
        E::UnusableReply { reason } => errln!("  unusable reply: {reason}"),
        E::Unmatched { step, cost_per_sample, .. } => {
            errln!(
                "  step {step}: no demonstrated motion resembles it (DTW cost {cost_per_sample:.3}/sample): not cross-validated"
            )
        }
        E::Asked { reply: Err(e), .. } => errln!("  no answer: {e}"),
        E::NotChecked { step, reason, .. } => errln!("  step {step}: not checked: {reason}"),
        _ => {}
    }
}

/// Runs `pddl-art run`.
pub fn run(args: RunArgs) -> u8 {
    let Some(method) = Method::parse(&args.method) else {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        errln!("error: no method `{}` (methods: {})", args.method, names.join(", "));
        return exit::USAGE;
    };
    if method == Method::Nl2Plan && args.start_from.is_some() {
        errln!(
            "error: --start-from checks your draft with PDDL-ART's stages; NL2PLAN builds its own files (use --method pddl-art or stage1)"
        );
        return exit::USAGE;
    }
    if method == Method::Nl2Plan && args.provider.starts_with("builtin") {
        errln!("error: {}", pipeline::builtin::NL2PLAN_DECLINED);
        return exit::USAGE;
    }
    let chosen =
        match crate::providers::provider(&args.provider, args.base_url.as_deref(), args.seed) {
            Ok(p) => p,
            Err((code, message)) => {
                errln!("error: {message}");
                return code;
            }
        };
    // The demo (its annotations apart), and the simulated task to execute plans in.
    let from_task = grading::builtin_task(&args.source).is_ok();
    let mut rendered = true;
    let (file, task) = if from_task {
        let task = match sim_inputs::task(&args.source) {
            Ok(t) => t,
            Err(code) => return code,
        };
        match crate::demos::record_demo(&task, args.seed, "human", 5.0) {
            Ok(d) => (d, Some(task)),
            // The built-in provider reads the demo's data, not its images: without a
            // graphics adapter it still runs, and the demo (whose frames would be
            // placeholders) is not written.
            Err(exit::RENDER_FAILED) if args.provider.starts_with("builtin") => {
                let style = record::Style::human();
                match record::record_without_images(&task, args.seed, &style, 5.0) {
                    Ok(d) => {
                        errln!(
                            "note: running without frames (the built-in provider does not need them); the demo is not written to the output folder"
                        );
                        rendered = false;
                        (d, Some(task))
                    }
                    Err(e) => {
                        errln!("error: {e}");
                        return exit::INTERNAL;
                    }
                }
            }
            Err(code) => return code,
        }
    } else {
        let file = match sim_inputs::demo(Path::new(&args.source)) {
            Ok(d) => d,
            Err(code) => return code,
        };
        let id = file.demo.meta.task.id.as_deref();
        let task = id.and_then(|id| grading::builtin_task(id).ok());
        (file, task)
    };
    let start_from = match &args.start_from {
        Some(paths) if paths.len() == 2 => match (read(&paths[0]), read(&paths[1])) {
            (Ok(d), Ok(p)) => Some(PddlPair { domain: d.text, problem: p.text }),
            (Err(e), _) | (_, Err(e)) => return crate::check::io_error(&e),
        },
        _ => None,
    };
    if let Err((code, message)) = crate::providers::check_demo(&args.provider, &file.annotations) {
        errln!("error: {message}");
        return code;
    }
    // The built-in providers learn from the annotations; the pipeline sees the demo alone.
    let provider: Box<dyn Provider> = chosen.with_annotations(&file.annotations);
    let demo = &file.demo;
    let renderer = match task.as_ref() {
        Some(t)
            if !args.provider.starts_with("builtin") && !args.provider.starts_with("replay:") =>
        {
            match Frames::new(&t.scenario.scene) {
                Ok(f) => Some(Mutex::new(f)),
                Err(code) => return code,
            }
        }
        _ => None,
    };
    let frames = CliFrames { demo, renderer };
    let task_text = TaskText::of_demo(demo);
    let scenario = task.as_ref().map(|t| &t.scenario);
    let input = Input { task: task_text, demo, scenario, start_from };
    let config = Config { method, rounds_per_check: args.rounds, concurrency: args.concurrency };
    let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(r) => r,
        Err(e) => {
            errln!("error: cannot start the async runtime: {e}");
            return exit::INTERNAL;
        }
    };
    errln!("pddl-art run: {} with {} ({})", args.source, provider.label(), method.name());
    let events = args.events;
    let mut sink = move |e: &Event| {
        if events {
            outln!("{}", serde_json::to_string(e).unwrap_or_default());
        } else {
            progress(e);
        }
    };
    let record = runtime.block_on(pipeline::run(
        &input,
        provider.as_ref(),
        &frames,
        &config,
        &CancelToken::new(),
        &mut sink,
    ));
    if let Err(e) = write_outputs(&args.out, &record, (from_task && rendered).then_some(&file)) {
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
    if record.result.plan.is_empty() { exit::UNSOLVABLE_EXHAUSTED } else { exit::OK }
}

fn write_outputs(
    dir: &Path,
    record: &pipeline::RunRecord,
    demo: Option<&demo::DemoFile>,
) -> Result<(), String> {
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| format!("cannot write `{}`: {e}", p.display()))
    };
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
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
    w("run.json", &record.to_json())?;
    if let Some(d) = demo {
        let files = demo::write::to_files(&d.demo, &d.annotations).map_err(|e| e.to_string())?;
        sim_inputs::write_demo(&dir.join("demo"), &files)?;
    }
    Ok(())
}
