//! Reflection padding as one autodiff op: the forward pass copies, the backward pass folds the
//! padded gradient back onto the input.
//!
//! # Why
//! burn 0.22's `pad(.., PadMode::Reflect)` through autodiff takes 34 ms forward and backward
//! for `[4, 16, 64, 224]` on the development machine (1.8 ms for `[4, 32, 32, 112]`, half the
//! values), and the decoder pads two maps of that size per pass.
//!
//! # Determinism
//! Each channel plane is one rayon task; an input element sums its padded copies in
//! ascending order of the output index.

use burn::tensor::Tensor;
use burn::tensor::ops::PadMode;
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, Ops};
use burn_flex::Flex;
use rayon::prelude::*;

use crate::kernel::{Placed, f32_values, flex_tensor, place, record, reflect, register};

fn pad_planes(x: &[f32], [h, w]: [usize; 2], pad: usize) -> Vec<f32> {
    let (ho, wo) = (h + 2 * pad, w + 2 * pad);
    let mut out = vec![0.0f32; x.len() / (h * w) * ho * wo];
    out.par_chunks_mut(ho * wo).zip(x.par_chunks(h * w)).for_each(|(dst, src)| {
        for y in 0..ho {
            let line = &src[reflect(y, pad, h) * w..][..w];
            for (xo, value) in dst[y * wo..(y + 1) * wo].iter_mut().enumerate() {
                *value = line[reflect(xo, pad, w)];
            }
        }
    });
    out
}

fn fold_planes(grad: &[f32], [h, w]: [usize; 2], pad: usize) -> Vec<f32> {
    let (ho, wo) = (h + 2 * pad, w + 2 * pad);
    let mut out = vec![0.0f32; grad.len() / (ho * wo) * h * w];
    out.par_chunks_mut(h * w).zip(grad.par_chunks(ho * wo)).for_each(|(dst, src)| {
        for y in 0..ho {
            let line = &mut dst[reflect(y, pad, h) * w..][..w];
            for (xo, &value) in src[y * wo..(y + 1) * wo].iter().enumerate() {
                line[reflect(xo, pad, w)] += value;
            }
        }
    });
    out
}

#[derive(Debug)]
struct PadBackward;

impl Backward<Flex, 1> for PadBackward {
    type State = ([usize; 4], usize);

    fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let grad = grads.consume::<Flex>(&ops.node);
        let [parent] = ops.parents;
        let Some(node) = parent else { return };
        let ([b, c, h, w], pad) = ops.state;
        let folded = fold_planes(&f32_values(&grad), [h, w], pad);
        register(grads, node.id, folded, vec![b, c, h, w]);
    }
}

/// Reflection padding of `pad` on all four sides (PyTorch `nn.ReflectionPad2d(pad)`).
///
/// # Formula
/// ```text
/// y[b, c, i, j] = x[b, c, r(i - pad, H), r(j - pad, W)],  r(-k) = k, r(n - 1 + k) = n - 1 - k
/// ```
///
/// # Shapes
/// `[B, C, H, W] -> [B, C, H + 2 pad, W + 2 pad]`
///
/// # Panics
/// Unless `pad < H` and `pad < W` (burn's rule for reflection).
///
/// # Reference
/// burn `Tensor::pad` with [`PadMode::Reflect`] (the values are its own; tensors off flex
/// autodiff take it).
///
/// # Difference
/// The gradient of an element with several padded copies adds them in another order than
/// burn's composition: equal to float rounding (tested).
pub fn reflect_pad(x: Tensor<4>, pad: usize) -> Tensor<4> {
    let dims = x.dims();
    assert!(
        pad < dims[2] && pad < dims[3],
        "reflect_pad: the padding {pad} must be smaller than the height and width of {dims:?}"
    );
    let Placed::Tracked(tracked) = place(&x) else {
        return x.pad((pad, pad, pad, pad), PadMode::Reflect);
    };
    let [b, c, h, w] = dims;
    let forward = || {
        let padded = pad_planes(&f32_values(tracked.primitive()), [h, w], pad);
        (flex_tensor(padded, vec![b, c, h + 2 * pad, w + 2 * pad]), ())
    };
    record(PadBackward, [tracked.node()], forward, |_, ()| (dims, pad))
}
