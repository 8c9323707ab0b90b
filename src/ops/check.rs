//! Shape assertions shared by the pure functions. Each panics with a message that names the
//! function, the argument and the shapes involved. These are checks the references do not
//! make; the golden adapters return the crate error for the same inputs
//! (DIFFERENCE(input-checks)).

use burn::tensor::Tensor;

/// Panics unless `tensor` has `channels` channels (dim 1 of NCHW).
pub(crate) fn channels<const D: usize>(function: &str, name: &str, tensor: &Tensor<D>, c: usize) {
    let dims = tensor.dims();
    assert!(
        D >= 2 && dims[1] == c,
        "{function}: `{name}` must have {c} channel(s) (dim 1), found shape {dims:?}"
    );
}

/// Panics unless `a` and `b` have the same shape.
pub(crate) fn same_shape<const D: usize>(
    function: &str,
    (name_a, a): (&str, &Tensor<D>),
    (name_b, b): (&str, &Tensor<D>),
) {
    let (da, db) = (a.dims(), b.dims());
    assert!(
        da == db,
        "{function}: `{name_a}` and `{name_b}` must have the same shape, found {da:?} and {db:?}"
    );
}

/// Panics unless `tensor` has exactly the shape `expected`; the message also gives the shape
/// of `other`, the argument the expected shape was derived from.
pub(crate) fn exact_shape<const D: usize, const E: usize>(
    function: &str,
    name: &str,
    tensor: &Tensor<D>,
    expected: [usize; D],
    (other_name, other): (&str, &Tensor<E>),
) {
    let dims = tensor.dims();
    assert!(
        dims == expected,
        "{function}: `{name}` must have shape {expected:?} (from `{other_name}` of shape {:?}), found {dims:?}",
        other.dims()
    );
}

/// Panics unless the last two dims (H, W of NCHW) of `tensor` are at least `min`.
pub(crate) fn min_spatial<const D: usize>(
    function: &str,
    name: &str,
    tensor: &Tensor<D>,
    min: usize,
) {
    let dims = tensor.dims();
    assert!(
        D >= 2 && dims[D - 2] >= min && dims[D - 1] >= min,
        "{function}: `{name}` must be at least {min}x{min} in H and W, found shape {dims:?}"
    );
}
