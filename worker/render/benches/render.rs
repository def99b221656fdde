//! Time of one 512x384 frame of the table-top scene (draw and readback) and of the CPU
//! batching alone.
//!
//! `cargo bench -p render --bench render` (natively; needs an adapter such as lavapipe).

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use criterion::{Criterion, criterion_group};
    use render::{Renderer, batch::Batch};
    use test_support::table_top_scene;

    fn bench(c: &mut Criterion) {
        let scene = table_top_scene(512, 384);
        let mut group = c.benchmark_group("render");
        group.bench_function("batch_table_top", |b| b.iter(|| Batch::build(&scene)));
        match Renderer::new_headless() {
            Ok(mut renderer) => {
                group.bench_function("frame_512x384", |b| b.iter(|| renderer.render(&scene)));
            }
            Err(error) => panic!("no GPU adapter for the render benchmark: {error}"),
        }
        group.finish();
    }

    criterion_group!(benches, bench);
}

#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_main!(native::benches);

#[cfg(target_arch = "wasm32")]
fn main() {
    // The benchmark needs a native adapter.
}
