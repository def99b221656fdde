//! wgpu renderer of simulated scenes: offscreen to PNG natively, WebGL2 in the browser.
//!
//! The input is a [`scene::Scene`]: plain, serde-serialisable data from the `scene` crate
//! (primitives with poses and colours, a camera, lights, a background). A [`Renderer`] draws
//! it with a depth buffer, back-face culling, 4x multisampling where available and Lambert
//! plus ambient shading, and returns an [`Image`] (RGBA8, sRGB, rows from the top) that
//! encodes to PNG (golden comparisons use `test_support::ImageDiff`).
//!
//! **API boundary.** Only edge crates (CLI, app) depend on this crate. With
//! `default-features = false` (no `gpu` feature) it is just tessellation, batching, images
//! and pulls in no wgpu. The scene types themselves (shapes, poses,
//! cameras, lights) are the `scene` crate's.
//!
//! ```
//! let scene = test_support::table_top_scene(64, 48);
//! let batch = render::batch::Batch::build(&scene).unwrap();
//! assert!(batch.vertex_count() > 0);
//! ```

pub mod batch;
pub mod error;
#[cfg(feature = "gpu")]
mod gpu;
pub mod image;
pub mod mesh;

pub use error::RenderError;
#[cfg(feature = "gpu")]
pub use gpu::Renderer;
pub use image::Image;
pub use mesh::Mesh;
