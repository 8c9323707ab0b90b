//! Occlusion and dynamic-object handling (paper sections 3.3 and 3.4): the per-pixel minimum
//! reprojection, auto-masking, the depth-consistency occlusion mask, the heteroscedastic
//! uncertainty loss, and the two regularisers of a motion field (L1/2 sparsity and group
//! smoothness).
//!
//! Every minimum over channels here is the FIRST minimum: channels are compared one by one
//! with a strict `<`, so on an exact tie the lower channel index wins. This does not depend on
//! how a backend implements `argmin`, and it is the same on flex and ndarray.

use burn::tensor::{Bool, Tensor};

use super::check;
use super::reduce::mean_all;

/// The epsilon in the denominator of the L1/2 sparsity, `a / (m + eps)` (DML's 1e-24).
pub const SPARSITY_EPS: f32 = 1e-24;
/// The epsilon under the square root of the group smoothness (DML's 1e-24): a constant field
/// has smoothness 1e-12, not 0 (DIFFERENCE(motion-smoothness-epsilon)).
pub const SMOOTHNESS_EPS: f32 = 1e-24;

/// How the motion smoothness treats the first row and column, whose previous neighbour is
/// outside the field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Boundary {
    /// Drop the first row and the first column (DML's default, `wrap_around = false`).
    #[default]
    Crop,
    /// Compare them with the last row and column (periodic field, `wrap_around = true`).
    Wrap,
}

/// The per-pixel minimum over the sources and the index of the first source that attains it.
///
/// # Formula
/// ```text
/// min[b,0,y,x]    = min_s errors[b,s,y,x]
/// argmin[b,0,y,x] = smallest s with errors[b,s,y,x] == min[b,0,y,x]   (as a float)
/// ```
/// Computed channel by channel with a strict `<`, so ties go to the lower index. The gradient
/// of `min` flows to the winning channel only (zero to the others); `argmin` has no gradient.
///
/// # Shapes
/// `errors`: `[B,S,H,W]` with `S >= 1`; returns `(min, argmin)`, both `[B,1,H,W]`.
///
/// # Panics
/// If `errors` has no channel.
///
/// # Reference
/// monodepth2 `trainer.py Trainer.compute_losses`, `torch.min(combined, dim=1)`
/// (reference-semantics.md 3.1).
///
/// # Difference
/// The first-minimum rule on ties is ours: PyTorch documents it only in recent versions, not
/// on old versions or CUDA (reference-semantics.md 4.1; DIFFERENCE(min-ties-first-channel)).
pub fn min_reprojection(errors: Tensor<4>) -> (Tensor<4>, Tensor<4>) {
    let [_, sources, _, _] = errors.dims();
    assert!(
        sources >= 1,
        "min_reprojection: `errors` needs at least one channel, found shape {:?}",
        errors.dims()
    );
    first_min(errors)
}

/// Auto-masking: the minimum over the identity errors (plus tie noise) and the reprojection
/// errors, and where a reprojection error won.
///
/// # Formula
/// ```text
/// combined = cat([identity_errors + tie_noise, reprojection_errors], dim 1)   [B,2S,H,W]
/// loss_map = min over dim 1 of combined                                      (first minimum)
/// mask     = 1 where the first minimum is a reprojection channel (index >= S), else 0
/// ```
/// With zero noise, an identity channel wins every tie (it comes first): a pixel whose
/// source equals the target (identity error 0) is masked out (`mask = 0`) even when the warped
/// error is 0 too. The gradient of `loss_map` flows to the winning channel only.
///
/// # Shapes
/// `reprojection_errors`, `identity_errors`, `tie_noise`: `[B,S,H,W]`, the same shape; returns
/// `(loss_map, mask)`, both `[B,1,H,W]`, `mask` of 0.0 / 1.0.
///
/// # Panics
/// If the three shapes differ.
///
/// # Reference
/// monodepth2 `trainer.py Trainer.compute_losses` with automasking
/// (reference-semantics.md 4.1): identity losses first, noise `1e-5 N(0,1)` on them only,
/// selection mask `argmin >= 2` for two sources.
///
/// # Difference
/// The noise is an input (the reference draws it inside the loss from the device RNG); the
/// harness draws it from its seeded RNG. Ties go to the first channel by construction
/// (DIFFERENCE(automask-tie-noise-input)).
pub fn auto_mask(
    reprojection_errors: Tensor<4>,
    identity_errors: Tensor<4>,
    tie_noise: Tensor<4>,
) -> (Tensor<4>, Tensor<4>) {
    same_shape(
        "auto_mask",
        ("reprojection_errors", &reprojection_errors),
        ("identity_errors", &identity_errors),
    );
    same_shape("auto_mask", ("identity_errors", &identity_errors), ("tie_noise", &tie_noise));
    let (identity_min, _) = first_min(identity_errors.add(tie_noise));
    let (reprojection_min, _) = first_min(reprojection_errors);
    // Strict: on a tie the identity channel (earlier in `combined`) keeps the minimum.
    let won = reprojection_min.clone().lower(identity_min.clone());
    let loss_map = identity_min.mask_where(won.clone(), reprojection_min);
    (loss_map, won.float())
}

/// The depth-consistency occlusion mask: valid pixels whose warped depth lies strictly in
/// front of the depth the source sees there.
///
/// # Formula
/// ```text
/// mask = valid AND warped_depth < sampled_depth      (as 0.0 / 1.0)
/// ```
///
/// # Shapes
/// `warped_depth`, `sampled_depth`, `valid`: `[B,1,H,W]`; returns `[B,1,H,W]` of 0.0 / 1.0.
///
/// # Panics
/// If the shapes differ or the tensors do not have one channel.
///
/// # Reference
/// depth_from_video_in_the_wild / depth_and_motion_learning `consistency_losses.py
/// rgbd_consistency_loss`, `frame1_closer_to_camera` (reference-semantics.md 3.2, 9.3 item 7).
///
/// # Difference
/// None from the reference (strict `<`). The paper writes `z' <= z`: it differs from this
/// only where the two depths are exactly equal (DIFFERENCE(dc-strict-less)).
pub fn depth_consistency_mask(
    warped_depth: Tensor<4>,
    sampled_depth: Tensor<4>,
    valid: Tensor<4, Bool>,
) -> Tensor<4> {
    let function = "depth_consistency_mask";
    check::channels(function, "warped_depth", &warped_depth, 1);
    same_shape(function, ("warped_depth", &warped_depth), ("sampled_depth", &sampled_depth));
    assert!(
        valid.dims() == warped_depth.dims(),
        "{function}: `warped_depth` and `valid` must have the same shape, found {:?} and {:?}",
        warped_depth.dims(),
        valid.dims()
    );
    valid.bool_and(warped_depth.lower(sampled_depth)).float()
}

/// The heteroscedastic (aleatoric) uncertainty loss map.
///
/// # Formula
/// ```text
/// out = errors / sigma + ln(sigma)        sigma > 0
/// ```
/// `sigma` is broadcast over the channels of `errors`, so it may be applied before or after
/// the minimum over sources (x -> x/sigma + ln sigma is increasing in x).
///
/// # Shapes
/// `errors`: `[B,S,H,W]` (the contract uses `S = 1`); `sigma`: `[B,1,H,W]`; returns
/// `[B,S,H,W]`.
///
/// # Panics
/// If `sigma` does not have one channel or the batch or spatial sizes differ. Values are not
/// checked: `sigma <= 0` gives NaN or infinity (the conformance adapter rejects it).
///
/// # Reference
/// D3VO's objective as re-implemented in `as821/D3VO monodepth2/trainer.py`
/// (reference-semantics.md 4.2); paper section 3.4 ("min pe / Sigma + log Sigma").
///
/// # Difference
/// None. How sigma is produced (D3VO re-implementation: `10 sigmoid + 0.1`) is a training
/// choice, not part of this function; `sigma > 0` is checked at the boundary, by the
/// conformance adapter (DIFFERENCE(uncertainty-sigma-at-boundary)).
pub fn uncertainty_loss(errors: Tensor<4>, sigma: Tensor<4>) -> Tensor<4> {
    let function = "uncertainty_loss";
    check::channels(function, "sigma", &sigma, 1);
    let (e, s) = (errors.dims(), sigma.dims());
    assert!(
        e[0] == s[0] && e[2] == s[2] && e[3] == s[3],
        "{function}: `errors` and `sigma` must agree in batch, height and width, found {e:?} and {s:?}"
    );
    errors.div(sigma.clone()).add(sigma.log())
}

/// L1/2 sparsity of a motion field: an L1-like penalty relative to each channel's mean
/// magnitude.
///
/// # Formula
/// ```text
/// a    = |motion|
/// m    = stop_gradient(mean over H,W of a)                 per (batch, channel), [B,C,1,1]
/// loss = mean over B,C,H,W of 2 m sqrt(a / (m + 1e-24) + 1)
/// ```
/// An all-zero field gives 0 (finite: `a / 1e-24 = 0`), with a zero gradient.
///
/// # Shapes
/// `motion`: `[B,3,H,W]`; returns `[1]`.
///
/// # Panics
/// If `motion` does not have three channels.
///
/// # Reference
/// depth_and_motion_learning `losses/regularizers.py sqrt_sparsity`
/// (reference-semantics.md 4.3.6, 9.3 item 8); paper eq. 9.
///
/// # Difference
/// Applied to the field as given: DML first normalises the residual field by the RMS (times
/// sqrt 3) of the total field (`normalize_motion_map`); that is the caller's step. The
/// reference is NHWC; the means here are over the same axes of an NCHW tensor
/// (DIFFERENCE(motion-regularisers-field-as-given)).
pub fn sqrt_sparsity(motion: Tensor<4>) -> Tensor<1> {
    check::channels("sqrt_sparsity", "motion", &motion, 3);
    let a = motion.abs();
    let m = a.clone().mean_dim(3).mean_dim(2).detach();
    let ratio = a.div(m.clone().add_scalar(SPARSITY_EPS));
    let terms = ratio.add_scalar(1.0).sqrt().mul(m).mul_scalar(2.0);
    mean_all(terms)
}

/// Group smoothness of a motion field: the mean per-channel gradient magnitude, with
/// backward differences.
///
/// # Formula
/// ```text
/// d1[y,x] = t[y,x] - t[y-1,x]        (rows;    row 0 wraps to t[0,x] - t[H-1,x])
/// d2[y,x] = t[y,x] - t[y,x-1]        (columns; column 0 wraps to t[y,0] - t[y,W-1])
/// Crop: drop row 0 and column 0 of d1 and d2;  Wrap: keep them
/// loss = mean over B,C and the kept H,W of sqrt(1e-24 + d1^2 + d2^2)      (per channel)
/// ```
///
/// # Shapes
/// `motion`: `[B,3,H,W]`, with `H, W >= 2` for [`Boundary::Crop`]; returns `[1]`.
///
/// # Panics
/// If `motion` does not have three channels, or `H < 2` or `W < 2` with
/// [`Boundary::Crop`].
///
/// # Reference
/// depth_and_motion_learning `losses/regularizers.py l1smoothness`
/// (reference-semantics.md 4.3.6, 9.3 item 9). `Boundary::Wrap` is DML's `wrap_around = true`
/// (and WILD's `_smoothness`).
///
/// # Difference
/// Applied to the field as given (DML normalises it first, see [`sqrt_sparsity`]). Without
/// wrap-around, H or W below 2 panics where the reference would return NaN
/// (DIFFERENCE(motion-smoothness-min-size)).
pub fn motion_smoothness(motion: Tensor<4>, boundary: Boundary) -> Tensor<1> {
    let function = "motion_smoothness";
    check::channels(function, "motion", &motion, 3);
    let [_, _, h, w] = motion.dims();
    let (d1, d2) = match boundary {
        Boundary::Crop => {
            assert!(
                h >= 2 && w >= 2,
                "{function}: cropping needs H >= 2 and W >= 2, found shape {:?}",
                motion.dims()
            );
            let kept = motion.clone().slice_dim(2, 1..).slice_dim(3, 1..);
            let above = motion.clone().slice_dim(2, ..h - 1).slice_dim(3, 1..);
            let left = motion.slice_dim(2, 1..).slice_dim(3, ..w - 1);
            (kept.clone().sub(above), kept.sub(left))
        }
        Boundary::Wrap => {
            let above = motion.clone().roll_dim(1, 2);
            let left = motion.clone().roll_dim(1, 3);
            (motion.clone().sub(above), motion.sub(left))
        }
    };
    let magnitude = d1.square().add(d2.square()).add_scalar(SMOOTHNESS_EPS).sqrt();
    mean_all(magnitude)
}

/// The epsilon under the square root of [`normalize_motion_field`]'s RMS.
pub const MOTION_NORMALIZE_EPS: f32 = 1e-12;

/// A residual motion field divided by the RMS of the whole field (residual plus the camera's
/// translation), times sqrt 3: the input of the motion regularisers.
///
/// # Formula
/// ```text
/// total  = residual + background                       (background broadcast over H, W)
/// rms[n] = mean_{c,y,x} total[n,c,y,x]^2               (per batch element)
/// out    = residual / sqrt(3 rms + 1e-12)
/// ```
///
/// # Shapes
/// `residual`: `[N,3,H,W]`; `background`: `[N,3,1,1]` (the pose's translation); returns
/// `[N,3,H,W]`.
///
/// # Panics
/// If `residual` does not have three channels or `background` is not `[N,3,1,1]`.
///
/// # Reference
/// depth_and_motion_learning `regularizers.py normalize_motion_map` applied to the residual
/// field (reference-semantics.md 4.3.6).
///
/// # Difference
/// NCHW instead of NHWC; the means are over the same axes. No stop-gradient on the RMS
/// (reference-semantics.md 4.3.6 names none).
pub fn normalize_motion_field(residual: Tensor<4>, background: Tensor<4>) -> Tensor<4> {
    let function = "normalize_motion_field";
    check::channels(function, "residual", &residual, 3);
    let n = residual.dims()[0];
    check::exact_shape(function, "background", &background, [n, 3, 1, 1], ("residual", &residual));
    let total = residual.clone() + background;
    let rms = total.powi_scalar(2).mean_dim(1).mean_dim(2).mean_dim(3);
    residual / rms.mul_scalar(3.0).add_scalar(MOTION_NORMALIZE_EPS).sqrt()
}

/// The first minimum over dim 1 and its index (as a float), channel by channel.
fn first_min(x: Tensor<4>) -> (Tensor<4>, Tensor<4>) {
    let channels = x.dims()[1];
    let mut min = x.clone().slice_dim(1, 0..1);
    let mut index = min.zeros_like().detach();
    for s in 1..channels {
        let candidate = x.clone().slice_dim(1, s..s + 1);
        let better = candidate.clone().lower(min.clone());
        index = index.mask_fill(better.clone(), s as f32);
        min = min.mask_where(better, candidate);
    }
    (min, index)
}

/// Panics unless the two named tensors have the same shape.
fn same_shape(function: &str, a: (&str, &Tensor<4>), b: (&str, &Tensor<4>)) {
    assert!(
        a.1.dims() == b.1.dims(),
        "{function}: `{}` and `{}` must have the same shape, found {:?} and {:?}",
        a.0,
        b.0,
        a.1.dims(),
        b.1.dims()
    );
}
