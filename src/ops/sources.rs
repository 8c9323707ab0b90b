//! Per-pixel reductions of the per-source photometric errors under the depth-consistency
//! mask (paper section 3.3, Occ "DC" and "M+D"); the plain mean and the minimum
//! ([`super::masks::min_reprojection`]) need no mask.

use burn::tensor::Tensor;

use super::check;
use super::masks::min_reprojection;

/// The per-pixel mean of the errors over the sources the depth-consistency mask keeps, and
/// which pixels any source keeps.
///
/// # Formula
/// ```text
/// n[b,0,y,x]       = sum_s mask[b,s,y,x]
/// mean[b,0,y,x]    = sum_s errors[b,s,y,x] mask[b,s,y,x] / max(n, 1)
/// counted[b,0,y,x] = 1 if n > 0 else 0
/// ```
///
/// # Shapes
/// `errors`, `mask` (0.0 / 1.0): `[B,S,H,W]`; returns `(mean, counted)`, both `[B,1,H,W]`.
///
/// # Panics
/// If the shapes differ.
///
/// # Reference
/// depth_and_motion_learning `consistency_losses.py rgbd_consistency_loss` (the photometric
/// error where the depth-consistency mask holds, reference-semantics.md 3.2), in monodepth2's
/// frame of one target and two sources.
///
/// # Difference
/// DML averages over the kept pixels of one source pair in both directions; here the mean is
/// per pixel over the two sources of one target, and the caller leaves pixels that no source
/// keeps (`counted = 0`) out of the image mean (DIFFERENCE(dc-one-direction)).
pub fn consistency_masked_mean(errors: Tensor<4>, mask: Tensor<4>) -> (Tensor<4>, Tensor<4>) {
    check::same_shape("consistency_masked_mean", ("errors", &errors), ("mask", &mask));
    let count = mask.clone().sum_dim(1);
    let mean = (errors * mask).sum_dim(1) / count.clone().clamp_min(1.0);
    (mean, count.greater_elem(0.0).float())
}

/// The per-pixel minimum over the sources after a penalty on the sources the
/// depth-consistency mask rejects, and which pixels any source keeps.
///
/// # Formula
/// ```text
/// min[b,0,y,x]     = min_s (errors[b,s,y,x] + penalty (1 - mask[b,s,y,x]))   (first minimum)
/// counted[b,0,y,x] = 1 if sum_s mask[b,s,y,x] > 0 else 0
/// chosen[b,0,y,x]  = the s of that minimum (the first on a tie), as f32
/// ```
///
/// # Shapes
/// `errors`, `mask` (0.0 / 1.0): `[B,S,H,W]`, `S >= 1`; returns `(min, counted, chosen)`,
/// each `[B,1,H,W]` (`chosen` as [`min_reprojection`]'s index: the mask diagnostics read
/// which source the penalised minimum picks).
///
/// # Panics
/// If the shapes differ or there is no source.
///
/// # Reference
/// The paper's M+D (section 3.3: min reprojection together with the depth-consistency mask);
/// no reference implementation combines them.
///
/// # Difference
/// The combination is ours: a penalty larger than any photometric error (10 for images in
/// [0, 1]) makes the minimum prefer a kept source and falls back to the plain minimum where
/// no source is kept (DIFFERENCE(dc-one-direction)).
pub fn penalized_min_reprojection(
    errors: Tensor<4>,
    mask: Tensor<4>,
    penalty: f64,
) -> (Tensor<4>, Tensor<4>, Tensor<4>) {
    check::same_shape("penalized_min_reprojection", ("errors", &errors), ("mask", &mask));
    let count = mask.clone().sum_dim(1);
    let penalised = errors + mask.neg().add_scalar(1.0).mul_scalar(penalty);
    let (min, chosen) = min_reprojection(penalised);
    (min, count.greater_elem(0.0).float(), chosen)
}
