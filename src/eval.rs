//! The evaluation protocol (Eigen split, monodepth2's `evaluate_depth.py`), used by training
//! and by the report.
//!
//! Per image: resize the predicted **disparity** to the ground truth's size (bilinear,
//! half-pixel centres), invert it to depth, keep the pixels of [`ops::metrics::eval_mask`],
//! scale (per-image median ratio, or a fixed factor), clamp to `[1e-3, 80]`, compute the seven
//! errors. The reported errors are the mean over images; the scale ratios are summarised as
//! their median and the population std of `ratio / median` (reference-semantics.md 7.6).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::host::HostTensor;
use crate::ops::metrics::{self, Crop, DepthErrors, EVAL_MAX_DEPTH, EVAL_MIN_DEPTH};

/// How a prediction's scale is fixed before the errors are computed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scaling {
    /// Per-image median scaling (monocular training; the paper's protocol).
    Median,
    /// Multiply every prediction by this factor (monodepth2's stereo mode uses 5.4).
    Fixed(f32),
}

/// The settings of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvalConfig {
    /// Which pixels count.
    pub crop: Crop,
    /// Median or fixed scaling.
    pub scaling: Scaling,
    /// Ground truth must exceed this; predictions are clamped up to it.
    pub min_depth: f32,
    /// Ground truth must be below this; predictions are clamped down to it.
    pub max_depth: f32,
}

impl Default for EvalConfig {
    /// The paper's protocol: Garg crop, median scaling, depth in `[1e-3, 80]`.
    fn default() -> Self {
        EvalConfig {
            crop: Crop::Garg,
            scaling: Scaling::Median,
            min_depth: EVAL_MIN_DEPTH,
            max_depth: EVAL_MAX_DEPTH,
        }
    }
}

/// The outcome of one image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImageResult {
    /// Its seven errors.
    pub errors: DepthErrors,
    /// The scale applied (the median ratio, or the fixed factor).
    pub ratio: f32,
    /// How many pixels were evaluated.
    pub valid_pixels: usize,
}

/// The outcome of a test set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// Mean over images of the per-image errors.
    pub errors: DepthErrors,
    /// Median of the per-image scale ratios.
    pub ratio_median: f32,
    /// Population std of `ratio / ratio_median`.
    pub ratio_std: f32,
    /// Per-image results, in input order.
    pub images: Vec<ImageResult>,
}

/// Bilinear resize with half-pixel centres and edge clamping (OpenCV `INTER_LINEAR`,
/// PyTorch `interpolate(bilinear, align_corners=False)` up to rounding): our own
/// implementation, in f32 with f64 coordinates (DIFFERENCE(eval-resize-bilinear)).
///
/// # Formula
/// ```text
/// src = (dst + 0.5) * in / out - 0.5, clamped to [0, in - 1]
/// i0 = floor(src), i1 = min(i0 + 1, in - 1), t = src - i0
/// out = (1 - t) * x[i0] + t * x[i1]        separably: rows of x first, then columns
/// ```
///
/// # Panics
/// If `src.len() != height * width` or any size is zero.
pub fn resize_bilinear(
    src: &[f32],
    (height, width): (usize, usize),
    (out_h, out_w): (usize, usize),
) -> Vec<f32> {
    assert_eq!(
        src.len(),
        height * width,
        "resize_bilinear: {} values for {height}x{width}",
        src.len()
    );
    assert!(height > 0 && width > 0 && out_h > 0 && out_w > 0, "resize_bilinear: empty size");
    let taps = |size_in: usize, size_out: usize| -> Vec<(usize, usize, f32)> {
        let scale = size_in as f64 / size_out as f64;
        (0..size_out)
            .map(|dst| {
                let pos = ((dst as f64 + 0.5) * scale - 0.5).clamp(0.0, (size_in - 1) as f64);
                let i0 = pos.floor() as usize;
                let i1 = (i0 + 1).min(size_in - 1);
                (i0, i1, (pos - i0 as f64) as f32)
            })
            .collect()
    };
    let (col_taps, row_taps) = (taps(width, out_w), taps(height, out_h));
    let horizontal: Vec<f32> = (0..height)
        .flat_map(|row| {
            let line = &src[row * width..(row + 1) * width];
            col_taps.iter().map(move |&(i0, i1, t)| (1.0 - t) * line[i0] + t * line[i1])
        })
        .collect();
    let mut out = Vec::with_capacity(out_h * out_w);
    for &(r0, r1, t) in &row_taps {
        let (top, bottom) = (&horizontal[r0 * out_w..], &horizontal[r1 * out_w..]);
        out.extend((0..out_w).map(|col| (1.0 - t) * top[col] + t * bottom[col]));
    }
    out
}

/// The ground-truth depth and the predicted depth `1 / disp` of the pixels `mask` keeps, in
/// pixel order.
pub fn valid_pairs(mask: &[bool], gt: &[f32], disp: &[f32]) -> (Vec<f32>, Vec<f32>) {
    mask.iter()
        .zip(gt.iter().zip(disp))
        .filter(|(valid, _)| **valid)
        .map(|(_, (&g, &d))| (g, 1.0 / d))
        .unzip()
}

/// Checks that a ground-truth depth map can be evaluated: rank 2, with at least one valid
/// pixel (finite, inside `config`'s depth range and crop). A run checks its test split's
/// maps with it before training, so that [`evaluate_image`] cannot fail on them afterwards.
///
/// # Errors
/// The map's rank, or no valid pixel, naming `name`.
pub fn check_ground_truth(gt_depth: &HostTensor, config: &EvalConfig, name: &str) -> Result<()> {
    evaluation_mask(gt_depth, config, name).map(|_| ())
}

/// The ground truth's shape and its mask of evaluated pixels ([`metrics::eval_mask`] with
/// `config`'s crop and depth range).
///
/// # Errors
/// A map that is not rank 2, or one with no valid pixel, naming `name`.
fn evaluation_mask(
    gt_depth: &HostTensor,
    config: &EvalConfig,
    name: &str,
) -> Result<([usize; 2], Vec<bool>)> {
    let [gt_h, gt_w] = rank2(gt_depth, name, "ground-truth depth")?;
    let mask = metrics::eval_mask(
        &gt_depth.data,
        gt_h,
        gt_w,
        config.crop,
        config.min_depth,
        config.max_depth,
    );
    if !mask.iter().any(|&valid| valid) {
        return Err(Error::invalid(
            name,
            format!(
                "the ground truth has no valid pixel inside the evaluation crop (depth between {} and {} m): the scan is empty, all NaN or outside the image",
                config.min_depth, config.max_depth
            ),
        ));
    }
    Ok(([gt_h, gt_w], mask))
}

/// Evaluates one image: predicted disparity (any size) against ground-truth depth.
///
/// # Errors
/// If the tensors are not rank 2, the ground truth has no valid pixel, or a predicted depth
/// at a valid pixel is not finite (NaN, or a zero disparity).
pub fn evaluate_image(
    pred_disp: &HostTensor,
    gt_depth: &HostTensor,
    config: &EvalConfig,
    name: &str,
) -> Result<ImageResult> {
    let [pred_h, pred_w] = rank2(pred_disp, name, "predicted disparity")?;
    let ([gt_h, gt_w], mask) = evaluation_mask(gt_depth, config, name)?;
    let disp = resize_bilinear(&pred_disp.data, (pred_h, pred_w), (gt_h, gt_w));
    let (gt, pred) = valid_pairs(&mask, &gt_depth.data, &disp);
    let non_finite = pred.iter().filter(|d| !d.is_finite()).count();
    if non_finite > 0 {
        return Err(Error::invalid(
            name,
            format!(
                "expected finite predicted depth, found {non_finite} non-finite values of {} (NaN or zero disparity)",
                pred.len()
            ),
        ));
    }
    let (ratio, scaled) = match config.scaling {
        Scaling::Median => metrics::median_scaling(&gt, &pred, config.min_depth, config.max_depth),
        Scaling::Fixed(scale) => {
            (scale, metrics::scale_and_clamp(&pred, scale, config.min_depth, config.max_depth))
        }
    };
    Ok(ImageResult { errors: metrics::depth_errors(&gt, &scaled), ratio, valid_pixels: gt.len() })
}

/// Evaluates a test set of (predicted disparity, ground-truth depth) pairs.
///
/// # Errors
/// If the two lists differ in length or are empty, or any image fails [`evaluate_image`]
/// (the error names the image by its index).
pub fn evaluate(
    pred_disps: &[HostTensor],
    gt_depths: &[HostTensor],
    config: &EvalConfig,
) -> Result<EvalReport> {
    if pred_disps.len() != gt_depths.len() || pred_disps.is_empty() {
        return Err(Error::invalid(
            "evaluation",
            format!(
                "expected as many predictions as ground-truth maps (at least one), found {} and {}",
                pred_disps.len(),
                gt_depths.len()
            ),
        ));
    }
    let images = pred_disps
        .iter()
        .zip(gt_depths)
        .enumerate()
        .map(|(index, (pred, gt))| evaluate_image(pred, gt, config, &format!("test image {index}")))
        .collect::<Result<Vec<_>>>()?;
    let errors = DepthErrors::mean(&images.iter().map(|image| image.errors).collect::<Vec<_>>());
    let ratios: Vec<f32> = images.iter().map(|image| image.ratio).collect();
    let (ratio_median, ratio_std) = ratio_summary(&ratios);
    Ok(EvalReport { errors, ratio_median, ratio_std, images })
}

/// The scale-ratio report: `(median(ratios), std(ratios / median))`, population std.
///
/// # Panics
/// If `ratios` is empty.
pub fn ratio_summary(ratios: &[f32]) -> (f32, f32) {
    let med = metrics::median(ratios);
    let normalised: Vec<f64> = ratios.iter().map(|&r| (r / med) as f64).collect();
    let mean = normalised.iter().sum::<f64>() / normalised.len() as f64;
    let var =
        normalised.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / normalised.len() as f64;
    (med, var.sqrt() as f32)
}

fn rank2(tensor: &HostTensor, name: &str, what: &str) -> Result<[usize; 2]> {
    match tensor.shape[..] {
        [h, w] if h > 0 && w > 0 => Ok([h, w]),
        _ => Err(Error::invalid(
            name,
            format!("{what}: expected a non-empty [H, W] map, found shape {:?}", tensor.shape),
        )),
    }
}
