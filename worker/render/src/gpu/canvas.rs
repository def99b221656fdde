//! Browser-only drawing: a WebGL2 renderer on an HTML canvas, and asynchronous readback.

use scene::Scene;
use wasm_bindgen::{JsCast, JsValue};

use super::{
    pipeline::Pipeline,
    renderer::{ErrorScopes, FrameTarget, Renderer, supported_sample_count},
    targets,
};
use crate::{batch::Batch, error::RenderError, image::Image};

/// The surface of a canvas the renderer draws into, with its pipelines and the depth and
/// multisampled textures of its current size.
#[derive(Debug)]
pub(crate) struct CanvasTarget {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    pipeline: Pipeline,
    canvas: Option<web_sys::HtmlCanvasElement>,
    /// Depth and (when multisampling) colour views for `config`'s size.
    views: Option<(wgpu::TextureView, Option<wgpu::TextureView>)>,
}

fn gl_instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::GL,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    })
}

async fn adapter_for(
    instance: &wgpu::Instance,
    surface: &wgpu::Surface<'static>,
) -> Result<wgpu::Adapter, RenderError> {
    instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::None,
            force_fallback_adapter: false,
            compatible_surface: Some(surface),
            apply_limit_buckets: false,
        })
        .await
        .map_err(|e| RenderError::NoAdapter { reason: e.to_string() })
}

/// Resolves on the next turn of the event loop (`setTimeout(0)`), so WebGL can finish work.
async fn next_task() {
    let promise = js_sys::Promise::new(&mut |resolve, _reject| {
        let global = js_sys::global();
        let set_timeout = js_sys::Reflect::get(&global, &JsValue::from_str("setTimeout"))
            .ok()
            .and_then(|f| f.dyn_into::<js_sys::Function>().ok());
        let scheduled =
            set_timeout.is_some_and(|f| f.call2(&global, &resolve, &JsValue::from(0)).is_ok());
        if !scheduled {
            // Without setTimeout, resolve at once rather than never.
            let _ = resolve.call0(&JsValue::NULL);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}

impl Renderer {
    /// A renderer that draws offscreen in the browser (also in a Web Worker), on WebGL2
    /// through a 1x1 `OffscreenCanvas`; read images with [`Renderer::render_async`].
    ///
    /// # Errors
    /// [`RenderError::Canvas`] when no `OffscreenCanvas` or WebGL2 context can be made,
    /// [`RenderError::NoAdapter`], [`RenderError::RequestDevice`].
    pub async fn new_headless_async() -> Result<Renderer, RenderError> {
        let canvas = web_sys::OffscreenCanvas::new(1, 1)
            .map_err(|e| RenderError::Canvas { reason: format!("{e:?}") })?;
        let instance = gl_instance();
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::OffscreenCanvas(canvas))
            .map_err(|e| RenderError::Canvas { reason: e.to_string() })?;
        let adapter = adapter_for(&instance, &surface).await?;
        let mut renderer = Renderer::from_adapter(&adapter).await?;
        renderer.canvas = Some(CanvasTarget::new(&renderer, &adapter, surface, None, (1, 1))?);
        Ok(renderer)
    }

    /// A renderer that draws into `canvas` with WebGL2 ([`Renderer::draw_to_canvas`]) and
    /// can also render offscreen ([`Renderer::render_async`]).
    ///
    /// # Errors
    /// [`RenderError::Canvas`] when the canvas gives no WebGL2 context,
    /// [`RenderError::NoAdapter`], [`RenderError::RequestDevice`].
    pub async fn from_canvas(canvas: web_sys::HtmlCanvasElement) -> Result<Renderer, RenderError> {
        let instance = gl_instance();
        let size = (canvas.width().max(1), canvas.height().max(1));
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
            .map_err(|e| RenderError::Canvas { reason: e.to_string() })?;
        let adapter = adapter_for(&instance, &surface).await?;
        let mut renderer = Renderer::from_adapter(&adapter).await?;
        renderer.canvas =
            Some(CanvasTarget::new(&renderer, &adapter, surface, Some(canvas), size)?);
        Ok(renderer)
    }

    /// Draws `scene` offscreen and reads the pixels back, yielding to the browser's event
    /// loop until WebGL has finished.
    ///
    /// # Errors
    /// As [`Renderer::render`].
    pub async fn render_async(&mut self, scene: &Scene) -> Result<Image, RenderError> {
        self.render_yielding(scene, next_task).await
    }

    /// Draws `scene` into the canvas given to [`Renderer::from_canvas`], resizing the
    /// canvas's drawing buffer to the camera's image size.
    ///
    /// # Errors
    /// [`RenderError::Canvas`] without a canvas or when the frame cannot be acquired,
    /// [`RenderError::InvalidScene`], [`RenderError::Gpu`].
    pub fn draw_to_canvas(&mut self, scene: &Scene) -> Result<(), RenderError> {
        let batch = Batch::build(scene)?;
        let size = self.checked_size(scene)?;
        let Some(mut target) = self.canvas.take() else {
            return Err(RenderError::Canvas { reason: "the renderer has no canvas".to_owned() });
        };
        if target.canvas.is_none() {
            self.canvas = Some(target);
            return Err(RenderError::Canvas { reason: "the renderer has no canvas".to_owned() });
        }
        let result = self.draw_into(&mut target, &batch, size);
        self.canvas = Some(target);
        result
    }

    fn draw_into(
        &mut self,
        target: &mut CanvasTarget,
        batch: &Batch,
        size: (u32, u32),
    ) -> Result<(), RenderError> {
        let scope = ErrorScopes::push(&self.device);
        target.resize(&self.device, size);
        self.upload(batch, target.pipeline.format.is_srgb());
        let frame = match target.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame)
            | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
            other => {
                drop(scope.pop());
                return Err(RenderError::Canvas { reason: format!("no frame: {other:?}") });
            }
        };
        let color_view = frame.texture.create_view(&wgpu::TextureViewDescriptor::default());
        let Some((depth_view, msaa_view)) = target.views.as_ref() else {
            drop(scope.pop());
            return Err(RenderError::Canvas { reason: "canvas targets are missing".to_owned() });
        };
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("render::canvas"),
        });
        let frame_target = FrameTarget {
            pipeline: &target.pipeline,
            color_view: &color_view,
            msaa_view: msaa_view.as_ref(),
            depth_view,
        };
        self.encode_pass(&mut encoder, &frame_target, batch);
        self.queue.submit([encoder.finish()]);
        self.queue.present(frame);
        scope.pop()?;
        self.take_uncaptured()
    }
}

impl CanvasTarget {
    fn new(
        renderer: &Renderer,
        adapter: &wgpu::Adapter,
        surface: wgpu::Surface<'static>,
        canvas: Option<web_sys::HtmlCanvasElement>,
        (width, height): (u32, u32),
    ) -> Result<CanvasTarget, RenderError> {
        let caps = surface.get_capabilities(adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(wgpu::TextureFormat::is_srgb)
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| RenderError::Canvas {
                reason: "the canvas has no formats".to_owned(),
            })?;
        let sample_count = supported_sample_count(adapter, format);
        let scope = ErrorScopes::push(&renderer.device);
        let pipeline =
            Pipeline::new(&renderer.device, &renderer.bind_group_layout, format, sample_count);
        scope.pop()?;
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width,
            height,
            desired_maximum_frame_latency: 2,
            present_mode: caps.present_modes.first().copied().unwrap_or(wgpu::PresentMode::Fifo),
            alpha_mode: caps.alpha_modes.first().copied().unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
        };
        if canvas.is_some() {
            surface.configure(&renderer.device, &config);
        }
        Ok(CanvasTarget { surface, config, pipeline, canvas, views: None })
    }

    /// Makes the canvas, surface and depth/multisample views match `size`.
    fn resize(&mut self, device: &wgpu::Device, (width, height): (u32, u32)) {
        let resized = (self.config.width, self.config.height) != (width, height);
        if resized {
            if let Some(canvas) = &self.canvas {
                canvas.set_width(width);
                canvas.set_height(height);
            }
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(device, &self.config);
        }
        if resized || self.views.is_none() {
            let size = (width, height);
            let samples = self.pipeline.sample_count;
            let msaa = (samples > 1).then(|| {
                targets::texture(
                    device,
                    "render::canvas_msaa",
                    size,
                    self.pipeline.format,
                    samples,
                    wgpu::TextureUsages::RENDER_ATTACHMENT,
                )
                .create_view(&wgpu::TextureViewDescriptor::default())
            });
            self.views = Some((targets::depth_view(device, size, samples), msaa));
        }
    }
}
