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
    let lm = LandmarkCount::new(&task);
    println!(
        "landmarks: {} ({} disjunctive), {} orderings, {:.3} s",
        lm.graph().len(),
        lm.graph().nodes.iter().filter(|l| l.props.len() > 1).count(),
        lm.graph().n_orderings(),
        start.elapsed().as_secs_f64()
    );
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
