//! Image resizing for the loader: the area (box) filter with exact fractional coverage.
//!
//! # Formula
//! ```text
//! s = in / out;  out[o] = sum_i in[i] * |[i, i+1) ∩ [o s, (o+1) s)| / s      (per axis, separable)
//! ```
//! For integer downscaling this is the plain block mean; it is OpenCV's `INTER_AREA` for
//! downscaling. Upscaling uses the same formula (piecewise constant with a blended seam
//! pixel). Computed in f64, stored as f32; a fixed summation order makes it deterministic.
//!
//! # Difference
//! monodepth2 resizes with PIL's Lanczos (`ANTIALIAS`, reference-semantics.md 8.4;
//! DIFFERENCE(resize-area-jitter-float)). The area filter has no ringing and is exactly
//! reproducible; for the synthetic dataset at its native resolution no resize happens at all.

use crate::data::image::RgbImage;

/// Per output index: the first input index and the weights of the covered inputs.
fn axis_weights(input: usize, output: usize) -> Vec<(usize, Vec<f64>)> {
    let s = input as f64 / output as f64;
    (0..output)
        .map(|o| {
            let (a, b) = (o as f64 * s, (o + 1) as f64 * s);
            let first = a.floor() as usize;
            let last = (b.ceil() as usize).min(input);
            let weights = (first..last)
                .map(|i| ((i + 1) as f64).min(b) - (i as f64).max(a))
                .map(|w| w / s)
                .collect();
            (first, weights)
        })
        .collect()
}

/// Resizes one row-major plane.
pub fn resize_plane(
    src: &[f32],
    width: usize,
    height: usize,
    out_w: usize,
    out_h: usize,
) -> Vec<f32> {
    let wx = axis_weights(width, out_w);
    let wy = axis_weights(height, out_h);
    // Horizontal pass into f64 rows, then vertical.
    let mut tmp = vec![0.0f64; height * out_w];
    for y in 0..height {
        for (o, (first, weights)) in wx.iter().enumerate() {
            tmp[y * out_w + o] = weights
                .iter()
                .enumerate()
                .map(|(k, w)| w * src[y * width + first + k] as f64)
                .sum();
        }
    }
    let mut out = vec![0.0f32; out_h * out_w];
    for (o, (first, weights)) in wy.iter().enumerate() {
        for x in 0..out_w {
            let v: f64 =
                weights.iter().enumerate().map(|(k, w)| w * tmp[(first + k) * out_w + x]).sum();
            out[o * out_w + x] = v as f32;
        }
    }
    out
}

/// Resizes an RGB image with the area filter (a copy when the size already matches).
pub fn resize(image: &RgbImage, width: u32, height: u32) -> RgbImage {
    if image.width == width && image.height == height {
        return image.clone();
    }
    let mut data = Vec::with_capacity(3 * (width * height) as usize);
    for c in 0..3 {
        data.extend(resize_plane(
            image.channel(c),
            image.width as usize,
            image.height as usize,
            width as usize,
            height as usize,
        ));
    }
    RgbImage { width, height, data }
}
