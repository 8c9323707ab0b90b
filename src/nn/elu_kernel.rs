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

use burn::tensor::{Tensor, TensorData};
use burn_autodiff::Autodiff;
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::checkpoint::strategy::NoCheckpointing;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, Ops, OpsKind};
use burn_flex::{Flex, FlexTensor};
use rayon::prelude::*;

/// `alpha (exp(min(x, 0)) - 1)` where `x <= 0`, `x` elsewhere, and `exp(min(x, 0))`, on
/// plain tensors (the composition of [`super::decoder::elu`]).
pub fn composed(x: Tensor<4>, alpha: f64) -> (Tensor<4>, Tensor<4>) {
    let positive = x.clone().greater_elem(0.0);
    let exp = x.clone().clamp_max(0.0).exp();
    let negative = exp.clone().sub_scalar(1.0).mul_scalar(alpha);
    (negative.mask_where(positive, x), exp)
}

fn values(t: &FlexTensor) -> Vec<f32> {
    t.to_contiguous().as_slice::<f32>().expect("an f32 flex tensor").to_vec()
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
        let (x, exp, mut grad) = (values(&x), values(&exp), values(&grad));
        grad.par_chunks_mut(1 << 14).enumerate().for_each(|(chunk, g)| {
            let start = chunk << 14;
            for (i, g) in g.iter_mut().enumerate() {
                if x[start + i] <= 0.0 {
                    *g = (*g * alpha) * exp[start + i];
                }
            }
        });
        grads.register::<Flex>(node.id, FlexTensor::from_data(TensorData::new(grad, shape)));
    }
}

/// ELU with the composition's values and gradients in one autodiff op on flex autodiff; any
/// other tensor takes the composition itself. See [`super::decoder::elu`] for the formula.
pub fn elu(x: Tensor<4>, alpha: f64) -> Tensor<4> {
    type Ad = Autodiff<Flex>;
    let tracked = match x.clone().try_into_primitive::<Ad>() {
        Ok(tracked) => tracked,
        Err(_) => return composed(x, alpha).0,
    };
    let forward = |x: &FlexTensor| {
        let (y, exp) = composed(Tensor::from_primitive::<Flex>(x.clone()), alpha);
        let flex = |t: Tensor<4>| t.try_into_primitive::<Flex>().expect("a flex tensor");
        (flex(y), flex(exp))
    };
    let out =
        match EluBackward.prepare::<NoCheckpointing>([tracked.node()]).compute_bound().stateful() {
            OpsKind::Tracked(prep) => {
                let (y, exp) = forward(tracked.primitive());
                let state = EluState { x: tracked.primitive().clone(), exp, alpha: alpha as f32 };
                prep.finish(state, y)
            }
            OpsKind::UnTracked(prep) => prep.finish(forward(tracked.primitive()).0),
        };
    Tensor::from_primitive::<Ad>(out)
}
