//! Test and benchmark support (rust-analyzer's `test-utils` is the model): what tests,
//! benchmarks and examples share, kept out of the libraries' public APIs. Only
//! dev-dependencies (and benchmark entry points behind a feature) name this crate; the
//! crate-graph test holds that.
//!
//! - [`table_top_scene`]: a fixed scene for golden images, smoke tests and the render demo;
//! - [`ImageDiff`]: how much two images differ, for golden-image comparisons;
//! - [`synthetic_workload`], [`planted_workload`]: deterministic trajectories with a planted
//!   segment, for the DTW tests and benchmarks (natively and in wasm);
//! - [`fake_http`]: a scripted HTTP/1.1 server on loopback (native only) that the client
//!   tests of `vlm-http` and the CLI talk to.

mod dtw_workload;
#[cfg(not(target_arch = "wasm32"))]
pub mod fake_http;
mod image_diff;
mod scenes;

pub use dtw_workload::{PlantedWorkload, planted_workload, synthetic_workload};
pub use image_diff::ImageDiff;
pub use scenes::table_top_scene;
