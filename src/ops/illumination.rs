//! The paper's illumination axis (section 3.2, Table 2 "Illumination") as composed by the
//! training loss: the brightness pair of the earlier source inverted, its regulariser, and the
//! full-size photometric error with the depth-error weighted SSIM in place of SSIM.

use burn::tensor::Tensor;
use burn::tensor::ops::PadMode;

use super::check;
use super::photometric::weighted_ssim;
use super::reduce::mean_all;

/// The inverse of a brightness transform: the pair mapping `a I + b` back to `I`.
///
/// # Formula
/// ```text
/// I' = a I + b   <=>   I = (1 / a) I' + (-b / a)        returns (1 / a, -b / a)
/// ```
///
/// # Shapes
/// `a`, `b`: any equal shape (the pose net's `[B,1]`); returns two tensors of that shape.
///
/// # Panics
/// If the shapes differ. `a = 0` gives infinities (the pose net's `a = exp(0.01 x)` is
/// positive).
///
/// # Reference
/// D3VO's `I' = a I + b` (reference-semantics.md 2.5): the pose net predicts the pair of
/// frames in temporal order, so the source before the target needs the inverse.
///
/// # Difference
/// None; the inversion is ours (D3VO has no official code).
pub fn invert_brightness<const D: usize>(a: Tensor<D>, b: Tensor<D>) -> (Tensor<D>, Tensor<D>) {
    check::same_shape("invert_brightness", ("a", &a), ("b", &b));
    (a.clone().recip(), b.neg() / a)
}

/// The brightness regulariser of one predicted pair.
///
/// # Formula
/// ```text
/// out = mean_B ((a - 1)^2 + b^2)
/// ```
///
/// # Shapes
/// `a`, `b`: `[B,1]`; returns `[1]`.
///
/// # Panics
/// If the shapes differ.
///
/// # Reference
/// D3VO's regulariser of the affine parameters (reference-semantics.md 2.5), which keeps the
/// transform near the identity.
///
/// # Difference
/// The weight (1e-2) and its place inside the smoothness weight are training choices
/// (DIFFERENCE(brightness-exp-tanh)); this is the unweighted term of one pair.
pub fn brightness_regularizer(a: Tensor<2>, b: Tensor<2>) -> Tensor<1> {
    check::same_shape("brightness_regularizer", ("a", &a), ("b", &b));
    mean_all(a.sub_scalar(1.0).powi_scalar(2) + b.powi_scalar(2))
}

/// The per-pixel photometric error with the depth-error weighted SSIM, at full size.
///
/// # Formula
/// ```text
/// pad(z)       = reflection padding by one pixel (monodepth2's SSIM padding)
/// (s, w_bar)   = weighted_ssim(pad(warped), pad(target), pad(weight), c2, epsilon)
/// out          = ssim_weight mean_c(s w_bar) + (1 - ssim_weight) mean_c |target - warped|
/// ```
///
/// # Shapes
/// `warped`, `target`: `[B,C,H,W]`; `weight`: `[B,1,H,W]`; H, W >= 2; returns `[B,1,H,W]`.
///
/// # Panics
/// As [`weighted_ssim`], and if `warped` and `target` differ in shape.
///
/// # Reference
/// depth_and_motion_learning `consistency_losses.py rgbd_consistency_loss` (the SSIM part
/// weighted by the proximity weight, reference-semantics.md 2.3) mixed with L1 as
/// monodepth2's photometric error (reference-semantics.md 2.1).
///
/// # Difference
/// DML's weighted SSIM covers the valid region only; here its inputs are reflection-padded
/// to full size like monodepth2's SSIM, so that it can enter the per-pixel minimum over
/// sources (DIFFERENCE(dw-ssim-full-size)).
pub fn dw_photometric_error(
    warped: Tensor<4>,
    target: Tensor<4>,
    weight: Tensor<4>,
    c2: f64,
    epsilon: f64,
    ssim_weight: f64,
) -> Tensor<4> {
    check::same_shape("dw_photometric_error", ("warped", &warped), ("target", &target));
    let pad = |t: Tensor<4>| t.pad([(1, 1), (1, 1)], PadMode::Reflect);
    let l1 = (target.clone() - warped.clone()).abs().mean_dim(1);
    let (ssim, avg_weight) = weighted_ssim(pad(warped), pad(target), pad(weight), c2, epsilon);
    (ssim * avg_weight).mean_dim(1).mul_scalar(ssim_weight) + l1.mul_scalar(1.0 - ssim_weight)
}
