"""Helpers the family modules share: the float32 cast and the float32 reductions the contract
names (docs/contract.md, "Function by function"), each in the order it prescribes."""

import numpy as np

F32 = np.float32


def f32(x):
    """`x` as float32: an array, or a param (a float64 number) rounded once."""
    return np.asarray(x, dtype=F32)


def reduce_in_order(z, axes, op=np.mean):
    """`op` (np.mean or np.sum) over `axes`, one dimension at a time in the order given,
    keepdims, in float32."""
    for axis in axes:
        z = op(z, axis=axis, keepdims=True, dtype=F32)
    return z


def channel_mean(z):
    """Mean over dim 1 (the channels) with keepdims: the float32 sum / C."""
    return reduce_in_order(z, (1,))


def scalar_mean(z):
    """Mean over every element, one dimension at a time, the last first; shape []."""
    return reduce_in_order(z, reversed(range(z.ndim))).reshape(())


def flat_mean(z):
    """Mean over every element as one float32 reduction (numpy's summation order over the
    flattened array, as `row_loss` takes its means); a float32 scalar."""
    return F32(z.mean(dtype=F32))
