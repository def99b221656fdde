//! `pddl-art demo record TASK --seed N --out PATH` and `pddl-art demo check PATH`: recording
//! a built-in task's expert with a human-like style (frames rendered headless), and
//! validating a demo folder or zip.

use std::path::{Path, PathBuf};

use demo::format::SourceRecord;
use demo::{Demo, DemoFile};
use record::Style;

use crate::check::plural;
use crate::edge::CliRenderer;
use crate::exit;
use crate::output::{errln, outln};
use crate::sim_inputs;

/// `pddl-art demo`: record and check demonstrations.
#[derive(clap::Args)]
pub struct DemoArgs {
    #[command(subcommand)]
    command: DemoCommand,
}

#[derive(clap::Subcommand)]
enum DemoCommand {
    /// Record the expert plan of a built-in task as a demo: trajectory, keyframes and frames.
    #[command(after_help = exit::TABLE)]
    Record {
        /// The task id (see `pddl-art tasks`).
        task: String,
        /// The style's seed: each seed gives a different, reproducible demonstration.
        #[arg(long, value_name = "N", default_value_t = 0)]
        seed: u64,
        /// Where to write it: a folder, or a zip archive when PATH ends in `.zip` (checked
        /// before recording; anything there that is not a demo is not replaced without
        /// --force).
        #[arg(long, value_name = "PATH")]
        out: PathBuf,
        /// Replace --out even if it is not a demo.
        #[arg(long)]
        force: bool,
        /// Frames per second to render (keyframes and the last state are always rendered).
        #[arg(long, value_name = "F", default_value_t = 5.0)]
        fps: f64,
        /// The motion style: `human` (speed changes, pauses, detours, approach offsets,
        /// jitter, sensor noise) or `exact` (Λ's own motions).
        #[arg(long, value_name = "NAME", default_value = "human")]
        style: String,
        /// Place the scene's free objects (those not mounted) elsewhere first, reproducibly
        /// by N: each moves up to 2.5 cm and turns up to 0.15 rad. The demo shows the scene
        /// it was recorded in, and runs on it execute there.
        #[arg(long, value_name = "N")]
        perturb: Option<u64>,
    },
    /// Validate a demo folder or zip and summarise it; every defect is printed with its file
    /// and JSON path.
    #[command(after_help = exit::TABLE)]
    Check {
        /// The demo: a folder holding `demo.json`, or a `.zip`.
        path: PathBuf,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Runs `pddl-art demo ...`.
pub fn run(args: DemoArgs) -> u8 {
    match args.command {
        DemoCommand::Record { task, seed, out, fps, style, force, perturb } => {
            record(&task, (seed, perturb), (&out, force), fps, &style)
        }
        DemoCommand::Check { path, json } => check(&path, json),
    }
}

fn record(
    task_id: &str,
    (seed, perturb): (u64, Option<u64>),
    (out, force): (&Path, bool),
    fps: f64,
    style_name: &str,
) -> u8 {
    let mut task = match sim_inputs::task(task_id) {
        Ok(t) => t,
        Err(code) => return code,
    };
    if let Some(p) = perturb {
        task.scenario = task.scenario.perturbed(p);
    }
    if let Err(e) = crate::output_dir::check_demo_out(out, force) {
        errln!("error: {e}");
        return exit::INPUT_IO;
    }
    let file = match record_demo(&task, seed, style_name, fps) {
        Ok(d) => d,
        Err(code) => return code,
    };
    let files = match demo::write::to_files(&file.demo, &file.annotations) {
        Ok(f) => f,
        Err(e) => {
            errln!("error: {e}");
            return exit::INTERNAL;
        }
    };
    if let Err(e) = sim_inputs::write_demo(out, &files) {
        errln!("error: {e}");
        return exit::INPUT_IO;
    }
    let placed =
        perturb.map(|p| format!(", objects placed by perturbation {p}")).unwrap_or_default();
    outln!(
        "recorded `{}` (seed {seed}, style {style_name}{placed}) to {}",
        task.id(),
        out.display()
    );
    summary(&file);
    exit::OK
}

/// Records `task`'s expert in style `style_name` and renders its frames at `fps` (the demo
/// and its annotations), or returns the exit code after saying what went wrong.
pub fn record_demo(
    task: &grading::Task,
    seed: u64,
    style_name: &str,
    fps: f64,
) -> Result<DemoFile, u8> {
    let Some(style) = Style::named(style_name) else {
        errln!("error: no style `{style_name}` (styles: human, exact)");
        return Err(exit::USAGE);
    };
    if !(fps.is_finite() && fps > 0.0 && fps <= 30.0) {
        errln!("error: --fps must be in (0, 30] (the trajectory is sampled at 30 Hz), not {fps}");
        return Err(exit::USAGE);
    }
    let renderer = CliRenderer::new()?;
    // The CLI's renderer answers at once: the recording needs no executor.
    let recorded = pipeline::run::ready::now(engine::record_task(
        task,
        seed,
        &style,
        fps,
        &renderer,
        &mut |_| {},
    ));
    match recorded {
        Some(Ok(file)) => Ok(file),
        Some(Err(e)) => Err(crate::edge::engine_error(&e, task.id())),
        None => {
            errln!("error: the renderer waited (a bug in pddl-art)");
            Err(exit::INTERNAL)
        }
    }
}

fn check(path: &Path, json: bool) -> u8 {
    let file = match sim_inputs::demo(path) {
        Ok(d) => d,
        Err(code) => return code,
    };
    let demo = &file.demo;
    if json {
        let m = &demo.meta;
        let out = serde_json::json!({
            "valid": true,
            "path": path.display().to_string(),
            "format": m.format,
            "version": m.version,
            "task": m.task,
            "tracked_objects": m.tracked_objects,
            "articulations": m.articulations,
            "rate_hz": m.rate_hz,
            "samples": demo.trajectory.len(),
            "duration_s": duration_s(demo),
            "frames": demo.frames.len(),
            "keyframes": m.keyframes,
            "source": SourceRecord::new(&m.source, &file.annotations),
        });
        outln!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return exit::OK;
    }
    outln!("{}: a valid demo ({} version {})", path.display(), demo.meta.format, demo.meta.version);
    summary(&file);
    exit::OK
}

fn duration_s(demo: &Demo) -> f64 {
    match (demo.trajectory.first(), demo.trajectory.last()) {
        (Some(a), Some(b)) => b.t_s - a.t_s,
        _ => 0.0,
    }
}

fn summary(file: &DemoFile) {
    let demo = &file.demo;
    let m = &demo.meta;
    let task = m.task.id.as_deref().unwrap_or("(not a built-in task)");
    outln!("  task: {task}; actions: {}", m.task.actions.join(", "));
    outln!("  objects: {}", m.task.objects.join(", "));
    outln!(
        "  trajectory: {} at {} Hz ({:.1} s), {} tracked, {}",
        plural(demo.trajectory.len(), "sample"),
        m.rate_hz,
        duration_s(demo),
        plural(m.tracked_objects.len(), "object"),
        plural(m.articulations.len(), "articulation")
    );
    let (w, h) = (m.camera.width_px, m.camera.height_px);
    outln!("  frames: {} ({w}x{h})", demo.frames.len());
    outln!("  keyframes: {}", demo.meta.keyframes.len());
    for k in &m.keyframes {
        outln!("    sample {:>5} ({:>6.2} s): {}", k.sample, k.t_s, k.reason);
    }
    let steps = &file.annotations.steps;
    if !steps.is_empty() {
        outln!("  annotated steps: {}", steps.len());
        for s in steps {
            outln!("    samples {:>5}..{:<5} {}", s.start, s.end, s.step);
        }
    }
}
