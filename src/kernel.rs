//! The scaffold of the crate's own kernels (the convolution, the deformable convolution,
//! reflection padding, ELU and the fused photometric error): where a tensor lives
//! ([`place`]), the conversions between burn's tensors and the host values a kernel computes
//! on, the reflected index of padding, and the recording of one autodiff op with its own
//! backward ([`record`]). Each kernel is then its geometry, its forward and its backward.
//!
//! # Backends
//! A kernel runs on flex autodiff ([`Placed::Tracked`]: one op with its own backward), on
//! plain flex ([`Placed::Plain`]: the forward alone), and hands any other tensor (another
//! backend, a mix of backends) to the composition it replaces ([`Placed::Other`]).
//!
//! # Values
//! Kernels compute on contiguous f32 host values ([`f32_values`], [`f32_slice`]) and write
//! their results back as flex tensors of a shape ([`flex_tensor`]).

use burn::tensor::{Tensor, TensorData};
use burn_autodiff::Autodiff;
use burn_autodiff::NodeId;
use burn_autodiff::checkpoint::strategy::NoCheckpointing;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, NodeGuard, OpsKind};
use burn_flex::{Flex, FlexTensor};

/// flex with autodiff: the backend the crate trains on.
pub(crate) type Ad = Autodiff<Flex>;
/// A float tensor of [`Ad`].
pub(crate) type AdTensor = <Ad as burn::backend::BackendTypes>::FloatTensorPrimitive;

/// Where a tensor lives, as a kernel sees it.
pub(crate) enum Placed {
    /// On flex autodiff: the kernel records one op with its own backward.
    Tracked(AdTensor),
    /// On plain flex: the kernel's forward alone.
    Plain(FlexTensor),
    /// Elsewhere: the composition the kernel replaces.
    Other,
}

/// Where `x` lives.
pub(crate) fn place<const D: usize>(x: &Tensor<D>) -> Placed {
    if let Ok(tracked) = x.clone().try_into_primitive::<Ad>() {
        Placed::Tracked(tracked)
    } else if let Ok(plain) = x.clone().try_into_primitive::<Flex>() {
        Placed::Plain(plain)
    } else {
        Placed::Other
    }
}

/// A tracked primitive as a tensor.
pub(crate) fn from_tracked<const D: usize>(t: AdTensor) -> Tensor<D> {
    Tensor::from_primitive::<Ad>(t)
}

/// A plain flex primitive as a tensor.
pub(crate) fn from_plain<const D: usize>(t: FlexTensor) -> Tensor<D> {
    Tensor::from_primitive::<Flex>(t)
}

/// A plain flex tensor's primitive.
///
/// # Panics
/// If `t` is not on plain flex (a kernel's own intermediate always is).
pub(crate) fn to_plain<const D: usize>(t: Tensor<D>) -> FlexTensor {
    t.try_into_primitive::<Flex>().expect("a kernel's intermediate is a flex tensor")
}

/// `t` with a contiguous layout (itself when it has one).
pub(crate) fn contiguous(t: &FlexTensor) -> FlexTensor {
    if t.is_contiguous() { t.clone() } else { t.to_contiguous() }
}

/// The values of a contiguous f32 tensor.
///
/// # Panics
/// If `t` is not contiguous or not f32 (the kernels' callers pass f32 tensors; weights of
/// another dtype are converted or refused where they are read).
pub(crate) fn f32_slice(t: &FlexTensor) -> &[f32] {
    t.as_slice::<f32>().expect("a kernel computes on contiguous f32 tensors")
}

/// The values of an f32 tensor, in row-major order.
///
/// # Panics
/// As [`f32_slice`] for a tensor that is not f32.
pub(crate) fn f32_values(t: &FlexTensor) -> Vec<f32> {
    f32_slice(&contiguous(t)).to_vec()
}

/// A flex tensor of `shape` holding `values` (row-major).
pub(crate) fn flex_tensor(values: Vec<f32>, shape: Vec<usize>) -> FlexTensor {
    FlexTensor::from_data(TensorData::new(values, shape))
}

/// Registers `values` of `shape` as the gradient of `node`.
pub(crate) fn register(grads: &mut Gradients, node: NodeId, values: Vec<f32>, shape: Vec<usize>) {
    grads.register::<Flex>(node, flex_tensor(values, shape));
}

/// The unpadded index of padded index `i` under reflection padding of `pad` of an axis of
/// length `n`: `pad - 1 -> 1`, `n + pad -> n - 2` (the edge is not repeated; PyTorch's
/// `ReflectionPad2d`).
pub(crate) fn reflect(i: usize, pad: usize, n: usize) -> usize {
    let position = i as isize - pad as isize;
    let reflected = if position < 0 {
        -position
    } else if position >= n as isize {
        2 * (n as isize - 1) - position
    } else {
        position
    };
    reflected as usize
}

/// Records `op` with the parents `nodes` as one autodiff op: `forward` computes the output
/// (and whatever the state is made of), and, when any parent needs a gradient, `state` makes
/// the backward's state from it, given a checkpointer (`checkpoint(t)` keeps parent `t` for
/// the backward and returns its node).
pub(crate) fn record<B, X, const N: usize, const D: usize>(
    op: B,
    nodes: [NodeGuard; N],
    forward: impl FnOnce() -> (FlexTensor, X),
    state: impl FnOnce(&mut dyn FnMut(&AdTensor) -> NodeId, X) -> B::State,
) -> Tensor<D>
where
    B: Backward<Flex, N>,
{
    let out = match op.prepare::<NoCheckpointing>(nodes).compute_bound().stateful() {
        OpsKind::Tracked(mut prep) => {
            let (out, extra) = forward();
            let state = state(&mut |t| prep.checkpoint(t), extra);
            prep.finish(state, out)
        }
        OpsKind::UnTracked(prep) => prep.finish(forward().0),
    };
    from_tracked(out)
}
