//! The decoder's ELU as one autodiff op: the forward pass is the composition of
//! [`super::decoder::elu`] on plain flex tensors (its bits), the backward one pass.
//!
//! # Why
//! Through autodiff, the composition (compare, clamp, exp, subtract, scale, select) records
//! six ops and runs their six backward passes: 18 ms for `[4, 64, 32, 112]` on the
//! development machine against 0.45 ms for a ReLU, and the decoder applies it to about
//! 3.5 million values per image batch. The gradient here is the composition's, element for
//! element: `g` where `x > 0`, else `(g alpha) exp(min(x, 0))`, the same products in the same
//! order.

use burn::tensor::Tensor;
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, Ops};
use burn_flex::{Flex, FlexTensor};
use rayon::prelude::*;

use crate::kernel::{Placed, f32_values, from_plain, place, record, register, to_plain};

/// `alpha (exp(min(x, 0)) - 1)` where `x <= 0`, `x` elsewhere, and `exp(min(x, 0))`, on
/// plain tensors (the composition of [`super::decoder::elu`]).
pub fn composed(x: Tensor<4>, alpha: f64) -> (Tensor<4>, Tensor<4>) {
    let positive = x.clone().greater_elem(0.0);
    let exp = x.clone().clamp_max(0.0).exp();
    let negative = exp.clone().sub_scalar(1.0).mul_scalar(alpha);
    (negative.mask_where(positive, x), exp)
}

#[derive(Debug)]
struct EluBackward;

#[derive(Debug, Clone)]
struct EluState {
    x: FlexTensor,
    exp: FlexTensor,
    alpha: f32,
}

impl Backward<Flex, 1> for EluBackward {
    type State = EluState;

    fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let grad = grads.consume::<Flex>(&ops.node);
        let [parent] = ops.parents;
        let Some(node) = parent else { return };
        let EluState { x, exp, alpha } = ops.state;
        let shape = x.layout().shape().to_vec();
        let (x, exp, mut grad) = (f32_values(&x), f32_values(&exp), f32_values(&grad));
        grad.par_chunks_mut(1 << 14).enumerate().for_each(|(chunk, g)| {
            let start = chunk << 14;
            for (i, g) in g.iter_mut().enumerate() {
                if x[start + i] <= 0.0 {
                    *g = (*g * alpha) * exp[start + i];
                }
            }
        });
        register(grads, node.id, grad, shape);
    }
}

/// ELU with the composition's values and gradients in one autodiff op on flex autodiff; any
/// other tensor takes the composition itself. See [`super::decoder::elu`] for the formula.
pub fn elu(x: Tensor<4>, alpha: f64) -> Tensor<4> {
    let Placed::Tracked(tracked) = place(&x) else {
        return composed(x, alpha).0;
    };
    let forward = || {
        let (y, exp) = composed(from_plain(tracked.primitive().clone()), alpha);
        (to_plain(y), to_plain(exp))
    };
    let x = tracked.primitive().clone();
    let state = |_: &mut dyn FnMut(&_) -> _, exp| EluState { x, exp, alpha: alpha as f32 };
    record(EluBackward, [tracked.node()], forward, state)
}
