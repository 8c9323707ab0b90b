//! Depth representations (paper section 3.1, eqs. 1-3) and the depth-variance regulariser.

use burn::tensor::Tensor;

use super::check;
use super::reduce::mean_all;

/// monodepth2's default depth range of the scaled-disparity representation.
pub const DEFAULT_MIN_DEPTH: f64 = 0.1;
/// See [`DEFAULT_MIN_DEPTH`].
pub const DEFAULT_MAX_DEPTH: f64 = 100.0;
/// Above this input, softplus returns its input (PyTorch's `Softplus` threshold).
pub const SOFTPLUS_THRESHOLD: f32 = 20.0;

/// Scaled disparity: maps a sigmoid output to disparity in `[1/max_depth, 1/min_depth]` and
/// to depth.
///
/// # Formula
/// ```text
/// disp  = 1/max_depth + (1/min_depth - 1/max_depth) * sigmoid
/// depth = 1 / disp
/// ```
/// Both constants are computed in f64 and rounded to f32 once, as PyTorch does with Python
/// floats: for the defaults, disp = 0.01 + 9.99 sigmoid (0.009999999776 and 9.989999771).
///
/// # Shapes
/// `sigmoid`: `[B,1,H,W]`; returns `(disp, depth)`, both `[B,1,H,W]`.
///
/// # Panics
/// If `sigmoid` does not have one channel, or unless `0 < min_depth < max_depth`.
///
/// # Reference
/// monodepth2 `layers.py disp_to_depth` (reference-semantics.md 1.1); paper eq. 2.
///
/// # Difference
/// None.
pub fn scaled_disparity_to_depth(
    sigmoid: Tensor<4>,
    min_depth: f64,
    max_depth: f64,
) -> (Tensor<4>, Tensor<4>) {
    check::channels("scaled_disparity_to_depth", "sigmoid", &sigmoid, 1);
    assert!(
        min_depth > 0.0 && min_depth < max_depth,
        "scaled_disparity_to_depth: need 0 < min_depth < max_depth, found {min_depth} and {max_depth}"
    );
    let min_disp = 1.0 / max_depth;
    let max_disp = 1.0 / min_depth;
    let disp = sigmoid.mul_scalar((max_disp - min_disp) as f32).add_scalar(min_disp as f32);
    let depth = disp.clone().recip();
    (disp, depth)
}

/// Plain disparity: depth is the reciprocal of the network output.
///
/// # Formula
/// ```text
/// depth = 1 / disp
/// ```
///
/// # Shapes
/// `disp`: `[B,1,H,W]`, every element > 0; returns `[B,1,H,W]`.
///
/// # Panics
/// If `disp` does not have one channel. Values are not checked (a zero gives infinity).
///
/// # Reference
/// Paper eq. 1 (reference-semantics.md 1.2).
///
/// # Difference
/// None here; which activation produces `disp` is a training choice
/// (DIFFERENCE(disparity-sigmoid-clamped)).
pub fn disparity_to_depth(disp: Tensor<4>) -> Tensor<4> {
    check::channels("disparity_to_depth", "disp", &disp, 1);
    disp.recip()
}

/// Softplus depth: the network output passed through a numerically stable softplus.
///
/// # Formula
/// ```text
/// depth = x                      if x > 20
///         ln(1 + e^min(x, 20))   otherwise
/// ```
/// The `min` keeps the unused branch finite so its gradient is 0, not NaN. The gradient is
/// sigmoid(x) below the threshold and 1 above it, as in PyTorch.
///
/// # Shapes
/// `x`: `[B,1,H,W]`; returns `[B,1,H,W]`, every element >= 0.
///
/// # Panics
/// If `x` does not have one channel.
///
/// # Reference
/// depth_and_motion_learning `depth_prediction_nets.py` (reference-semantics.md 1.3);
/// paper eq. 3. The threshold form is PyTorch's `Softplus(beta=1, threshold=20)`.
///
/// # Difference
/// None (TF's threshold differs only below float32 precision;
/// DIFFERENCE(softplus-threshold-20)).
pub fn softplus_depth(x: Tensor<4>) -> Tensor<4> {
    check::channels("softplus_depth", "x", &x, 1);
    let above = x.clone().greater_elem(SOFTPLUS_THRESHOLD);
    let soft = x.clone().clamp_max(SOFTPLUS_THRESHOLD).exp().log1p();
    soft.mask_where(above, x)
}

/// The inverse variance of mean-normalised depth, the regulariser the paper adds to the
/// disparity and softplus representations.
///
/// # Formula
/// ```text
/// mu   = mean(depth)                       over all B*H*W elements
/// var  = mean((depth / mu - 1)^2)          over all elements
/// loss = 1 / var
/// ```
/// Gradients flow through `mu` and `var`. A constant depth gives `var = 0` and an infinite
/// loss; the training loop's divergence guard reports that.
///
/// # Shapes
/// `depth`: `[B,1,H,W]`; returns a one-element tensor `[1]`.
///
/// # Panics
/// If `depth` does not have one channel.
///
/// # Reference
/// depth_and_motion_learning `losses/loss_aggregator.py` (reference-semantics.md 1.4);
/// paper section 3.1 ("the inverse of the variance of depth maps").
///
/// # Difference
/// The reference stacks the depths of both frames of a pair; here the caller decides what
/// goes into the batch (DIFFERENCE(variance-loss-batch-as-given)). Reductions run dimension
/// by dimension (deterministic). The loss is a `[1]` tensor, not a scalar: burn has no
/// rank-0 tensor (DIFFERENCE(scalars-rank-one)).
pub fn depth_variance_loss(depth: Tensor<4>) -> Tensor<1> {
    check::channels("depth_variance_loss", "depth", &depth, 1);
    let mu = mean_all(depth.clone()).reshape([1, 1, 1, 1]);
    let centred = depth.div(mu).sub_scalar(1.0);
    mean_all(centred.square()).recip()
}
