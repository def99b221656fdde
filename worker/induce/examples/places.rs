//! What the trajectory shows of each built-in task's places (`induce::learn_places` on the
//! steps the recogniser finds), and the atoms that hold at the first sample with them:
//! `cargo run --release -p induce --example places [SEED] [--perturbed]`.

#![allow(clippy::unwrap_used, clippy::print_stdout, clippy::print_stderr)] // A measuring script.

use grading::builtin_tasks;
use record::Style;

fn main() {
    let seed: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    let perturbed = std::env::args().any(|a| a == "--perturbed");
    for task in builtin_tasks().unwrap() {
        let task = if perturbed {
            grading::Task { scenario: task.scenario.perturbed(seed), grading: task.grading.clone() }
        } else {
            task
        };
        let file = match record::record_without_images(&task, seed, &Style::human(), 1.0) {
            Ok(f) => f,
            Err(e) => {
                eprintln!("{} seed {seed}: not recorded: {e}", task.id());
                continue;
            }
        };
        let scene = induce::scene_of(&file.demo).unwrap();
        let steps = induce::recognize(&file.demo, &scene).unwrap().segments();
        let places = induce::learn_places(&file.demo, &steps).unwrap();
        println!("## {} (seed {seed})", task.id());
        for line in places.describe() {
            println!("- {line}");
        }
        let states =
            induce::states_with(&file.demo, &steps, induce::Places::Learned(&places)).unwrap();
        let first: Vec<String> = states[0].atoms.iter().map(ToString::to_string).collect();
        let last: Vec<String> =
            states.last().unwrap().atoms.iter().map(ToString::to_string).collect();
        println!("- first sample: {}", first.join(" "));
        println!("- last sample: {}", last.join(" "));
    }
}
