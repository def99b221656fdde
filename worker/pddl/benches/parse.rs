//! Parser throughput on the concatenated problems of a benchmark folder.
//!
//! `PDDL_ART_BENCHMARKS=../shared/benchmarks cargo bench -p pddl --bench parse`
//! (without the variable, the project's own fixtures under `test_data/` are used).

use std::path::{Path, PathBuf};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            collect(&p, out);
        } else if p.extension().is_some_and(|x| x == "pddl") {
            out.push(p);
        }
    }
}

fn problems() -> String {
    let dir = std::env::var("PDDL_ART_BENCHMARKS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("test_data"));
    let mut files = Vec::new();
    collect(&dir, &mut files);
    files.sort();
    let mut all = String::new();
    for f in files {
        let Ok(text) = std::fs::read_to_string(&f) else { continue };
        let head: String = text.chars().take(400).collect::<String>().to_ascii_lowercase();
        if head.contains("(problem") {
            all.push_str(&text);
            all.push('\n');
        }
    }
    all
}

fn bench(c: &mut Criterion) {
    let text = problems();
    let mut group = c.benchmark_group("parse");
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.sample_size(20);
    group.bench_function("tokenize", |b| b.iter(|| pddl::lexer::tokenize(&text).len()));
    group.bench_function("parse_problems", |b| {
        b.iter_with_large_drop(|| pddl::parse_pddl_all(&text, pddl::FileRole::Problem))
    });
    group.bench_function("parse_and_drop_problems", |b| {
        b.iter(|| pddl::parse_pddl_all(&text, pddl::FileRole::Problem).value.len())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
