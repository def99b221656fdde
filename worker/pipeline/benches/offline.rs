//! An offline PDDL-ART run (built-in provider, full method) end to end, from a recorded demo
//! to the final files and plan, rendering excluded: `cargo bench -p pipeline --bench offline`.
//! The target: cooking prep II under 2 s natively (wasm: `worker/web/bench-pipeline.mjs`).

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_main!(native::benches);

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::time::Duration;

    use criterion::{Criterion, criterion_group};
    use pipeline::run::at_once;
    use pipeline::{BuiltinProvider, Config, Input};

    pub fn bench(c: &mut Criterion) {
        let mut group = c.benchmark_group("offline_run");
        group.sample_size(10).measurement_time(Duration::from_secs(20));
        for id in ["check-oil", "oil-change", "cooking-prep-2"] {
            let Ok(task) = grading::builtin_task(id) else { continue };
            let Ok(demo::DemoFile { demo, annotations }) =
                record::record_without_images(&task, 0, &record::Style::human(), 5.0)
            else {
                continue;
            };
            let input = Input::new(&demo, Some(&task.scenario));
            group.bench_function(id, |b| {
                b.iter(|| {
                    let provider = BuiltinProvider::oracle(annotations.clone());
                    at_once(&input, &provider, &Config::default())
                })
            });
        }
        group.finish();
    }

    criterion_group!(benches, bench);
}
