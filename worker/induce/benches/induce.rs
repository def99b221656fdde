//! Inducing PDDL from the longest task's demonstration (cooking prep II, 44 annotated
//! steps, about 6000 samples), and evaluating the vocabulary on every sample.
//!
//! `cargo bench -p induce --bench induce`.

// Criterion is native only; in wasm this target is empty.
#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_main!(native::benches);

#[cfg(not(target_arch = "wasm32"))]
mod native {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // A benchmark fails by panicking.

    use criterion::{Criterion, criterion_group};
    use record::draft;
    use record::{Style, record};

    fn longest_demo() -> demo::DemoFile {
        let task = grading::builtin_task("cooking-prep-2").unwrap();
        let rec = record(&task, 0, &Style::human()).unwrap();
        let d = draft(&task, &rec, 1.0);
        let frames = vec![Vec::new(); d.frame_samples.len()];
        d.finish(frames).unwrap()
    }

    fn bench(c: &mut Criterion) {
        let demo::DemoFile { demo, annotations } = longest_demo();
        let scene = induce::scene_of(&demo);
        c.bench_function("induce cooking-prep-2", |b| {
            b.iter(|| induce::induce(&demo, &annotations, scene.as_ref()).unwrap())
        });
        c.bench_function("states cooking-prep-2 (every sample)", |b| {
            b.iter(|| induce::states(&demo, &annotations, scene.as_ref()).unwrap())
        });
    }

    criterion_group! {
        name = benches;
        config = Criterion::default().sample_size(20);
        targets = bench
    }
}
