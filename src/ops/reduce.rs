//! Deterministic full reductions.
//!
//! burn's flex backend reduces a whole tensor of >= 4,194,304 elements with a work-stealing
//! parallel sum whose result changes from run to run (burn-notes.md). Reducing one
//! dimension at a time (`sum_dim` / `mean_dim`, sequential per output element) is
//! deterministic, so every full reduction in this crate goes through these functions.

use burn::tensor::Tensor;

/// The mean of all elements, as a one-element tensor of shape `[1]`.
///
/// # Formula
/// ```text
/// mean_all(x) = mean over the last dim, then the next, ... then the first
/// ```
/// Equal to the arithmetic mean of all elements up to float rounding (every slice has the
/// same size), and bit-identical on every run and thread count.
pub fn mean_all<const D: usize>(x: Tensor<D>) -> Tensor<1> {
    let mut reduced = x;
    for dim in (0..D).rev() {
        reduced = reduced.mean_dim(dim);
    }
    reduced.reshape([1])
}

/// The sum of all elements, as a one-element tensor of shape `[1]`, reduced dim by dim.
pub fn sum_all<const D: usize>(x: Tensor<D>) -> Tensor<1> {
    let mut reduced = x;
    for dim in (0..D).rev() {
        reduced = reduced.sum_dim(dim);
    }
    reduced.reshape([1])
}
