//! Photometric terms (paper section 3.2 and Table 2): monodepth2's SSIM and photometric
//! error, D3VO's affine brightness transform, the depth-error-weighted SSIM of
//! depth_and_motion_learning with its proximity weight, and monodepth2's mean normalisation
//! and edge-aware smoothness.
//!
//! Every 3x3 box mean here is a sum of the nine shifted slices in row-major window order,
//! divided by 9. That is the order PyTorch's and TF's CPU pooling kernels use; more
//! importantly it is made only of element-wise adds, so it is bit-identical on every backend
//! and thread count (a pooling kernel's summation order is the backend's business). Variance
//! terms (`avg(x^2) - mu^2`) cancel catastrophically on flat images, so a backend-dependent
//! order would move the SSIM of nearly constant patches by far more than the golden
//! tolerance (DIFFERENCE(box-mean-shifted-slices)).

use burn::tensor::Tensor;
use burn::tensor::ops::PadMode;

use super::check;
use super::reduce::mean_all;

/// monodepth2's SSIM luminance constant, `0.01^2`.
pub const SSIM_C1: f32 = 1e-4;
/// monodepth2's SSIM contrast constant, `0.03^2`.
pub const SSIM_C2: f32 = 9e-4;
/// The weight of the SSIM term in monodepth2's photometric error; L1 gets `1 - alpha`.
pub const DEFAULT_ALPHA: f64 = 0.85;
/// depth_and_motion_learning's contrast constant of the weighted SSIM (not `0.03^2`).
/// Parameters are f64 (as Python floats) and rounded to f32 where they meet a tensor.
pub const WEIGHTED_SSIM_C2: f64 = 9e-6;
/// Added to every weight of the weighted SSIM's moments (and to their pooled mean).
pub const WEIGHT_EPSILON: f64 = 0.01;
/// Added to the count of "closer" pixels in the second moment of the depth error.
pub const CLOSER_COUNT_EPSILON: f32 = 1.0;
/// Added to the second moment of the depth error after the division.
pub const SECOND_MOMENT_EPSILON: f32 = 1e-4;
/// Added to the mean disparity before mean normalisation.
pub const MEAN_NORMALIZE_EPSILON: f32 = 1e-7;

/// Which terms make up the photometric error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PhotometricMix {
    /// `alpha * SSIM loss + (1 - alpha) * L1` (monodepth2's default, alpha 0.85).
    SsimAndL1 {
        /// Weight of the SSIM term, in [0, 1].
        alpha: f64,
    },
    /// L1 only (monodepth2's `--no_ssim`).
    L1Only,
}

impl Default for PhotometricMix {
    fn default() -> Self {
        PhotometricMix::SsimAndL1 { alpha: DEFAULT_ALPHA }
    }
}

/// The 3x3 box mean with stride 1 and no padding: `[B,C,H,W] -> [B,C,H-2,W-2]`.
fn box_mean3(x: Tensor<4>) -> Tensor<4> {
    let [b, c, h, w] = x.dims();
    let (oh, ow) = (h - 2, w - 2);
    let mut sum: Option<Tensor<4>> = None;
    for dy in 0..3 {
        for dx in 0..3 {
            let window = x.clone().slice([0..b, 0..c, dy..dy + oh, dx..dx + ow]);
            sum = Some(match sum {
                None => window,
                Some(s) => s + window,
            });
        }
    }
    sum.expect("nine windows").div_scalar(9.0)
}

/// The SSIM loss map of monodepth2: per pixel and channel, half of one minus the SSIM of
/// the 3x3 neighbourhoods, clamped to `[0, 1]`.
///
/// # Formula
/// ```text
/// x', y' = reflection-pad(x, 1), reflection-pad(y, 1)     (index -1 -> 1, H -> H-2)
/// avg    = 3x3 box mean of the padded tensor (stride 1, no padding): back to H x W
/// mu_x = avg(x'), mu_y = avg(y')
/// s_x  = avg(x'^2) - mu_x^2,  s_y = avg(y'^2) - mu_y^2,  s_xy = avg(x'y') - mu_x mu_y
/// n    = (2 mu_x mu_y + C1) (2 s_xy + C2)
/// d    = (mu_x^2 + mu_y^2 + C1) (s_x + s_y + C2)
/// out  = clamp((1 - n/d) / 2, 0, 1)                      C1 = 1e-4, C2 = 9e-4
/// ```
/// The variances are not clamped (they can be slightly negative from cancellation).
///
/// # Shapes
/// `x`, `y`: `[B,C,H,W]` with H, W >= 2; returns `[B,C,H,W]`.
///
/// # Panics
/// If the shapes differ, or H or W is below 2 (reflection padding needs two pixels).
///
/// # Reference
/// monodepth2 `layers.py SSIM.forward` (reference-semantics.md 2.1).
///
/// # Difference
/// None. The box mean is summed in a fixed order (see the module doc).
pub fn ssim_loss(x: Tensor<4>, y: Tensor<4>) -> Tensor<4> {
    check::same_shape("ssim_loss", ("x", &x), ("y", &y));
    check::min_spatial("ssim_loss", "x", &x, 2);
    let x = x.pad([(1, 1), (1, 1)], PadMode::Reflect);
    let y = y.pad([(1, 1), (1, 1)], PadMode::Reflect);
    let mu_x = box_mean3(x.clone());
    let mu_y = box_mean3(y.clone());
    let mu_x_sq = mu_x.clone() * mu_x.clone();
    let mu_y_sq = mu_y.clone() * mu_y.clone();
    let mu_xy = mu_x * mu_y;
    let sigma_x = box_mean3(x.clone() * x.clone()) - mu_x_sq.clone();
    let sigma_y = box_mean3(y.clone() * y.clone()) - mu_y_sq.clone();
    let sigma_xy = box_mean3(x * y) - mu_xy.clone();
    let n =
        mu_xy.mul_scalar(2.0).add_scalar(SSIM_C1) * sigma_xy.mul_scalar(2.0).add_scalar(SSIM_C2);
    let d = (mu_x_sq + mu_y_sq).add_scalar(SSIM_C1) * (sigma_x + sigma_y).add_scalar(SSIM_C2);
    (n / d).neg().add_scalar(1.0).div_scalar(2.0).clamp(0.0, 1.0)
}

/// monodepth2's per-pixel photometric error of a predicted (warped) image against the target.
///
/// # Formula
/// ```text
/// l1   = mean over channels of |target - pred|
/// ssim = mean over channels of ssim_loss(pred, target)
/// out  = alpha ssim + (1 - alpha) l1        (SsimAndL1 { alpha }, default alpha 0.85)
/// out  = l1                                 (L1Only)
/// ```
/// `alpha` and `1 - alpha` are computed in f64 and rounded to f32 once each (0.85 gives the
/// reference's f32 constants 0.85 and 0.15).
///
/// # Shapes
/// `pred`, `target`: `[B,C,H,W]` (the contract uses C = 3) with H, W >= 2; returns
/// `[B,1,H,W]`.
///
/// # Panics
/// If the shapes differ, or (with SSIM) H or W is below 2.
///
/// # Reference
/// monodepth2 `trainer.py Trainer.compute_reprojection_loss` (reference-semantics.md 2.2).
///
/// # Difference
/// None in the formula; the reference's 0.85 / 0.15 are generalised to `alpha` / `1 - alpha`
/// (DIFFERENCE(photometric-alpha)).
pub fn photometric_error(pred: Tensor<4>, target: Tensor<4>, mix: PhotometricMix) -> Tensor<4> {
    check::same_shape("photometric_error", ("pred", &pred), ("target", &target));
    let l1 = (target.clone() - pred.clone()).abs().mean_dim(1);
    match mix {
        PhotometricMix::L1Only => l1,
        PhotometricMix::SsimAndL1 { alpha } => {
            let ssim = ssim_loss(pred, target).mean_dim(1);
            ssim.mul_scalar(alpha as f32) + l1.mul_scalar((1.0 - alpha) as f32)
        }
    }
}

/// D3VO's affine brightness transform of an image, with one `(a, b)` pair per batch element.
///
/// # Formula
/// ```text
/// out = a * image + b
/// ```
///
/// # Shapes
/// `image`: `[B,C,H,W]`; `a`, `b`: `[B,1,1,1]`; returns `[B,C,H,W]`.
///
/// # Panics
/// If `a` or `b` is not `[B,1,1,1]` for the batch size B of `image`.
///
/// # Reference
/// D3VO paper formula `I' = a I + b` (reference-semantics.md 2.5); no official code.
///
/// # Difference
/// None in the formula. Which image it is applied to and how a, b are produced are training
/// choices (DIFFERENCE(brightness-affine-formula-only)): the harness applies it to the
/// warped source, as the formula does.
pub fn brightness_affine(image: Tensor<4>, a: Tensor<4>, b: Tensor<4>) -> Tensor<4> {
    let batch = image.dims()[0];
    check::exact_shape("brightness_affine", "a", &a, [batch, 1, 1, 1], ("image", &image));
    check::exact_shape("brightness_affine", "b", &b, [batch, 1, 1, 1], ("image", &image));
    image * a + b
}

/// depth_and_motion_learning's weighted SSIM loss map: SSIM without the luminance term, with
/// moments weighted by `weight + weight_epsilon`, on the valid 3x3 region.
///
/// # Formula
/// ```text
/// avg     = 3x3 box mean, stride 1, VALID (no padding): H x W -> H-2 x W-2
/// w_bar   = avg(weight)
/// inv     = 1 / (w_bar + weight_epsilon)
/// wavg(z) = avg(z (weight + weight_epsilon)) * inv
/// mu_x = wavg(x), mu_y = wavg(y)
/// s_x  = wavg(x^2) - mu_x^2,  s_y = wavg(y^2) - mu_y^2,  s_xy = wavg(xy) - mu_x mu_y
/// ssim = (2 s_xy + c2) / (s_x + s_y + c2)                   (c1 = infinity)
/// out  = clamp((1 - ssim) / 2, 0, 1)
/// ```
/// `weight` broadcasts over the channels. Defaults: c2 = 9e-6, weight_epsilon = 0.01.
///
/// # Shapes
/// `x`, `y`: `[B,C,H,W]`, `weight`: `[B,1,H,W]`, H, W >= 3; returns
/// `(out [B,C,H-2,W-2], avg_weight [B,1,H-2,W-2])`.
///
/// # Panics
/// If the shapes disagree, H or W is below 3, or `c2` or `weight_epsilon` is not positive.
///
/// # Reference
/// depth_and_motion_learning `consistency_losses.py weighted_ssim` with `c1 = inf`
/// (reference-semantics.md 2.3 step 7, 9.2 item 5).
///
/// # Difference
/// Only the reference's `c1 = inf` branch exists (the one the reference uses); the loss
/// `mean(out * avg_weight)` is left to the caller. NCHW instead of NHWC
/// (DIFFERENCE(weighted-ssim-c1-infinite)).
pub fn weighted_ssim(
    x: Tensor<4>,
    y: Tensor<4>,
    weight: Tensor<4>,
    c2: f64,
    weight_epsilon: f64,
) -> (Tensor<4>, Tensor<4>) {
    let function = "weighted_ssim";
    check::same_shape(function, ("x", &x), ("y", &y));
    let [b, _, h, w] = x.dims();
    check::exact_shape(function, "weight", &weight, [b, 1, h, w], ("x", &x));
    check::min_spatial(function, "x", &x, 3);
    assert!(
        c2 > 0.0 && weight_epsilon > 0.0,
        "{function}: need c2 > 0 and weight_epsilon > 0, found {c2} and {weight_epsilon}"
    );
    let (c2, weight_epsilon) = (c2 as f32, weight_epsilon as f32);
    let avg_weight = box_mean3(weight.clone());
    let weight_plus_epsilon = weight.add_scalar(weight_epsilon);
    let inverse = avg_weight.clone().add_scalar(weight_epsilon).recip();
    let wavg = |z: Tensor<4>| box_mean3(z * weight_plus_epsilon.clone()) * inverse.clone();
    let mu_x = wavg(x.clone());
    let mu_y = wavg(y.clone());
    let sigma_x = wavg(x.clone() * x.clone()) - mu_x.clone() * mu_x.clone();
    let sigma_y = wavg(y.clone() * y.clone()) - mu_y.clone() * mu_y.clone();
    let sigma_xy = wavg(x * y) - mu_x * mu_y;
    let ssim = sigma_xy.mul_scalar(2.0).add_scalar(c2) / (sigma_x + sigma_y).add_scalar(c2);
    let out = ssim.neg().add_scalar(1.0).div_scalar(2.0).clamp(0.0, 1.0);
    (out, avg_weight)
}

/// The depth-proximity weight of depth_and_motion_learning: close to 1 where the warped
/// depth agrees with the sampled depth, falling off with the squared depth error relative to
/// its second moment over the pixels that are closer to the camera. Stop-gradient.
///
/// # Formula
/// ```text
/// delta  = sampled_depth - warped_depth
/// closer = valid and (warped_depth < sampled_depth)           (strict <)
/// M2     = sum_{H,W}(delta^2 closer) / (sum_{H,W} closer + 1) + 1e-4   per batch element
/// weight = stop_gradient(M2 / (delta^2 + M2) * valid)
/// ```
/// The weight lies in (0, 1] on valid pixels (1 where delta = 0) and is 0 elsewhere.
///
/// # Shapes
/// `warped_depth`, `sampled_depth`, `valid` (0/1): `[B,1,H,W]`; returns `[B,1,H,W]`.
///
/// # Panics
/// If the shapes differ or the tensors do not have one channel.
///
/// # Reference
/// depth_and_motion_learning `consistency_losses.py rgbd_consistency_loss`, steps 3-6 of
/// reference-semantics.md 2.3 (and 9.2 item 6): `warped_depth` is z' (frame-1 depth in
/// frame 2's camera), `sampled_depth` is frame-2 depth resampled at the projections.
///
/// # Difference
/// The products with `closer` and `valid` are "no-NaN" products (0 wherever the mask is 0,
/// even if the depth there is not finite); the reference uses `multiply_no_nan` for the
/// `valid` product only. Identical for finite inputs (DIFFERENCE(depth-error-weight-no-nan)).
pub fn depth_error_weight(
    warped_depth: Tensor<4>,
    sampled_depth: Tensor<4>,
    valid: Tensor<4>,
) -> Tensor<4> {
    let function = "depth_error_weight";
    check::channels(function, "warped_depth", &warped_depth, 1);
    check::same_shape(function, ("warped_depth", &warped_depth), ("sampled_depth", &sampled_depth));
    check::same_shape(function, ("warped_depth", &warped_depth), ("valid", &valid));
    let warped_depth = warped_depth.detach();
    let sampled_depth = sampled_depth.detach();
    let valid = valid.detach();
    let outside = valid.clone().equal_elem(0.0);
    let closer = valid.clone() * warped_depth.clone().lower(sampled_depth.clone()).float();
    let not_closer = closer.clone().equal_elem(0.0);
    let delta = sampled_depth - warped_depth;
    let delta_sq = delta.clone() * delta;
    let closer_sq = (delta_sq.clone() * closer.clone()).mask_fill(not_closer, 0.0);
    let count = closer.sum_dim(3).sum_dim(2).add_scalar(CLOSER_COUNT_EPSILON);
    let second_moment = (closer_sq.sum_dim(3).sum_dim(2) / count).add_scalar(SECOND_MOMENT_EPSILON);
    let weight = second_moment.clone() / (delta_sq + second_moment);
    (weight * valid).mask_fill(outside, 0.0).detach()
}

/// monodepth2's mean normalisation of a disparity map before the smoothness term.
///
/// # Formula
/// ```text
/// out = disp / (mean over H then W of disp + 1e-7)       per batch element
/// ```
///
/// # Shapes
/// `disp`: `[B,1,H,W]`; returns `[B,1,H,W]`.
///
/// # Panics
/// If `disp` does not have one channel.
///
/// # Reference
/// monodepth2 `trainer.py Trainer.compute_losses` (reference-semantics.md 5.1).
///
/// # Difference
/// None.
pub fn mean_normalize(disp: Tensor<4>) -> Tensor<4> {
    check::channels("mean_normalize", "disp", &disp, 1);
    let mean = disp.clone().mean_dim(2).mean_dim(3).add_scalar(MEAN_NORMALIZE_EPSILON);
    disp / mean
}

/// monodepth2's edge-aware smoothness loss: disparity gradients, down-weighted where the
/// image has edges.
///
/// # Formula
/// ```text
/// dx_d = |disp[.., :, :-1] - disp[.., :, 1:]|,   dy_d = |disp[.., :-1, :] - disp[.., 1:, :]|
/// g_x  = mean over channels of |image[.., :, :-1] - image[.., :, 1:]|   (g_y likewise)
/// loss = mean(dx_d e^(-g_x)) + mean(dy_d e^(-g_y))     each mean over its own elements
/// ```
/// `disp` is used as given: monodepth2 passes [`mean_normalize`]d disparity.
///
/// # Shapes
/// `disp`: `[B,1,H,W]`, `image`: `[B,C,H,W]`, H, W >= 2; returns a one-element tensor `[1]`.
///
/// # Panics
/// If `disp` does not have one channel, the batch or spatial sizes differ, or H or W is
/// below 2.
///
/// # Reference
/// monodepth2 `layers.py get_smooth_loss` (reference-semantics.md 5.1).
///
/// # Difference
/// None here; `disp` is used as given, and the mean normalisation and the weight 1e-3 / 2^s
/// are the caller's (DIFFERENCE(smoothness-disp-as-given)). Means are taken dimension by
/// dimension (deterministic).
pub fn edge_aware_smoothness(disp: Tensor<4>, image: Tensor<4>) -> Tensor<1> {
    let function = "edge_aware_smoothness";
    check::channels(function, "disp", &disp, 1);
    let [b, _, h, w] = disp.dims();
    let channels = image.dims()[1];
    check::exact_shape(function, "image", &image, [b, channels, h, w], ("disp", &disp));
    check::min_spatial(function, "disp", &disp, 2);
    let c = channels;
    let dx = |t: Tensor<4>, ch: usize| {
        let left = t.clone().slice([0..b, 0..ch, 0..h, 0..w - 1]);
        let right = t.slice([0..b, 0..ch, 0..h, 1..w]);
        (left - right).abs()
    };
    let dy = |t: Tensor<4>, ch: usize| {
        let top = t.clone().slice([0..b, 0..ch, 0..h - 1, 0..w]);
        let bottom = t.slice([0..b, 0..ch, 1..h, 0..w]);
        (top - bottom).abs()
    };
    let grad_image_x = dx(image.clone(), c).mean_dim(1);
    let grad_image_y = dy(image, c).mean_dim(1);
    let smooth_x = dx(disp.clone(), 1) * grad_image_x.neg().exp();
    let smooth_y = dy(disp, 1) * grad_image_y.neg().exp();
    mean_all(smooth_x) + mean_all(smooth_y)
}
