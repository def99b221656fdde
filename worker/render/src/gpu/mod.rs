//! The GPU side: wgpu pipelines, render targets and the [`Renderer`].

#[cfg(target_arch = "wasm32")]
mod canvas;
mod pipeline;
mod renderer;
mod targets;

pub use renderer::Renderer;
