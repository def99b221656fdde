//! The wgpu renderer: a device, pipelines and cached buffers that turn scenes into images.

use std::{
    future::Future,
    sync::{Arc, Mutex},
    task::{Context, Poll},
};

use super::{
    pipeline::{DEPTH_FORMAT, Pipeline},
    targets::Targets,
};
use scene::Scene;

use crate::{
    batch::{Batch, UNIFORM_BYTES},
    error::RenderError,
    image::Image,
};

/// The colour format of offscreen images: 8-bit sRGB, so blending and the clear colour
/// happen in linear light and the bytes read back are sRGB.
const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Multisampling wanted when the adapter supports it.
const WANTED_SAMPLE_COUNT: u32 = 4;

/// Draws [`Scene`]s with wgpu. Natively it renders offscreen on any adapter, including the
/// CPU ones (Mesa lavapipe on Vulkan, llvmpipe on GL); in the browser it uses WebGL2.
///
/// A renderer keeps its textures and buffers between frames and reallocates them only when
/// the image size or the scene's size grows. Errors the GPU reports while drawing are
/// returned as [`RenderError::Gpu`], never panics.
#[derive(Debug)]
pub struct Renderer {
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    adapter_info: wgpu::AdapterInfo,
    max_side_px: u32,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    pub(super) bind_group_layout: wgpu::BindGroupLayout,
    offscreen: Pipeline,
    targets: Option<Targets>,
    geometry: Option<Geometry>,
    uncaptured: Arc<Mutex<Option<String>>>,
    #[cfg(target_arch = "wasm32")]
    pub(super) canvas: Option<super::canvas::CanvasTarget>,
}

/// Vertex and index buffers with room for at least the current scene.
#[derive(Debug)]
struct Geometry {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
}

/// Polls a future once; wgpu-core's error scopes and requests complete immediately.
pub(super) fn poll_now<F: Future>(future: F) -> Option<F::Output> {
    let future = std::pin::pin!(future);
    match future.poll(&mut Context::from_waker(std::task::Waker::noop())) {
        Poll::Ready(output) => Some(output),
        Poll::Pending => None,
    }
}

/// Where one frame is drawn.
pub(super) struct FrameTarget<'a> {
    /// The pipelines for the target's format and sample count.
    pub pipeline: &'a Pipeline,
    /// The single-sampled view that ends up holding the image.
    pub color_view: &'a wgpu::TextureView,
    /// The multisampled view drawn into, resolved into `color_view`.
    pub msaa_view: Option<&'a wgpu::TextureView>,
    /// The depth view (same sample count as the pipeline).
    pub depth_view: &'a wgpu::TextureView,
}

impl Renderer {
    /// A renderer on the first adapter wgpu offers (honouring `WGPU_BACKEND`, for example
    /// `WGPU_BACKEND=gl`), falling back to a software adapter. Blocks until it is ready.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] when no adapter exists (install Mesa's lavapipe:
    /// `apt-get install mesa-vulkan-drivers`), [`RenderError::RequestDevice`] when the adapter
    /// refuses a device.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new_headless() -> Result<Renderer, RenderError> {
        pollster::block_on(Renderer::new_headless_async())
    }

    /// The asynchronous form of [`Renderer::new_headless`].
    ///
    /// # Errors
    /// As [`Renderer::new_headless`].
    #[cfg(not(target_arch = "wasm32"))]
    pub async fn new_headless_async() -> Result<Renderer, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let mut options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::None,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        };
        let adapter = match instance.request_adapter(&options).await {
            Ok(adapter) => adapter,
            Err(first) => {
                options.force_fallback_adapter = true;
                instance.request_adapter(&options).await.map_err(|fallback| {
                    RenderError::NoAdapter { reason: format!("{first}; fallback: {fallback}") }
                })?
            }
        };
        Renderer::from_adapter(&adapter).await
    }

    /// A renderer on a chosen adapter.
    ///
    /// # Errors
    /// [`RenderError::RequestDevice`] when the adapter refuses a device.
    pub async fn from_adapter(adapter: &wgpu::Adapter) -> Result<Renderer, RenderError> {
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("render::device"),
                required_features: wgpu::Features::empty(),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..wgpu::DeviceDescriptor::default()
            })
            .await
            .map_err(|e| RenderError::RequestDevice { reason: e.to_string() })?;
        // The default handler panics; keep the first uncaptured error to report instead.
        let uncaptured = Arc::new(Mutex::new(None));
        let sink = Arc::clone(&uncaptured);
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            if let Ok(mut slot) = sink.lock() {
                slot.get_or_insert_with(|| error.to_string());
            }
        }));
        let sample_count = supported_sample_count(adapter, OFFSCREEN_FORMAT);
        let scope = ErrorScopes::push(&device);
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render::globals_layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(UNIFORM_BYTES),
                },
                count: None,
            }],
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::globals"),
            size: UNIFORM_BYTES,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render::globals_group"),
            layout: &bind_group_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
        });
        let offscreen = Pipeline::new(&device, &bind_group_layout, OFFSCREEN_FORMAT, sample_count);
        scope.pop()?;
        let max_side_px = device.limits().max_texture_dimension_2d;
        let renderer = Renderer {
            device,
            queue,
            adapter_info: adapter.get_info(),
            max_side_px,
            uniforms,
            bind_group,
            bind_group_layout,
            offscreen,
            targets: None,
            geometry: None,
            uncaptured,
            #[cfg(target_arch = "wasm32")]
            canvas: None,
        };
        renderer.take_uncaptured()?;
        Ok(renderer)
    }

    /// The adapter's name, type, backend and driver, for logs (for example
    /// `llvmpipe (LLVM 15.0.6, 256 bits) (Cpu) on vulkan, driver llvmpipe Mesa 22.3.6 ...`).
    #[must_use]
    pub fn adapter_summary(&self) -> String {
        let info = &self.adapter_info;
        let driver = if info.driver.is_empty() {
            String::new()
        } else {
            format!(", driver {} {}", info.driver, info.driver_info)
        };
        format!("{} ({:?}) on {}{}", info.name, info.device_type, info.backend, driver.trim_end())
    }

    /// The samples per pixel of offscreen images (4 when the adapter supports it, else 1).
    #[must_use]
    pub fn sample_count(&self) -> u32 {
        self.offscreen.sample_count
    }

    /// Draws `scene` offscreen and reads the pixels back, blocking until they arrive.
    ///
    /// # Errors
    /// [`RenderError::InvalidScene`] for a scene that cannot be drawn (including an image
    /// larger than the device allows), [`RenderError::Gpu`] or [`RenderError::Readback`]
    /// when the GPU fails. In the browser the GPU may not have finished within one call,
    /// which is a [`RenderError::Readback`]; use `render_async` (browser only) there.
    pub fn render(&mut self, scene: &Scene) -> Result<Image, RenderError> {
        let readback = self.submit_offscreen(scene)?;
        let (sender, receiver) = std::sync::mpsc::channel();
        readback.map(move |result| {
            // The receiver outlives the poll below; a closed channel needs no handling.
            let _ = sender.send(result);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback { reason: e.to_string() })?;
        match receiver.try_recv() {
            Ok(Ok(())) => self.finish_readback(),
            Ok(Err(e)) => Err(RenderError::Readback { reason: e.to_string() }),
            Err(_) => {
                // Cancel the pending mapping so the next frame can use the buffer again.
                if let Some(targets) = &self.targets {
                    targets.readback.unmap();
                }
                Err(RenderError::Readback {
                    reason: "the GPU has not finished the frame (in a browser use render_async)"
                        .to_owned(),
                })
            }
        }
    }

    /// Draws `scene` offscreen and reads the pixels back, awaiting `yield_now()` between
    /// polls of the device (in a browser, a `setTimeout(0)` promise that lets WebGL finish).
    ///
    /// # Errors
    /// As [`Renderer::render`].
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    pub(super) async fn render_yielding<Y, F>(
        &mut self,
        scene: &Scene,
        mut yield_now: Y,
    ) -> Result<Image, RenderError>
    where
        Y: FnMut() -> F,
        F: Future<Output = ()>,
    {
        let readback = self.submit_offscreen(scene)?;
        let slot: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>> =
            Arc::new(Mutex::new(None));
        let sink = Arc::clone(&slot);
        readback.map(move |result| {
            if let Ok(mut slot) = sink.lock() {
                *slot = Some(result);
            }
        });
        loop {
            self.device
                .poll(wgpu::PollType::Poll)
                .map_err(|e| RenderError::Readback { reason: e.to_string() })?;
            let done = slot.lock().ok().and_then(|mut s| s.take());
            match done {
                Some(Ok(())) => return self.finish_readback(),
                Some(Err(e)) => return Err(RenderError::Readback { reason: e.to_string() }),
                None => yield_now().await,
            }
        }
    }

    /// Validates and uploads the scene, draws it, and records the copy to the readback
    /// buffer; returns a handle that starts mapping it.
    fn submit_offscreen(&mut self, scene: &Scene) -> Result<PendingReadback, RenderError> {
        let batch = Batch::build(scene)?;
        let size = self.checked_size(scene)?;
        let scope = ErrorScopes::push(&self.device);
        if self.targets.as_ref().is_none_or(|t| (t.width_px, t.height_px) != size) {
            self.targets = None;
            self.targets = Some(Targets::new(
                &self.device,
                size,
                self.offscreen.format,
                self.offscreen.sample_count,
            ));
        }
        self.upload(&batch, self.offscreen.format.is_srgb());
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("render::frame"),
        });
        let Some(targets) = self.targets.as_ref() else {
            return Err(RenderError::Gpu { reason: "render targets are missing".to_owned() });
        };
        let frame = FrameTarget {
            pipeline: &self.offscreen,
            color_view: &targets.color_view,
            msaa_view: targets.msaa_view.as_ref(),
            depth_view: &targets.depth_view,
        };
        self.encode_pass(&mut encoder, &frame, &batch);
        targets.copy_to_readback(&mut encoder);
        self.queue.submit([encoder.finish()]);
        scope.pop()?;
        self.take_uncaptured()?;
        Ok(PendingReadback { buffer: targets.readback.clone() })
    }

    /// Reads the mapped readback buffer into an image and unmaps it.
    fn finish_readback(&self) -> Result<Image, RenderError> {
        let Some(targets) = self.targets.as_ref() else {
            return Err(RenderError::Readback { reason: "render targets are missing".to_owned() });
        };
        let rgba = {
            let view = targets
                .readback
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback { reason: e.to_string() })?;
            targets.unpad(&view)
        };
        targets.readback.unmap();
        let image = Image { width: targets.width_px, height: targets.height_px, rgba };
        if !image.is_consistent() {
            return Err(RenderError::Readback { reason: "the readback is too short".to_owned() });
        }
        Ok(image)
    }

    /// The camera's image size, if the device can draw it.
    pub(super) fn checked_size(&self, scene: &Scene) -> Result<(u32, u32), RenderError> {
        let (w, h) = (scene.camera.width_px, scene.camera.height_px);
        if w > self.max_side_px || h > self.max_side_px {
            return Err(RenderError::invalid(format!(
                "the image is {w}x{h} pixels; this device draws at most {0}x{0}",
                self.max_side_px
            )));
        }
        Ok((w, h))
    }

    /// Writes the batch's uniforms, vertices and indices, growing the buffers if needed.
    pub(super) fn upload(&mut self, batch: &Batch, target_is_srgb: bool) {
        self.queue.write_buffer(&self.uniforms, 0, &batch.uniform_bytes(!target_is_srgb));
        let vertex_bytes = batch.vertex_bytes.len() as u64;
        let index_bytes = batch.indices.len() as u64 * 4;
        let fits = self
            .geometry
            .as_ref()
            .is_some_and(|g| g.vertices.size() >= vertex_bytes && g.indices.size() >= index_bytes);
        if !fits {
            let buffer = |label: &str, bytes: u64, usage: wgpu::BufferUsages| {
                self.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: bytes.max(1 << 16).next_power_of_two(),
                    usage: usage | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            };
            self.geometry = Some(Geometry {
                vertices: buffer("render::vertices", vertex_bytes, wgpu::BufferUsages::VERTEX),
                indices: buffer("render::indices", index_bytes, wgpu::BufferUsages::INDEX),
            });
        }
        if let Some(geometry) = &self.geometry {
            if vertex_bytes > 0 {
                self.queue.write_buffer(&geometry.vertices, 0, &batch.vertex_bytes);
            }
            if index_bytes > 0 {
                let bytes: Vec<u8> = batch.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
                self.queue.write_buffer(&geometry.indices, 0, &bytes);
            }
        }
    }

    /// Records the render pass: clear, opaque primitives, then translucent ones.
    pub(super) fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        frame: &FrameTarget<'_>,
        batch: &Batch,
    ) {
        let [r, g, b] = batch.clear_rgb(frame.pipeline.format.is_srgb());
        let (view, resolve_target) = match frame.msaa_view {
            Some(msaa) => (msaa, Some(frame.color_view)),
            None => (frame.color_view, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("render::pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                    // The multisampled texture is only needed until it is resolved.
                    store: if resolve_target.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: frame.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let n_indices = u32::try_from(batch.indices.len()).unwrap_or(u32::MAX);
        let Some(geometry) = &self.geometry else { return };
        if n_indices == 0 {
            return;
        }
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, geometry.vertices.slice(..));
        pass.set_index_buffer(geometry.indices.slice(..), wgpu::IndexFormat::Uint32);
        let opaque = batch.opaque_index_count.min(n_indices);
        if opaque > 0 {
            pass.set_pipeline(&frame.pipeline.opaque);
            pass.draw_indexed(0..opaque, 0, 0..1);
        }
        if n_indices > opaque {
            pass.set_pipeline(&frame.pipeline.translucent);
            pass.draw_indexed(opaque..n_indices, 0, 0..1);
        }
    }

    /// The first error the GPU reported outside an error scope, if any.
    pub(super) fn take_uncaptured(&self) -> Result<(), RenderError> {
        match self.uncaptured.lock().ok().and_then(|mut slot| slot.take()) {
            Some(reason) => Err(RenderError::Gpu { reason }),
            None => Ok(()),
        }
    }
}

/// The sample count to use for a colour format (with the depth format): 4 if supported.
pub(super) fn supported_sample_count(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> u32 {
    let supports = |f: wgpu::TextureFormat| {
        adapter.get_texture_format_features(f).flags.sample_count_supported(WANTED_SAMPLE_COUNT)
    };
    if supports(format) && supports(DEPTH_FORMAT) { WANTED_SAMPLE_COUNT } else { 1 }
}

/// A readback buffer whose copy has been submitted.
struct PendingReadback {
    buffer: wgpu::Buffer,
}

impl PendingReadback {
    /// Starts mapping the buffer; `done` runs when the mapping succeeds or fails.
    fn map(
        self,
        done: impl FnOnce(Result<(), wgpu::BufferAsyncError>) + wgpu::WasmNotSend + 'static,
    ) {
        self.buffer.map_async(wgpu::MapMode::Read, .., done);
    }
}

/// Validation and out-of-memory error scopes around a group of GPU calls.
pub(super) struct ErrorScopes {
    validation: wgpu::ErrorScopeGuard,
    out_of_memory: wgpu::ErrorScopeGuard,
}

impl ErrorScopes {
    /// Opens the scopes.
    pub fn push(device: &wgpu::Device) -> ErrorScopes {
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out_of_memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        ErrorScopes { validation, out_of_memory }
    }

    /// Closes the scopes and returns the first error they caught.
    pub fn pop(self) -> Result<(), RenderError> {
        let out_of_memory = poll_now(self.out_of_memory.pop()).flatten();
        let validation = poll_now(self.validation.pop()).flatten();
        match out_of_memory.or(validation) {
            Some(error) => Err(RenderError::Gpu { reason: error.to_string() }),
            None => Ok(()),
        }
    }
}
