//! Shape assertions shared by the pure functions. Each panics with a message that names the
//! function, the argument and the shapes involved.

use burn::tensor::Tensor;

/// Panics unless `tensor` has `channels` channels (dim 1 of NCHW).
pub(crate) fn channels<const D: usize>(function: &str, name: &str, tensor: &Tensor<D>, c: usize) {
    let dims = tensor.dims();
    assert!(
        D >= 2 && dims[1] == c,
        "{function}: `{name}` must have {c} channel(s) (dim 1), found shape {dims:?}"
    );
}
