//! Host-side float images: planar RGB in [0, 1].

/// A planar (channel-major) RGB image with values in [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3 * height * width` values: all of R, then G, then B, each row-major.
    pub data: Vec<f32>,
}

impl RgbImage {
    /// From interleaved 8-bit RGB (`value / 255`).
    pub fn from_rgb8(width: u32, height: u32, rgb: &[u8]) -> Self {
        let n = (width * height) as usize;
        assert_eq!(
            rgb.len(),
            3 * n,
            "RgbImage::from_rgb8: expected {} bytes, got {}",
            3 * n,
            rgb.len()
        );
        let mut data = vec![0.0; 3 * n];
        for (i, px) in rgb.chunks_exact(3).enumerate() {
            for c in 0..3 {
                data[c * n + i] = px[c] as f32 / 255.0;
            }
        }
        RgbImage { width, height, data }
    }

    /// Number of pixels.
    pub fn pixels(&self) -> usize {
        (self.width * self.height) as usize
    }

    /// Channel `c` (0 = R) as a row-major slice.
    pub fn channel(&self, c: usize) -> &[f32] {
        let n = self.pixels();
        &self.data[c * n..(c + 1) * n]
    }

    /// The image mirrored left-right.
    pub fn flipped(&self) -> RgbImage {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut data = vec![0.0; self.data.len()];
        for c in 0..3 {
            for v in 0..h {
                for u in 0..w {
                    data[(c * h + v) * w + u] = self.data[(c * h + v) * w + (w - 1 - u)];
                }
            }
        }
        RgbImage { width: self.width, height: self.height, data }
    }
}
