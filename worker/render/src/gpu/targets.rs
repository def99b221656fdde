//! The offscreen textures of one image size, and the buffer the pixels are copied into.

use super::pipeline::DEPTH_FORMAT;

/// Rows of a texture-to-buffer copy must start at multiples of this many bytes.
const ROW_ALIGNMENT_BYTES: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// Render targets for one size: a multisampled colour texture (when sampling more than
/// once), the single-sampled colour texture that is read back, a depth texture, and a
/// mappable buffer with padded rows.
#[derive(Debug)]
pub(crate) struct Targets {
    /// The width, in pixels.
    pub width_px: u32,
    /// The height, in pixels.
    pub height_px: u32,
    /// The single-sampled colour texture (the resolve target when multisampling).
    pub color: wgpu::Texture,
    /// A view of `color`.
    pub color_view: wgpu::TextureView,
    /// A view of the multisampled colour texture, if sampling more than once.
    pub msaa_view: Option<wgpu::TextureView>,
    /// A view of the depth texture.
    pub depth_view: wgpu::TextureView,
    /// The buffer pixels are copied into, `padded_bytes_per_row * height_px` bytes.
    pub readback: wgpu::Buffer,
    /// The bytes of one row in `readback` (a multiple of 256).
    pub padded_bytes_per_row: u32,
}

/// Creates a 2D texture of one format and sample count.
pub(crate) fn texture(
    device: &wgpu::Device,
    label: &str,
    (width_px, height_px): (u32, u32),
    format: wgpu::TextureFormat,
    sample_count: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: width_px, height: height_px, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// The depth texture view for a size and sample count.
pub(crate) fn depth_view(
    device: &wgpu::Device,
    size: (u32, u32),
    sample_count: u32,
) -> wgpu::TextureView {
    texture(
        device,
        "render::depth",
        size,
        DEPTH_FORMAT,
        sample_count,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    )
    .create_view(&wgpu::TextureViewDescriptor::default())
}

impl Targets {
    /// Creates the targets; the caller has checked the size against the device's limits.
    pub fn new(
        device: &wgpu::Device,
        (width_px, height_px): (u32, u32),
        format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Targets {
        let size = (width_px, height_px);
        let color = texture(
            device,
            "render::color",
            size,
            format,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let msaa_view = (sample_count > 1).then(|| {
            texture(
                device,
                "render::msaa",
                size,
                format,
                sample_count,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let padded_bytes_per_row =
            (width_px * 4).div_ceil(ROW_ALIGNMENT_BYTES) * ROW_ALIGNMENT_BYTES;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::readback"),
            size: u64::from(padded_bytes_per_row) * u64::from(height_px),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Targets {
            width_px,
            height_px,
            color_view: color.create_view(&wgpu::TextureViewDescriptor::default()),
            color,
            msaa_view,
            depth_view: depth_view(device, size, sample_count),
            readback,
            padded_bytes_per_row,
        }
    }

    /// Records the copy of the colour texture into the readback buffer.
    pub fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_bytes_per_row),
                    rows_per_image: Some(self.height_px),
                },
            },
            wgpu::Extent3d {
                width: self.width_px,
                height: self.height_px,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Copies the mapped readback buffer's rows into a tightly packed RGBA vector.
    pub fn unpad(&self, mapped: &[u8]) -> Vec<u8> {
        let row_bytes = self.width_px as usize * 4;
        mapped
            .chunks(self.padded_bytes_per_row as usize)
            .take(self.height_px as usize)
            .flat_map(|row| row.get(..row_bytes).unwrap_or(row).iter().copied())
            .collect()
    }
}
