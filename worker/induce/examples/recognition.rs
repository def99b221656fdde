//! Recognition against the annotations: for every built-in task and seeds `0..N` (the first
//! argument, 10 by default), a human-styled demonstration is recorded, its steps are
//! recognised without the annotations, and the table says how many annotated steps were
//! found in order (a longest common subsequence), with the time recognition took.
//!
//! With `--perturbed`, each demonstration is recorded in its scene with the free objects'
//! placements changed by the seed (`sim::Scenario::perturbed`).
//!
//! `cargo run --release -p induce --example recognition [SEEDS] [--perturbed]`

#![allow(clippy::unwrap_used, clippy::print_stdout, clippy::print_stderr)] // A measuring script.

use grading::builtin_tasks;
use record::Style;

fn lcs(a: &[String], b: &[String]) -> usize {
    let mut row = vec![0usize; b.len() + 1];
    for x in a {
        let mut prev = 0;
        for (j, y) in b.iter().enumerate() {
            let here = row[j + 1];
            row[j + 1] = if x == y { prev + 1 } else { row[j + 1].max(row[j]) };
            prev = here;
        }
    }
    row[b.len()]
}

fn main() {
    let seeds: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let perturbed = std::env::args().any(|a| a == "--perturbed");
    println!(
        "| task | seeds | annotated steps | found in order | extra steps | exact plans | ms per demo |"
    );
    println!("|---|---|---|---|---|---|---|");
    let (mut all_truth, mut all_found) = (0, 0);
    for task in builtin_tasks().unwrap() {
        let (mut truth_n, mut found_n, mut extra, mut exact, mut ms) = (0, 0, 0, 0, 0.0);
        for seed in 0..seeds {
            let task = if perturbed {
                grading::Task {
                    scenario: task.scenario.perturbed(seed),
                    grading: task.grading.clone(),
                }
            } else {
                task.clone()
            };
            let file = match record::record_without_images(&task, seed, &Style::human(), 1.0) {
                Ok(f) => f,
                Err(e) => {
                    eprintln!("{} seed {seed}: not recorded: {e}", task.id());
                    continue;
                }
            };
            let scene = induce::scene_of(&file.demo).unwrap();
            let t = std::time::Instant::now();
            let found = induce::recognize(&file.demo, &scene).unwrap();
            ms += t.elapsed().as_secs_f64() * 1000.0;
            let truth: Vec<String> =
                file.annotations.steps.iter().map(|s| s.step.clone()).collect();
            let plan = found.plan();
            let common = lcs(&truth, &plan);
            truth_n += truth.len();
            found_n += common;
            extra += plan.len() - common;
            exact += usize::from(plan == truth);
            if plan != truth {
                eprintln!(
                    "{} seed {seed}: {:?}\n  truth {:?}\n  notes {:?}",
                    task.id(),
                    plan,
                    truth,
                    found.notes
                );
            }
        }
        all_truth += truth_n;
        all_found += found_n;
        println!(
            "| {} | {seeds} | {truth_n} | {found_n} ({:.1} %) | {extra} | {exact} of {seeds} | {:.0} |",
            task.id(),
            100.0 * found_n as f64 / truth_n as f64,
            ms / seeds as f64
        );
    }
    println!(
        "| all | | {all_truth} | {all_found} ({:.1} %) | | | |",
        100.0 * all_found as f64 / all_truth as f64
    );
}
