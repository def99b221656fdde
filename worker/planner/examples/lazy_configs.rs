//! Lazy greedy search on one task with FF alone and with FF and the landmark count
//! (lama-first's combination), for comparing what the landmarks change:
//! `cargo run --release -p planner --example lazy_configs DOMAIN PROBLEM [MAX_EVALUATIONS]`.

#![allow(clippy::print_stdout, clippy::print_stderr)] // A measuring script.

use std::time::Instant;

use planner::heuristics::ff::FfHeuristic;
use planner::heuristics::landmarks::LandmarkCount;
use planner::heuristics::relaxed::CostModel;
use planner::search::lazy::{LazyConfig, lazy_search};
use planner::search::{Budget, Outcome, Unlimited};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: lazy_configs DOMAIN PROBLEM [MAX_EVALUATIONS]");
        std::process::exit(2);
    }
    let read = |p: &str| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{p}: {e}"));
    let (d, p) = (read(&args[1]), read(&args[2]));
    let a = pddl::analyze(pddl::Input { domain: &d, problem: Some(&p), plan: None });
    let Some(problem) = a.problem.as_ref() else { panic!("no problem") };
    let task = planner::ground(&a.domain, problem).unwrap_or_else(|e| panic!("{e}"));
    let max_evaluations = args.get(3).and_then(|s| s.parse().ok()).or(Some(2_000_000));
    let config = LazyConfig { weight: None, bound: None, max_evaluations };
    let start = Instant::now();
    let mutexes = planner::mutex::MutexGroups::find(&task);
    let vars = mutexes.variables();
    println!(
        "mutex groups: {} (largest {}), {} variables over {} of {} facts, {:.3} s",
        mutexes.groups.len(),
        mutexes.groups.iter().map(Vec::len).max().unwrap_or(0),
        vars.len(),
        vars.iter().map(Vec::len).sum::<usize>(),
        task.n_facts(),
        start.elapsed().as_secs_f64()
    );
    let start = Instant::now();
    let lm = LandmarkCount::new(&task);
    println!(
        "landmarks: {} ({} disjunctive), {} orderings, {:.3} s",
        lm.graph().len(),
        lm.graph().nodes.iter().filter(|l| l.props.len() > 1).count(),
        lm.graph().n_orderings(),
        start.elapsed().as_secs_f64()
    );
    if std::env::var_os("LANDMARKS").is_some() {
        // One line per landmark, its facts ("not" for a negated one).
        for l in &lm.graph().nodes {
            let names: Vec<String> = l
                .props
                .iter()
                .map(|&p| task.facts.get(p as usize).cloned().unwrap_or_else(|| format!("not-{p}")))
                .collect();
            eprintln!("landmark {}", names.join(" | "));
        }
    }
    for (name, with_lm) in [("ff", false), ("ff+landmarks", true)] {
        let start = Instant::now();
        let mut ff = FfHeuristic::new(&task, CostModel::Unit);
        let r = lazy_search(
            &task,
            &mut ff,
            with_lm.then_some(&lm),
            config,
            Budget::default(),
            &mut Unlimited,
        );
        let what = match &r.outcome {
            Outcome::Plan { ops, .. } => format!("plan of {}", ops.len()),
            other => format!("{other:?}"),
        };
        println!(
            "{name:>13}: {what}, {} evaluated, {:.3} s",
            r.stats.evaluated,
            start.elapsed().as_secs_f64()
        );
    }
}
