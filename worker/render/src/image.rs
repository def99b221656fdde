//! An RGBA8 image: what the renderer returns, with PNG encoding and decoding.

use std::io::Cursor;

use crate::error::RenderError;

/// An 8-bit sRGB image with straight alpha, rows from the top, no padding.
#[derive(Clone, PartialEq, Eq)]
pub struct Image {
    /// The width, in pixels.
    pub width: u32,
    /// The height, in pixels.
    pub height: u32,
    /// `width * height` pixels of 4 bytes (red, green, blue, alpha), row by row from the top.
    pub rgba: Vec<u8>,
}

impl std::fmt::Debug for Image {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Image")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("rgba_len", &self.rgba.len())
            .finish()
    }
}

impl Image {
    /// An image filled with one colour.
    #[must_use]
    pub fn filled(width: u32, height: u32, rgba: [u8; 4]) -> Image {
        let n_pixels = width as usize * height as usize;
        Image { width, height, rgba: rgba.repeat(n_pixels) }
    }

    /// The pixel at column `x`, row `y` (from the top), or `None` outside the image.
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let start = (y as usize * self.width as usize + x as usize) * 4;
        let bytes = self.rgba.get(start..start + 4)?;
        Some([bytes[0], bytes[1], bytes[2], bytes[3]])
    }

    /// Whether `rgba` holds exactly `width * height` pixels.
    #[must_use]
    pub fn is_consistent(&self) -> bool {
        self.rgba.len() == self.width as usize * self.height as usize * 4
    }

    /// Encodes the image as an RGBA PNG.
    ///
    /// # Errors
    /// [`RenderError::Png`] when the buffer does not match the size or encoding fails.
    pub fn to_png(&self) -> Result<Vec<u8>, RenderError> {
        if !self.is_consistent() || self.width == 0 || self.height == 0 {
            return Err(RenderError::Png {
                reason: format!(
                    "{} bytes do not make a {}x{} RGBA image",
                    self.rgba.len(),
                    self.width,
                    self.height
                ),
            });
        }
        let png_error = |e: png::EncodingError| RenderError::Png { reason: e.to_string() };
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, self.width, self.height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut writer = encoder.write_header().map_err(png_error)?;
        writer.write_image_data(&self.rgba).map_err(png_error)?;
        writer.finish().map_err(png_error)?;
        Ok(bytes)
    }

    /// Decodes a PNG of any 8-bit colour type (grey, grey-alpha, RGB, RGBA, palette) into
    /// RGBA; 16-bit images are reduced to 8 bits.
    ///
    /// # Errors
    /// [`RenderError::Png`] when the bytes are not a PNG this can decode.
    pub fn from_png(bytes: &[u8]) -> Result<Image, RenderError> {
        let png_error = |e: png::DecodingError| RenderError::Png { reason: e.to_string() };
        let mut decoder = png::Decoder::new(Cursor::new(bytes));
        decoder.set_transformations(png::Transformations::normalize_to_color8());
        let mut reader = decoder.read_info().map_err(png_error)?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| RenderError::Png { reason: "the image is too large".to_owned() })?;
        let mut buffer = vec![0; size];
        let info = reader.next_frame(&mut buffer).map_err(png_error)?;
        buffer.truncate(info.buffer_size());
        let n_pixels = info.width as usize * info.height as usize;
        let rgba = match info.color_type {
            png::ColorType::Rgba => buffer,
            png::ColorType::Rgb => {
                buffer.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect()
            }
            png::ColorType::GrayscaleAlpha => {
                buffer.chunks_exact(2).flat_map(|p| [p[0], p[0], p[0], p[1]]).collect()
            }
            png::ColorType::Grayscale => buffer.iter().flat_map(|&g| [g, g, g, 255]).collect(),
            png::ColorType::Indexed => {
                return Err(RenderError::Png { reason: "palette was not expanded".to_owned() });
            }
        };
        let image = Image { width: info.width, height: info.height, rgba };
        if image.rgba.len() != n_pixels * 4 {
            return Err(RenderError::Png { reason: "decoded size does not match".to_owned() });
        }
        Ok(image)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip() {
        let mut image = Image::filled(3, 2, [10, 20, 30, 255]);
        image.rgba[4..8].copy_from_slice(&[200, 100, 0, 128]);
        let png = image.to_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert_eq!(Image::from_png(&png).unwrap(), image);
        assert_eq!(image.pixel(1, 0), Some([200, 100, 0, 128]));
        assert_eq!(image.pixel(3, 0), None);
    }

    #[test]
    fn inconsistent_images_do_not_encode() {
        let image = Image { width: 4, height: 4, rgba: vec![0; 7] };
        assert!(matches!(image.to_png(), Err(RenderError::Png { .. })));
        assert!(Image::from_png(b"not a png").is_err());
    }
}
