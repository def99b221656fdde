//! The render pipelines (opaque and translucent) for one colour format and sample count.

use crate::batch::VERTEX_STRIDE_BYTES;

/// The depth buffer's format.
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The two pipelines a frame uses: opaque primitives write depth, translucent ones blend
/// and only test it.
#[derive(Debug)]
pub(crate) struct Pipeline {
    /// Depth-tested, depth-writing, no blending.
    pub opaque: wgpu::RenderPipeline,
    /// Depth-tested, not depth-writing, alpha blending.
    pub translucent: wgpu::RenderPipeline,
    /// The colour attachment's format.
    pub format: wgpu::TextureFormat,
    /// The number of samples per pixel (1 or 4).
    pub sample_count: u32,
}

impl Pipeline {
    /// Builds both pipelines.
    pub fn new(
        device: &wgpu::Device,
        bind_group_layout: &wgpu::BindGroupLayout,
        format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Pipeline {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("render::shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render::pipeline_layout"),
            bind_group_layouts: &[Some(bind_group_layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
        let vertex_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: VERTEX_STRIDE_BYTES,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        })];
        let build = |label: &str, depth_write: bool, blend: Option<wgpu::BlendState>| {
            let targets = [Some(wgpu::ColorTargetState {
                format,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })];
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &vertex_buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: Some(wgpu::Face::Back),
                    ..wgpu::PrimitiveState::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: sample_count,
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Pipeline {
            opaque: build("render::opaque", true, None),
            translucent: build(
                "render::translucent",
                false,
                Some(wgpu::BlendState::ALPHA_BLENDING),
            ),
            format,
            sample_count,
        }
    }
}
