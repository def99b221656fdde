//! The mutation operators on the built-in provider's induced PDDL of every built-in task
//! (each applies somewhere, changes the files and undoes exactly), the simulated-mistakes
//! provider's draft and feedback-only repairs, and the mutation study: every task x every
//! operator through the full pipeline, which stage caught the mistake first and whether the
//! final plan meets the task's success criteria. Run with `--nocapture` to see the table.

#![cfg(not(target_arch = "wasm32"))] // Native tests: demos are recorded and plans executed.
#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests fail by panicking.
#![allow(clippy::print_stderr)] // The study prints its table.

use std::future::Future;
use std::sync::Arc;
use std::task::{Context as TaskContext, Poll, Waker};

use demo::{Demo, DemoFile};
use pipeline::mistakes::mutation::{self, Operator};
use pipeline::mistakes::repair;
use pipeline::reply::extract_pddl;
use pipeline::{
    BuiltinProvider, CancelToken, Config, Input, MistakesProvider, NoFrames, PddlPair, Provider,
    Question, RunRecord, TaskText, run,
};
use pipeline::{Event, Stage};
use record::Style;

/// Runs a future whose awaits are all ready (the built-in providers never wait).
fn block_on<F: Future>(future: F) -> F::Output {
    let mut future = std::pin::pin!(future);
    let mut cx = TaskContext::from_waker(Waker::noop());
    loop {
        if let Poll::Ready(v) = future.as_mut().poll(&mut cx) {
            return v;
        }
    }
}

struct Fixture {
    task: grading::Task,
    demo: Demo,
    /// The built-in (recognising) provider, shared by the task's runs: it recognises the
    /// demo's steps once.
    builtin: Arc<BuiltinProvider>,
    /// The built-in provider's draft, as the pipeline reads it.
    induced: PddlPair,
}

/// Every built-in task with a recorded demo (seed 0) and its induced PDDL.
fn fixtures() -> Vec<Fixture> {
    let png = render::Image::filled(8, 6, [40, 40, 40, 255]).to_png().unwrap();
    grading::builtin_tasks()
        .unwrap()
        .into_iter()
        .map(|task| {
            let rec = record::record(&task, 0, &Style::human()).unwrap();
            let d = record::draft(&task, &rec, 1.0);
            let frames = vec![png.clone(); d.frame_samples.len()];
            let DemoFile { demo, .. } = d.finish(frames).unwrap();
            let scene = Some(&task.scenario.scene);
            let builtin = Arc::new(BuiltinProvider::recognizing());
            let ind = builtin.draft(&demo, scene).unwrap();
            let text = format!("```pddl\n{}\n```\n```pddl\n{}\n```\n", ind.domain, ind.problem);
            let induced = extract_pddl(&text, None).unwrap();
            Fixture { task, demo, builtin, induced }
        })
        .collect()
}

fn task_text(f: &Fixture) -> TaskText {
    TaskText::of_demo(&f.demo)
}

fn go(f: &Fixture, provider: &dyn Provider) -> RunRecord {
    let input = Input {
        task: task_text(f),
        demo: &f.demo,
        scenario: Some(&f.task.scenario),
        start_from: None,
    };
    block_on(run(&input, provider, &NoFrames, &Config::default(), &CancelToken::new(), &mut |_| {}))
}

/// The check that asked for the first correction.
fn caught_by(r: &RunRecord) -> Option<Stage> {
    r.events
        .iter()
        .find_map(|e| if let Event::Correction { check, .. } = e { Some(*check) } else { None })
}

/// Whether the final plan executes and meets the task's success criteria.
fn repaired(f: &Fixture, r: &RunRecord) -> bool {
    if r.result.plan.is_empty() {
        return false;
    }
    let Some(steps) = r
        .result
        .plan
        .iter()
        .map(|s| sim::Step::parse_lowercase(s).ok())
        .collect::<Option<Vec<_>>>()
    else {
        return false;
    };
    f.task.run(&steps).is_ok_and(|g| g.execution.failure.is_none() && g.success.success)
}

fn stage(check: Option<Stage>) -> &'static str {
    match check {
        None => "none",
        Some(Stage::Generate) => "reply",
        Some(s) => s.name(),
    }
}

#[test]
fn every_operator_applies_to_a_builtin_task_and_undoes_exactly() {
    let fixtures = fixtures();
    for op in Operator::ALL {
        let mut applied = 0;
        for f in &fixtures {
            for seed in 0..4 {
                let Some((mutated, m)) = mutation::apply(op, &f.induced, seed) else { continue };
                applied += 1;
                let id = &f.task.id();
                assert_eq!(m.operator, op);
                assert_ne!(mutated, f.induced, "{op} on {id} changed nothing");
                assert_eq!(
                    m.undo(&mutated).as_ref(),
                    Some(&f.induced),
                    "{op} on {id}: {}",
                    m.description
                );
                assert_eq!(
                    mutation::apply(op, &f.induced, seed),
                    Some((mutated, m)),
                    "{op} is deterministic"
                );
            }
        }
        assert!(applied > 0, "{op} applies to no built-in task");
    }
}

#[test]
fn simulated_mistakes_are_labelled_and_repaired_only_from_pointing_feedback() {
    let f = fixtures().into_iter().next().unwrap();
    let provider =
        MistakesProvider::with_operator(0, Operator::UndeclaredPredicate, f.builtin.clone());
    assert!(provider.label().contains("simulated mistakes, seed 0"), "{}", provider.label());
    let scene = Some(&f.task.scenario.scene);
    let context = pipeline::Context::without_host(&NoFrames, &f.demo, scene, None);
    let mut tools = pipeline::checks::tools::Tools::demo_only(&f.demo, scene);
    let mut ask = |q: &Question| block_on(provider.ask(q, &mut tools, context)).unwrap().text;
    let draft = ask(&Question::Generate {
        task: task_text(&f),
        keyframes: Vec::new(),
        previous_error: None,
    });
    assert!(
        draft.starts_with("Simulated mistake (seed 0, `undeclared_predicate`): misspelt"),
        "{draft}"
    );
    let mutated = extract_pddl(&draft, None).unwrap();
    assert_ne!(mutated, f.induced);
    let m = provider.injected().pop().unwrap();
    let correct = |check, feedback: String| Question::Correct {
        task: task_text(&f),
        check,
        domain: mutated.domain.clone(),
        problem: mutated.problem.clone(),
        feedback: pipeline::Feedback::Recorded(feedback),
        frames: Vec::new(),
    };
    // Feedback that names nothing in the files: they come back unchanged.
    let reply = ask(&correct(Stage::Execution, "The robot stopped.".into()));
    assert!(
        reply.starts_with("Simulated correction: the execution check feedback names no part"),
        "{reply}"
    );
    assert_eq!(extract_pddl(&reply, None).unwrap(), mutated);
    // Feedback that names a part the mistake is not in: derived again, it is as it was.
    let reply = ask(&correct(Stage::Feasibility, "The planner returned the empty plan.".into()));
    assert!(reply.contains("the `:goal` section; derived again"), "{reply}");
    assert_eq!(extract_pddl(&reply, None).unwrap(), mutated);
    // The checker's report points into the action with the misspelt predicate: that action
    // is derived again from the demonstration, which is the whole repair.
    let report = pipeline::checks::syntax::check(&mutated);
    assert!(!report.ok);
    let reply = ask(&correct(Stage::Syntax, report.rendered.clone()));
    let action = m.action.clone().unwrap();
    assert!(reply.contains(&format!("derived the action `{action}` again")), "{reply}");
    assert_eq!(extract_pddl(&reply, None).unwrap(), f.induced);
    assert_eq!(provider.injected(), [m]);
}

#[test]
fn a_seed_chooses_among_the_operators_that_apply() {
    let f = fixtures().into_iter().nth(1).unwrap();
    let scene = Some(&f.task.scenario.scene);
    let context = pipeline::Context::without_host(&NoFrames, &f.demo, scene, None);
    let generate =
        Question::Generate { task: task_text(&f), keyframes: Vec::new(), previous_error: None };
    let mut seen = std::collections::BTreeSet::new();
    for seed in 0..16 {
        let provider = MistakesProvider::new(seed, f.builtin.clone());
        let mut tools = pipeline::checks::tools::Tools::demo_only(&f.demo, scene);
        let draft = block_on(provider.ask(&generate, &mut tools, context)).unwrap().text;
        let m = provider.injected();
        assert_eq!(m.len(), 1);
        assert!(draft.contains(&m[0].description), "the draft says what was injected: {draft}");
        seen.insert(m[0].operator);
    }
    assert!(seen.len() >= 5, "{seen:?}");
    // A whole run is labelled as simulated in its record.
    let r = go(&f, &MistakesProvider::new(3, f.builtin.clone()));
    assert!(
        r.provider.starts_with("builtin-mistakes (builtin with simulated mistakes, seed 3"),
        "{}",
        r.provider
    );
}

/// One cell of the study.
struct Cell {
    /// The check that asked for the first correction.
    caught: Option<Stage>,
    /// Whether that correction's feedback names the part the mistake is in.
    localised: bool,
    /// Whether the final files are the clean draft again (the mistake derived away).
    repaired: bool,
    /// Whether the final plan meets the task's success criteria (C after repair).
    aligned: bool,
    description: String,
}

/// The first correction's feedback and the files it was asked about.
fn first_correction(r: &RunRecord) -> Option<(Stage, String, PddlPair)> {
    r.events.iter().find_map(|e| match e {
        Event::Asked {
            question: Question::Correct { check, domain, problem, feedback, .. },
            ..
        } => Some((
            *check,
            feedback.text(),
            PddlPair { domain: domain.clone(), problem: problem.clone() },
        )),
        _ => None,
    })
}

/// Whether `named` (what a feedback names) covers where `m` changed `mutated`.
fn covers(named: &repair::Named, m: &mutation::Mutation, mutated: &PddlPair) -> bool {
    m.edits.iter().all(|e| {
        let text = match e.file {
            mutation::FileKind::Domain => &mutated.domain,
            mutation::FileKind::Problem => &mutated.problem,
        };
        let at = e.at.min(text.len().saturating_sub(1));
        let part = repair::parts(text).into_iter().find(|(_, span)| span.contains(&at));
        let atoms = m.atoms.iter().chain(m.introduced.iter()).map(|a| a.to_ascii_lowercase());
        let atom_named = atoms
            .map(|a| a.split_whitespace().collect::<Vec<_>>().join(" "))
            .any(|a| named.init_atoms.contains(&a));
        named.parts.contains(&repair::Part::File(e.file))
            || part.is_some_and(|(p, _)| named.parts.contains(&p))
            || (m.operator.name().contains("init") && atom_named)
    })
}

/// `files` up to layout and the order of the initial-state atoms: the domain's and the
/// problem's tokens, the `:init` section's atoms as a set.
fn canonical(files: &PddlPair) -> (Vec<String>, Vec<String>, std::collections::BTreeSet<String>) {
    let tokens = |t: &str| -> Vec<String> {
        t.replace('(', " ( ")
            .replace(')', " ) ")
            .split_whitespace()
            .map(str::to_lowercase)
            .collect()
    };
    let mut problem = files.problem.clone();
    let mut init = std::collections::BTreeSet::new();
    if let Some((_, span)) = repair::parts(&files.problem)
        .into_iter()
        .find(|(p, _)| *p == repair::Part::Section(":init".into()))
    {
        let body = &files.problem[span.clone()];
        for atom in body.split('(').skip(2) {
            let atom = atom.split(')').next().unwrap_or("");
            init.insert(atom.split_whitespace().collect::<Vec<_>>().join(" ").to_lowercase());
        }
        problem.replace_range(span, "(:init)");
    }
    (tokens(&files.domain), tokens(&problem), init)
}

/// Per mistake kind or check: cells, detected, localised, repaired, C.
#[derive(Default)]
struct Tally([usize; 5]);

impl Tally {
    fn add(&mut self, c: &Cell) {
        let flags = [true, c.caught.is_some(), c.localised, c.repaired, c.aligned];
        for (n, f) in self.0.iter_mut().zip(flags) {
            *n += usize::from(f);
        }
    }

    fn row(&self, name: &str) -> String {
        let [n, d, l, r, c] = self.0;
        format!("| {name} | {n} | {d} | {l} | {r} | {c} |\n")
    }
}

#[test]
fn mutation_study() {
    let fixtures = fixtures();
    // Every (task, operator) run is independent and deterministic: a few threads share them.
    let jobs: Vec<(usize, usize)> =
        (0..fixtures.len()).flat_map(|t| (0..Operator::ALL.len()).map(move |o| (t, o))).collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get()).min(jobs.len());
    let mut done: Vec<(usize, usize, Option<Cell>)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                s.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&(t, o)) = jobs.get(k) else { return out };
                        let (f, op) = (&fixtures[t], Operator::ALL[o]);
                        let cell = mutation::apply(op, &f.induced, 0).map(|(mutated, m)| {
                            let provider =
                                MistakesProvider::with_operator(0, op, f.builtin.clone());
                            let r = go(f, &provider);
                            assert!(r.provider.contains("simulated mistakes"));
                            assert_eq!(provider.injected(), std::slice::from_ref(&m));
                            let first = first_correction(&r);
                            let localised = first.as_ref().is_some_and(|(check, text, files)| {
                                *files == mutated
                                    && covers(
                                        &repair::localise(*check, text, files, &f.induced),
                                        &m,
                                        &mutated,
                                    )
                            });
                            Cell {
                                caught: caught_by(&r),
                                localised,
                                repaired: r
                                    .result
                                    .files
                                    .as_ref()
                                    .is_some_and(|x| canonical(x) == canonical(&f.induced)),
                                aligned: repaired(f, &r),
                                description: m.description,
                            }
                        });
                        out.push((t, o, cell));
                    }
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    done.sort_by_key(|&(t, o, _)| (t, o));
    let mut columns: Vec<Vec<Option<Cell>>> = (0..fixtures.len()).map(|_| Vec::new()).collect();
    for (t, _, cell) in done {
        columns[t].push(cell);
    }
    let ids: Vec<&str> = fixtures.iter().map(|f| f.task.id()).collect();
    let mut table =
        format!("| operator | {} |\n|---|{}\n", ids.join(" | "), "---|".repeat(ids.len()));
    let flag = |b: bool, yes: &'static str| if b { yes } else { "-" };
    for (i, op) in Operator::ALL.iter().enumerate() {
        let cells: Vec<String> = columns
            .iter()
            .map(|col| match &col[i] {
                None => "n/a".to_string(),
                Some(c) => format!(
                    "{} {}{}{}",
                    stage(c.caught),
                    flag(c.localised, "L"),
                    flag(c.repaired, "R"),
                    flag(c.aligned, "C")
                ),
            })
            .collect();
        table.push_str(&format!("| {op} | {} |\n", cells.join(" | ")));
    }
    let header = "| {} | runs | detected | localised | repaired | C after repair |\n|---|---|---|---|---|---|\n";
    let mut by_kind = header.replace("{}", "mistake kind");
    for (i, op) in Operator::ALL.iter().enumerate() {
        let mut t = Tally::default();
        columns.iter().filter_map(|col| col[i].as_ref()).for_each(|c| t.add(c));
        by_kind.push_str(&t.row(op.name()));
    }
    let mut by_check = header.replace("{}", "first correcting check");
    let mut checks: Vec<Option<Stage>> = Vec::new();
    for c in columns.iter().flatten().flatten() {
        if !checks.contains(&c.caught) {
            checks.push(c.caught);
        }
    }
    for check in checks {
        let mut t = Tally::default();
        columns.iter().flatten().flatten().filter(|c| c.caught == check).for_each(|c| t.add(c));
        by_check.push_str(&t.row(stage(check)));
    }
    eprintln!(
        "\nMutation study (per task: the check that asked for the first correction; L = its feedback names the part the mistake is in, R = the final files are the clean draft again (up to layout and the order of :init), C = the final plan meets the task's success criteria):\n{table}\nBy mistake kind:\n{by_kind}\nBy check:\n{by_check}"
    );
    for (f, col) in fixtures.iter().zip(&columns) {
        for (op, cell) in Operator::ALL.iter().zip(col) {
            if let Some(c) = cell {
                eprintln!("  {} / {op}: {}", f.task.id(), c.description);
            }
        }
    }
    for (f, col) in fixtures.iter().zip(&columns) {
        let id = &f.task.id();
        for (op, cell) in Operator::ALL.iter().zip(col) {
            let Some(c) = cell else { continue };
            let what = format!(
                "{id} / {op}: {} (caught by {}, localised {}, repaired {}, C {})",
                c.description,
                stage(c.caught),
                c.localised,
                c.repaired,
                c.aligned
            );
            match op {
                Operator::SyntaxSlip | Operator::UndeclaredPredicate | Operator::WrongArity => {
                    assert_eq!(c.caught, Some(Stage::Syntax), "{what}");
                    // A diagnostic points at where it is: always localised and repaired.
                    assert!(c.localised && c.repaired, "{what}");
                }
                Operator::TrivialGoal => assert_eq!(c.caught, Some(Stage::Feasibility), "{what}"),
                _ => {}
            }
            // Feedback that names the part is enough to repair it from the demonstration,
            // and a repaired draft is the clean one, which does the task.
            if c.localised {
                assert!(c.repaired, "{what}");
            }
            if c.repaired {
                assert!(c.aligned, "{what}");
            }
            // A mistake no check catches is one the plan does not suffer from.
            if c.caught.is_none() {
                assert!(c.aligned, "{what}");
            }
        }
    }
}
