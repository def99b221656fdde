//! How much two images differ, for golden-image comparisons.

use render::Image;

/// Differences between two images, channel by channel (alpha included), in 8-bit levels.
/// Images of different sizes compare as entirely different.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// The largest absolute difference of any channel, in levels (0 to 255).
    pub max_abs: u8,
    /// The mean absolute difference over all channels, in levels (0 to 255).
    pub mean_abs: f32,
    /// The fraction of pixels (0 to 1) where some channel differs by more than
    /// `pixel_threshold`.
    pub differing_fraction: f32,
    /// The per-channel difference above which a pixel counts as differing.
    pub pixel_threshold: u8,
    /// Whether the two images had the same size.
    pub same_size: bool,
}

impl ImageDiff {
    /// The default per-channel threshold for counting a pixel as differing.
    pub const DEFAULT_PIXEL_THRESHOLD: u8 = 16;

    /// Compares `a` and `b`, counting a pixel as differing when a channel differs by more
    /// than `pixel_threshold` levels ([`ImageDiff::DEFAULT_PIXEL_THRESHOLD`] is the usual one).
    #[must_use]
    pub fn between(a: &Image, b: &Image, pixel_threshold: u8) -> ImageDiff {
        let same_size =
            a.width == b.width && a.height == b.height && a.is_consistent() && b.is_consistent();
        if !same_size {
            return ImageDiff {
                max_abs: 255,
                mean_abs: 255.0,
                differing_fraction: 1.0,
                pixel_threshold,
                same_size,
            };
        }
        let (mut max_abs, mut sum, mut n_differing) = (0u8, 0u64, 0usize);
        for (pa, pb) in a.rgba.chunks_exact(4).zip(b.rgba.chunks_exact(4)) {
            let mut pixel_max = 0;
            for (ca, cb) in pa.iter().zip(pb) {
                let d = ca.abs_diff(*cb);
                pixel_max = pixel_max.max(d);
                sum += u64::from(d);
            }
            max_abs = max_abs.max(pixel_max);
            n_differing += usize::from(pixel_max > pixel_threshold);
        }
        let n_pixels = a.rgba.len() / 4;
        let (mean_abs, differing_fraction) = if n_pixels == 0 {
            (0.0, 0.0)
        } else {
            (
                (sum as f64 / a.rgba.len() as f64) as f32,
                (n_differing as f64 / n_pixels as f64) as f32,
            )
        };
        ImageDiff { max_abs, mean_abs, differing_fraction, pixel_threshold, same_size }
    }

    /// Whether the images have the same size, a mean difference below `max_mean_abs` levels
    /// and less than `max_differing_fraction` of their pixels differing.
    #[must_use]
    pub fn is_within(&self, max_mean_abs: f32, max_differing_fraction: f32) -> bool {
        self.same_size
            && self.mean_abs < max_mean_abs
            && self.differing_fraction < max_differing_fraction
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_do_not_differ() {
        let a = Image::filled(4, 3, [1, 2, 3, 255]);
        let d = ImageDiff::between(&a, &a, ImageDiff::DEFAULT_PIXEL_THRESHOLD);
        assert_eq!((d.max_abs, d.mean_abs, d.differing_fraction), (0, 0.0, 0.0));
        assert!(d.is_within(f32::MIN_POSITIVE, f32::MIN_POSITIVE));
    }

    #[test]
    fn differences_are_counted_per_channel_and_per_pixel() {
        let a = Image::filled(2, 2, [100, 100, 100, 255]);
        let mut b = a.clone();
        b.rgba[0] = 120; // Pixel 0 differs by 20 in red: above the threshold.
        b.rgba[5] = 110; // Pixel 1 differs by 10 in green: below it.
        let d = ImageDiff::between(&a, &b, ImageDiff::DEFAULT_PIXEL_THRESHOLD);
        assert_eq!(d.max_abs, 20);
        assert!((d.mean_abs - 30.0 / 16.0).abs() < 1e-6);
        assert!((d.differing_fraction - 0.25).abs() < 1e-6);
        assert!((ImageDiff::between(&a, &b, 5).differing_fraction - 0.5).abs() < 1e-6);
        assert_eq!(d, ImageDiff::between(&b, &a, ImageDiff::DEFAULT_PIXEL_THRESHOLD));
    }

    #[test]
    fn different_sizes_differ_completely() {
        let d = ImageDiff::between(
            &Image::filled(2, 2, [0; 4]),
            &Image::filled(2, 3, [0; 4]),
            ImageDiff::DEFAULT_PIXEL_THRESHOLD,
        );
        assert!(!d.same_size && d.differing_fraction == 1.0 && !d.is_within(300.0, 2.0));
    }
}
