//! Subsequence DTW throughput in cells (demo samples × query samples) per second.
//!
//! `cargo bench -p dtw --bench dtw`. Criterion reports "elements/s", one element per cell.
//! Two groups measure the same work: `wall` by the wall clock (criterion's default) and, on
//! Linux, `cpu` by the benchmark thread's own CPU time (`/proc/thread-self/schedstat`), which
//! stays meaningful on a machine shared with other jobs.

// Criterion is native only; in wasm this target is empty (the workload itself,
// `synthetic_workload`, runs anywhere).
#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_main!(native::benches);

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::time::Duration;

    use criterion::{Criterion, Throughput, criterion_group};
    use dtw::{Weights, subsequence_dtw};
    use test_support::synthetic_workload;

    /// Workloads as (demo samples, query samples).
    const SIZES: [(usize, usize); 2] = [(20_000, 400), (100_000, 100)];

    /// Nanoseconds this thread has run on a CPU, if the kernel tells.
    fn thread_cpu_ns() -> Option<u64> {
        let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
        text.split_whitespace().next()?.parse().ok()
    }

    pub fn bench(c: &mut Criterion) {
        let weights = Weights::default();
        let cpu_clock = thread_cpu_ns().is_some();
        for (clock, by_cpu) in [("wall", false), ("cpu", true)] {
            if by_cpu && !cpu_clock {
                continue;
            }
            let mut group = c.benchmark_group(format!("subsequence_dtw_{clock}"));
            group.sample_size(20).measurement_time(Duration::from_secs(4));
            for (n, m) in SIZES {
                let (demo, query) = synthetic_workload(n, m, 1);
                group.throughput(Throughput::Elements((n * m) as u64));
                let run = || subsequence_dtw(&demo, &query, &weights).map(|r| r.cost);
                group.bench_function(format!("n{n}_m{m}"), |b| {
                    if by_cpu {
                        b.iter_custom(|iters| {
                            let start_ns = thread_cpu_ns().unwrap_or(0);
                            for _ in 0..iters {
                                let _ = std::hint::black_box(run());
                            }
                            Duration::from_nanos(
                                thread_cpu_ns().unwrap_or(0).saturating_sub(start_ns),
                            )
                        })
                    } else {
                        b.iter(run)
                    }
                });
            }
            group.finish();
        }
    }

    criterion_group!(benches, bench);
}
