//! Training augmentation (reference-semantics.md 8.4): horizontal flip with p = 0.5 and
//! colour jitter with p = 0.5 (brightness, contrast and saturation factors U(0.8, 1.2), hue
//! shift U(-0.1, 0.1), applied in a random order), the same for every frame of a sample.
//!
//! Parameters come from the stream `determinism::rng(seed, "augment", epoch << 32 | index)`,
//! so a sample's augmentation depends only on (seed, epoch, sample index). Jitter goes only
//! into `color_aug` (the network inputs); the losses use the un-jittered (but flipped)
//! `color`. Intrinsics are not changed by the flip.
//!
//! # Difference
//! torchvision's `ColorJitter` on PIL images (monodepth2) rounds to uint8 after every op; we
//! stay in f32 and clamp to [0, 1] after every op, as torchvision does on tensors
//! (DIFFERENCE(resize-area-jitter-float)).

use crate::data::image::RgbImage;
use crate::determinism::{SeedRng, rng, uniform_f64, uniform_range_f32};

/// Probability of a horizontal flip.
pub const FLIP_PROBABILITY: f64 = 0.5;
/// Probability of colour jitter.
pub const JITTER_PROBABILITY: f64 = 0.5;
/// Brightness, contrast and saturation factors are drawn from `1 +- this`.
pub const JITTER_STRENGTH: f32 = 0.2;
/// The hue shift is drawn from `+- this` (fraction of the hue circle).
pub const HUE_STRENGTH: f32 = 0.1;

/// One colour-jitter operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JitterOp {
    /// Scale all channels.
    Brightness,
    /// Blend with the image's mean grey level.
    Contrast,
    /// Blend with the per-pixel grey level.
    Saturation,
    /// Rotate the hue.
    Hue,
}

/// Colour-jitter parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorJitter {
    /// Brightness factor.
    pub brightness: f32,
    /// Contrast factor.
    pub contrast: f32,
    /// Saturation factor.
    pub saturation: f32,
    /// Hue shift in turns.
    pub hue: f32,
    /// The order the four operations are applied in.
    pub order: [JitterOp; 4],
}

/// The augmentation of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Augmentation {
    /// Mirror all frames left-right.
    pub flip: bool,
    /// Colour jitter for `color_aug`, if any.
    pub jitter: Option<ColorJitter>,
}

impl Augmentation {
    /// No augmentation (evaluation, validation).
    pub const NONE: Augmentation = Augmentation { flip: false, jitter: None };
}

fn permutation(r: &mut SeedRng) -> [JitterOp; 4] {
    let mut ops = [JitterOp::Brightness, JitterOp::Contrast, JitterOp::Saturation, JitterOp::Hue];
    for i in (1..4).rev() {
        let j = ((uniform_f64(r) * (i + 1) as f64) as usize).min(i);
        ops.swap(i, j);
    }
    ops
}

/// The augmentation of sample `index` in `epoch` for run seed `seed`. Every draw is made
/// whether or not it is used, so the stream layout is fixed.
pub fn draw_augmentation(seed: u64, epoch: u64, index: u64) -> Augmentation {
    let mut r = rng(seed, "augment", (epoch << 32) | (index & 0xffff_ffff));
    let flip = uniform_f64(&mut r) < FLIP_PROBABILITY;
    let jitter_on = uniform_f64(&mut r) < JITTER_PROBABILITY;
    let (lo, hi) = (1.0 - JITTER_STRENGTH, 1.0 + JITTER_STRENGTH);
    let jitter = ColorJitter {
        brightness: uniform_range_f32(&mut r, lo, hi),
        contrast: uniform_range_f32(&mut r, lo, hi),
        saturation: uniform_range_f32(&mut r, lo, hi),
        hue: uniform_range_f32(&mut r, -HUE_STRENGTH, HUE_STRENGTH),
        order: permutation(&mut r),
    };
    Augmentation { flip, jitter: jitter_on.then_some(jitter) }
}

fn grey(r: f32, g: f32, b: f32) -> f32 {
    0.2989 * r + 0.587 * g + 0.114 * b
}

fn rgb_to_hsv(r: f32, g: f32, b: f32) -> (f32, f32, f32) {
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let chroma = max - min;
    if chroma == 0.0 {
        return (0.0, 0.0, max);
    }
    let s = chroma / max;
    let (rc, gc, bc) = ((max - r) / chroma, (max - g) / chroma, (max - b) / chroma);
    let h = if max == r {
        bc - gc
    } else if max == g {
        2.0 + rc - bc
    } else {
        4.0 + gc - rc
    };
    ((h / 6.0 + 1.0).rem_euclid(1.0), s, max)
}

fn hsv_to_rgb(h: f32, s: f32, v: f32) -> (f32, f32, f32) {
    let i = (h * 6.0).floor();
    let f = h * 6.0 - i;
    let p = (v * (1.0 - s)).clamp(0.0, 1.0);
    let q = (v * (1.0 - s * f)).clamp(0.0, 1.0);
    let t = (v * (1.0 - s * (1.0 - f))).clamp(0.0, 1.0);
    match (i as i64).rem_euclid(6) {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    }
}

/// Applies colour jitter to one image.
///
/// # Formula
/// ```text
/// brightness: x' = clamp(b x)
/// contrast:   x' = clamp(c x + (1 - c) mean(grey(img)))      grey = 0.2989 R + 0.587 G + 0.114 B
/// saturation: x' = clamp(s x + (1 - s) grey(pixel))
/// hue:        H' = (H + h) mod 1 in HSV
/// ```
/// # Reference
/// torchvision `ColorJitter` / `adjust_*` (tensor path), as used by monodepth2 (8.4).
pub fn apply_jitter(image: &RgbImage, jitter: &ColorJitter) -> RgbImage {
    let n = image.pixels();
    let mut px: Vec<[f32; 3]> =
        (0..n).map(|i| [image.data[i], image.data[n + i], image.data[2 * n + i]]).collect();
    for op in jitter.order {
        match op {
            JitterOp::Brightness => {
                for p in &mut px {
                    *p = p.map(|x| (x * jitter.brightness).clamp(0.0, 1.0));
                }
            }
            JitterOp::Contrast => {
                let sum: f64 = px.iter().map(|p| grey(p[0], p[1], p[2]) as f64).sum();
                let mean = (sum / n.max(1) as f64) as f32;
                let c = jitter.contrast;
                for p in &mut px {
                    *p = p.map(|x| (c * x + (1.0 - c) * mean).clamp(0.0, 1.0));
                }
            }
            JitterOp::Saturation => {
                let s = jitter.saturation;
                for p in &mut px {
                    let g = grey(p[0], p[1], p[2]);
                    *p = p.map(|x| (s * x + (1.0 - s) * g).clamp(0.0, 1.0));
                }
            }
            JitterOp::Hue => {
                for p in &mut px {
                    let (h, s, v) = rgb_to_hsv(p[0], p[1], p[2]);
                    let (r, g, b) = hsv_to_rgb((h + jitter.hue).rem_euclid(1.0), s, v);
                    *p = [r, g, b];
                }
            }
        }
    }
    let mut data = vec![0.0; 3 * n];
    for (i, p) in px.iter().enumerate() {
        for c in 0..3 {
            data[c * n + i] = p[c];
        }
    }
    RgbImage { width: image.width, height: image.height, data }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hsv_round_trip() {
        for i in 0..1000 {
            let (r, g, b) =
                ((i % 10) as f32 / 9.0, ((i / 10) % 10) as f32 / 9.0, (i / 100) as f32 / 9.0);
            let (h, s, v) = rgb_to_hsv(r, g, b);
            let (r2, g2, b2) = hsv_to_rgb(h, s, v);
            assert!(
                (r - r2).abs() < 1e-5 && (g - g2).abs() < 1e-5 && (b - b2).abs() < 1e-5,
                "{r} {g} {b}"
            );
        }
    }
}
