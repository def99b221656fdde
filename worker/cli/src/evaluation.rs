//! `pddl-art bench --tasks all --methods all --trials N --provider P`: the paper's Table II.
//! Each trial records a fresh demonstration (seed = trial number), runs every method on it
//! and judges the plan in the simulator, the same way for every method: F (the plan
//! executes to the end, or is empty), T (trivial: empty), C (success criteria met). Per task and averaged, as Markdown (stdout), CSV and
//! JSON (`--out DIR`), with progress on stderr and `--jobs` trials at a time.
//!
//! With the default provider (`builtin`), two measurements follow the table, apart from it:
//! how many annotated steps the provider's recognition found (the evaluation reads the
//! annotations to score it; the provider never does), and the full pipeline run by the
//! oracle, which is handed the annotations: an upper bound, labelled, not a method.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use evaluate::{EvalMethod, Outcome, RecognitionScore, Score, trial};
use pipeline::{BuiltinProvider, Input, Provider};

use crate::exit;
use crate::output::{errln, outln};

/// What to evaluate.
pub struct EvalArgs {
    /// Task ids, `all` (the paper's six) or `extra` (the five extra ones).
    pub tasks: String,
    /// Method names, or `all`.
    pub methods: String,
    /// Trials per task and method.
    pub trials: usize,
    /// The provider.
    pub provider: String,
    /// The API root for model providers.
    pub base_url: Option<String>,
    /// Where to write results.md, results.csv and results.json.
    pub out: Option<PathBuf>,
    /// Trials run at a time.
    pub jobs: usize,
    /// Correction rounds per check.
    pub rounds: usize,
    /// Whether each trial's scene has its free objects placed elsewhere (seed = trial).
    pub perturbed: bool,
}

#[derive(serde::Serialize)]
struct TrialRow {
    task: String,
    method: &'static str,
    trial: usize,
    found: bool,
    /// PDDL methods: the planner found a plan for the final PDDL (the paper's F for them).
    #[serde(skip_serializing_if = "Option::is_none")]
    planned: Option<bool>,
    trivial: bool,
    aligned: bool,
    plan_length: usize,
    failure: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    unanswered: Option<String>,
    seconds: f64,
    /// Set on the oracle's rows (not a method: it reads the annotations).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    oracle: bool,
}

/// One demonstration's recognised steps against its annotated ones.
struct RecognitionRow {
    task: String,
    score: RecognitionScore,
}

/// A demo of `task` with seed `seed` (and its annotations): frames rendered for model
/// providers, a 1x1 placeholder per frame for the built-in one (it reads data, not images).
fn demo_for(task: &grading::Task, seed: u64, render: bool) -> Result<demo::DemoFile, String> {
    if render {
        return crate::demos::record_demo(task, seed, "human", 5.0)
            .map_err(|code| format!("recording failed (exit {code})"));
    }
    record::record_without_images(task, seed, &record::Style::human(), 5.0)
        .map_err(|e| e.to_string())
}

/// The tasks `--tasks` names (`all`: the paper's six; `extra`: the five extra ones; or ids
/// of either, separated by commas).
fn select_tasks(names: &str) -> Result<Vec<grading::Task>, u8> {
    let internal = |e: grading::GradingError| {
        errln!("error: {e}");
        exit::INTERNAL
    };
    let paper = grading::builtin_tasks().map_err(internal)?;
    let extra = grading::extra_tasks().map_err(internal)?;
    match names {
        "all" => return Ok(paper),
        "extra" => return Ok(extra),
        _ => {}
    }
    let all_tasks: Vec<grading::Task> = paper.into_iter().chain(extra).collect();
    let mut out = Vec::new();
    for id in names.split(',') {
        match all_tasks.iter().find(|t| t.id() == id.trim()) {
            Some(t) => out.push(t.clone()),
            None => {
                let ids: Vec<&str> = all_tasks.iter().map(|t| t.id()).collect();
                errln!("error: no task `{id}` (tasks: {})", ids.join(", "));
                return Err(exit::USAGE);
            }
        }
    }
    Ok(out)
}

/// The methods `--methods` names (`all`, or names separated by commas).
fn select_methods(names: &str) -> Result<Vec<EvalMethod>, u8> {
    if names == "all" {
        return Ok(EvalMethod::ALL.to_vec());
    }
    let mut out = Vec::new();
    for name in names.split(',') {
        match EvalMethod::parse(name.trim()) {
            Some(m) => out.push(m),
            None => {
                let names: Vec<&str> = EvalMethod::ALL.iter().map(|m| m.name()).collect();
                errln!("error: no method `{name}` (methods: {})", names.join(", "));
                return Err(exit::USAGE);
            }
        }
    }
    Ok(out)
}

/// Prints a trial's progress line and returns its row.
fn trial_row(
    task: &grading::Task,
    (k, m, oracle): (usize, EvalMethod, bool),
    o: &Outcome,
    bar: &str,
    seconds: f64,
) -> TrialRow {
    let who = if oracle { " (oracle)" } else { "" };
    match &o.unanswered {
        Some(why) => errln!("{bar} {} trial {k} {}{who}: n/a ({why})", task.id(), m.name()),
        None => errln!(
            "{bar} {} trial {k} {}{who}: F {} T {} C {}",
            task.id(),
            m.name(),
            u8::from(o.found),
            u8::from(o.trivial),
            u8::from(o.aligned)
        ),
    }
    TrialRow {
        task: task.id().to_string(),
        method: m.name(),
        trial: k,
        found: o.found,
        planned: o.planned,
        trivial: o.trivial,
        aligned: o.aligned,
        plan_length: o.plan.len(),
        failure: o.failure.clone(),
        unanswered: o.unanswered.clone(),
        seconds,
        oracle,
    }
}

/// Runs the evaluation.
pub fn run(args: &EvalArgs) -> u8 {
    let tasks = match select_tasks(&args.tasks) {
        Ok(tasks) => tasks,
        Err(code) => return code,
    };
    let methods = match select_methods(&args.methods) {
        Ok(methods) => methods,
        Err(code) => return code,
    };
    let spec = match crate::edge::provider_inputs(&args.provider, args.base_url.as_deref()) {
        Ok((spec, _)) => spec,
        Err(code) => return code,
    };
    let render = !spec.is_builtin() && !matches!(spec, engine::ProviderSpec::Scripted { .. });
    // A model sees the execution's frames too (predicate evaluation): one headless renderer
    // for every trial, drawing one picture at a time.
    let renderer: Option<Arc<dyn engine::Renderer>> = if spec.needs_images() {
        match crate::edge::CliRenderer::new() {
            Ok(r) => Some(Arc::new(r)),
            Err(code) => return code,
        }
    } else {
        None
    };
    // The default provider's recognition is scored, and the oracle runs the full pipeline
    // beside it.
    let measured = matches!(spec, engine::ProviderSpec::Builtin);
    let with_oracle = measured && methods.contains(&EvalMethod::Pddl(pipeline::Method::PddlArt));
    let jobs: Vec<(usize, usize)> =
        (0..tasks.len()).flat_map(|t| (0..args.trials).map(move |k| (t, k))).collect();
    let total = jobs.len() * (methods.len() + usize::from(with_oracle));
    let recognition: Mutex<Vec<RecognitionRow>> = Mutex::new(Vec::new());
    let queue = Mutex::new(jobs.into_iter());
    let rows: Mutex<Vec<TrialRow>> = Mutex::new(Vec::new());
    let errors: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let done = Mutex::new(0usize);
    let label: Mutex<Option<String>> = Mutex::new(None);
    let start = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..args.jobs.max(1) {
            s.spawn(|| {
                let Ok(runtime) =
                    tokio::runtime::Builder::new_current_thread().enable_all().build()
                else {
                    return;
                };
                loop {
                    let next = queue.lock().ok().and_then(|mut q| q.next());
                    let Some((t, k)) = next else { break };
                    let perturbed;
                    let task = if args.perturbed {
                        perturbed = grading::Task {
                            scenario: tasks[t].scenario.perturbed(k as u64),
                            grading: tasks[t].grading.clone(),
                        };
                        &perturbed
                    } else {
                        &tasks[t]
                    };
                    let file = match demo_for(task, k as u64, render) {
                        Ok(d) => d,
                        Err(e) => {
                            if let Ok(mut errs) = errors.lock() {
                                errs.push(format!("{} trial {k}: {e}", task.id()));
                            }
                            continue;
                        }
                    };
                    let prepared =
                        crate::edge::provider_inputs(&args.provider, args.base_url.as_deref())
                            .ok()
                            .and_then(|(spec, inputs)| {
                                engine::prepare_provider(&spec, k as u64, inputs).ok()
                            });
                    let Some(prepared) = prepared else {
                        if let Ok(mut errs) = errors.lock() {
                            errs.push(format!("the provider `{}` failed", args.provider));
                        }
                        break;
                    };
                    // The default provider is built here, as `prepared` would build it, to
                    // ask it afterwards which steps it recognised.
                    let recognizing = measured.then(BuiltinProvider::recognizing);
                    let built;
                    let provider: &dyn Provider = match &recognizing {
                        Some(b) => b,
                        None => {
                            built = prepared.build(&file.annotations);
                            built.as_ref()
                        }
                    };
                    if let Ok(mut l) = label.lock() {
                        l.get_or_insert_with(|| provider.label());
                    }
                    let input = Input::new(&file.demo, Some(&task.scenario));
                    let frames = engine::Frames {
                        demo: &file.demo,
                        scene: Some(&task.scenario.scene),
                        renderer: renderer.clone(),
                    };
                    let oracle =
                        with_oracle.then(|| BuiltinProvider::oracle(file.annotations.clone()));
                    let runs = methods.iter().map(|&m| (m, provider, false)).chain(
                        oracle.as_ref().map(|o| {
                            (EvalMethod::Pddl(pipeline::Method::PddlArt), o as &dyn Provider, true)
                        }),
                    );
                    for (m, provider, is_oracle) in runs {
                        let t0 = Instant::now();
                        let result = runtime.block_on(trial(
                            m,
                            task,
                            &input,
                            provider,
                            &frames,
                            args.rounds,
                        ));
                        let n = done.lock().map(|mut d| {
                            *d += 1;
                            *d
                        });
                        let bar = progress_bar(n.unwrap_or(0), total);
                        let row = trial_row(
                            task,
                            (k, m, is_oracle),
                            &result.outcome,
                            &bar,
                            t0.elapsed().as_secs_f64(),
                        );
                        if let Ok(mut r) = rows.lock() {
                            r.push(row);
                        }
                    }
                    if let Some(b) = &recognizing {
                        let annotated: Vec<String> =
                            file.annotations.steps.iter().map(|s| s.step.clone()).collect();
                        // A recognition that failed found no step.
                        let found: Vec<String> = b
                            .segments(&file.demo, Some(&task.scenario.scene))
                            .map(|a| a.steps.iter().map(|s| s.step.clone()).collect())
                            .unwrap_or_default();
                        let score = RecognitionScore::of(&annotated, &found);
                        if let Ok(mut r) = recognition.lock() {
                            r.push(RecognitionRow { task: task.id().to_string(), score });
                        }
                    }
                }
            });
        }
    });
    let elapsed = start.elapsed().as_secs_f64();
    let errors = errors.into_inner().unwrap_or_default();
    for e in &errors {
        errln!("error: {e}");
    }
    let mut rows = rows.into_inner().unwrap_or_default();
    rows.sort_by(|a, b| {
        (task_order(&tasks, &a.task), a.method, a.trial).cmp(&(
            task_order(&tasks, &b.task),
            b.method,
            b.trial,
        ))
    });
    let label = label.into_inner().ok().flatten().unwrap_or_default();
    let mut table =
        markdown(&tasks, &methods, &rows, args, (&label, spec.reads_annotations()), elapsed);
    table.push_str(&recognition_table(&tasks, &recognition.into_inner().unwrap_or_default()));
    table.push_str(&oracle_table(&tasks, &rows));
    outln!("{table}");
    if let Some(dir) = &args.out {
        if let Err(e) = write_results(dir, &table, &rows) {
            errln!("error: {e}");
            return exit::INPUT_IO;
        }
        errln!("wrote {}/results.md, results.csv, results.json", dir.display());
    }
    if errors.is_empty() { exit::OK } else { exit::INTERNAL }
}

/// `[########------------] 120/360`: how many trials are done, as a bar of 20.
fn progress_bar(done: usize, total: usize) -> String {
    let filled = (done * 20).checked_div(total).unwrap_or(20).min(20);
    format!("[{}{}] {done}/{total}", "#".repeat(filled), "-".repeat(20 - filled))
}

fn task_order(tasks: &[grading::Task], id: &str) -> usize {
    tasks.iter().position(|t| t.id() == id).unwrap_or(usize::MAX)
}

fn markdown(
    tasks: &[grading::Task],
    methods: &[EvalMethod],
    rows: &[TrialRow],
    args: &EvalArgs,
    (label, reads_annotations): (&str, bool),
    elapsed: f64,
) -> String {
    let mut scores: BTreeMap<(usize, usize), Score> = BTreeMap::new();
    for r in rows.iter().filter(|r| !r.oracle) {
        let (Some(t), Some(m)) = (
            tasks.iter().position(|t| t.id() == r.task),
            methods.iter().position(|m| m.name() == r.method),
        ) else {
            continue;
        };
        scores.entry((t, m)).or_default().add(&r.outcome());
    }
    let mut out = format!(
        "# PDDL-ART evaluation: {} tasks x {} methods x {} trials, provider `{}`, {} correction round(s) per check, {:.1} s\n\n",
        tasks.len(),
        methods.len(),
        args.trials,
        args.provider,
        args.rounds,
        elapsed
    );
    out.push_str(&format!("Provider: {label}.\n\n"));
    if args.perturbed {
        out.push_str("Scenes perturbed: in trial k the free objects are placed elsewhere, seeded by k (`sim::Scenario::perturbed`).\n\n");
    }
    if reads_annotations {
        out.push_str("**Not a method:** this provider reads the demonstrations' annotated action segments (grading data no method sees). Its rows are an upper bound and a regression test, not a result to compare.\n\n");
    }
    out.push_str("F: the plan executes in the simulator to the end, or is empty (trivial, counted as the paper counts it); T: the plan is empty; C: executed, it meets the task's success criteria. The same for every method.\n\n");
    out.push_str("| task | method | F % | T % | C % |\n|---|---|---|---|---|\n");
    for (t, task) in tasks.iter().enumerate() {
        for (m, method) in methods.iter().enumerate() {
            let s = scores.get(&(t, m)).cloned().unwrap_or_default();
            let [f, tr, c] = s.cells();
            out.push_str(&format!("| {} | {} | {f} | {tr} | {c} |\n", task.id(), method.name()));
        }
    }
    for (m, method) in methods.iter().enumerate() {
        let mut total = Score::default();
        for t in 0..tasks.len() {
            if let Some(s) = scores.get(&(t, m)) {
                total.merge(s);
            }
        }
        let [f, tr, c] = total.cells();
        out.push_str(&format!("| **average** | {} | {f} | {tr} | {c} |\n", method.name()));
    }
    let mut declined: Vec<(&str, &str)> =
        rows.iter().filter_map(|r| r.unanswered.as_deref().map(|why| (r.method, why))).collect();
    declined.sort();
    declined.dedup();
    for (method, why) in declined {
        out.push_str(&format!("\nn/a ({method}): {why}.\n"));
    }
    out
}

impl TrialRow {
    /// What the scores count of the trial.
    fn outcome(&self) -> Outcome {
        Outcome {
            found: self.found,
            planned: None,
            trivial: self.trivial,
            aligned: self.aligned,
            plan: Vec::new(),
            failure: None,
            unmet: Vec::new(),
            unanswered: self.unanswered.clone(),
        }
    }
}

/// The recognition section: per task, the annotated steps the default provider found in
/// order (empty when it was not measured).
fn recognition_table(tasks: &[grading::Task], rows: &[RecognitionRow]) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "\n## Recognition (the default provider's, scored against the annotated steps, which only the evaluation reads)\n\n| task | demos | annotated steps | found in order | extra steps | exact sequences |\n|---|---|---|---|---|---|\n",
    );
    let mut all = RecognitionScore::default();
    for task in tasks {
        let mut s = RecognitionScore::default();
        rows.iter().filter(|r| r.task == task.id()).for_each(|r| s.merge(&r.score));
        all.merge(&s);
        out.push_str(&recognition_line(task.id(), &s));
    }
    out.push_str(&recognition_line("**all**", &all));
    out
}

fn recognition_line(name: &str, s: &RecognitionScore) -> String {
    format!(
        "| {name} | {} | {} | {} ({:.1} %) | {} | {} of {} |\n",
        s.demos,
        s.annotated,
        s.found,
        s.found_percent(),
        s.extra,
        s.exact,
        s.demos
    )
}

/// The oracle's section: the full pipeline answered by the oracle, per task (empty when it
/// did not run).
fn oracle_table(tasks: &[grading::Task], rows: &[TrialRow]) -> String {
    let oracle: Vec<&TrialRow> = rows.iter().filter(|r| r.oracle).collect();
    if oracle.is_empty() {
        return String::new();
    }
    let mut out = format!(
        "\n## Oracle: not a method\n\nThe full pipeline answered by {}. Its row is an upper bound and a regression test, not a result to compare.\n\n| task | method | F % | T % | C % |\n|---|---|---|---|---|\n",
        pipeline::providers::builtin::ORACLE_LABEL
    );
    let mut all = Score::default();
    for task in tasks {
        let mut s = Score::default();
        oracle.iter().filter(|r| r.task == task.id()).for_each(|r| s.add(&r.outcome()));
        all.merge(&s);
        let [f, t, c] = s.cells();
        out.push_str(&format!("| {} | pddl-art (oracle) | {f} | {t} | {c} |\n", task.id()));
    }
    let [f, t, c] = all.cells();
    out.push_str(&format!("| **average** | pddl-art (oracle) | {f} | {t} | {c} |\n"));
    out
}

fn write_results(dir: &Path, table: &str, rows: &[TrialRow]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create `{}`: {e}", dir.display()))?;
    let w = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| format!("cannot write `{}`: {e}", p.display()))
    };
    w("results.md", table.to_string())?;
    let mut csv = String::from(
        "task,method,trial,found,trivial,aligned,plan_length,seconds,failure,unanswered\n",
    );
    for r in rows {
        let failure = r.failure.as_deref().unwrap_or("").replace('"', "\"\"");
        let unanswered = r.unanswered.as_deref().unwrap_or("").replace('"', "\"\"");
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{:.3},\"{failure}\",\"{unanswered}\"\n",
            r.task,
            if r.oracle { "pddl-art (oracle)" } else { r.method },
            r.trial,
            r.found,
            r.trivial,
            r.aligned,
            r.plan_length,
            r.seconds
        ));
    }
    w("results.csv", csv)?;
    w("results.json", serde_json::to_string_pretty(rows).unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::progress_bar;

    #[test]
    fn the_bar_fills_with_the_trials_done() {
        assert_eq!(progress_bar(0, 360), "[--------------------] 0/360");
        assert_eq!(progress_bar(180, 360), "[##########----------] 180/360");
        assert_eq!(progress_bar(360, 360), "[####################] 360/360");
        assert_eq!(progress_bar(0, 0), "[####################] 0/0");
    }
}
