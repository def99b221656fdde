//! wgpu renderer of simulated scenes: offscreen to PNG natively, WebGL2 in the browser.
//!
//! The input is a [`scene::Scene`]: plain, serde-serialisable data from the `scene` crate
//! (primitives with poses and colours, a camera, lights, a background). A [`Renderer`] draws
//! it with a depth buffer, back-face culling, 4x multisampling where available and Lambert
//! plus ambient shading, and returns an [`Image`] (RGBA8, sRGB, rows from the top) that
//! encodes to PNG and compares against goldens with [`Image::diff`].
//!
//! **API boundary.** Only edge crates (CLI, app) depend on this crate. With
//! `default-features = false` (no `gpu` feature) it is just tessellation, batching, images
//! and image diffs, and pulls in no wgpu. The scene types themselves (shapes, poses,
//! cameras, lights) are the `scene` crate's.
//!
//! ```
//! let scene = render::table_top_scene(64, 48);
//! let pixel = scene.camera.project_to_pixel(scene.camera.target_m).unwrap();
//! assert!((pixel[0] - 31.5).abs() < 1e-3 && (pixel[1] - 23.5).abs() < 1e-3);
//! ```

pub mod batch;
mod demo;
pub mod error;
#[cfg(feature = "gpu")]
mod gpu;
pub mod image;
pub mod image_diff;
pub mod mesh;

pub use demo::table_top_scene;
pub use error::RenderError;
#[cfg(feature = "gpu")]
pub use gpu::Renderer;
pub use image::Image;
pub use image_diff::ImageDiff;
pub use mesh::Mesh;
