"""Family `masks` of the contract (docs/contract.md, "Function by function"), in numpy.

Every function takes float32 NCHW arrays and computes in float32.
"""

import numpy as np

F32 = np.float32


def _f32(x):
    return np.asarray(x, dtype=F32)


def _scalar_mean(z):
    """Mean over every element, one dimension at a time, last first; shape []."""
    for axis in reversed(range(z.ndim)):
        z = np.mean(z, axis=axis, keepdims=True, dtype=F32)
    return z.reshape(())


def _first_min(z):
    """(min, index) over dim 1 with a strict `<`, channel by channel: ties go to the lowest
    index and a NaN candidate never replaces the current minimum."""
    best = z[:, 0:1].copy()
    index = np.zeros_like(best)
    for s in range(1, z.shape[1]):
        candidate = z[:, s:s + 1]
        better = candidate < best
        best = np.where(better, candidate, best)
        index = np.where(better, F32(s), index)
    return best, index


def min_reprojection(inputs, params):
    """`min`, `argmin` [B,1,H,W]: the first minimum over the sources (strict `<`, ties to the
    lowest index), the index as float32."""
    best, index = _first_min(_f32(inputs["errors"]))
    return {"min": best, "argmin": index}


def auto_mask(inputs, params):
    """`ident = identity_errors + tie_noise`; `im`, `rm` the first minima over dim 1 of ident
    and of the reprojection errors; `won = rm < im` (identity wins ties);
    `loss_map = where(won, rm, im)`, `mask = float(won)`."""
    ident = _f32(inputs["identity_errors"]) + _f32(inputs["tie_noise"])
    im, _ = _first_min(ident)
    rm, _ = _first_min(_f32(inputs["reprojection_errors"]))
    won = rm < im
    return {"loss_map": np.where(won, rm, im), "mask": won.astype(F32)}


def depth_consistency_mask(inputs, params):
    """`mask = float((valid == 1) & (warped_depth < sampled_depth))`, strict `<`."""
    warped = _f32(inputs["warped_depth"])
    sampled = _f32(inputs["sampled_depth"])
    valid = _f32(inputs["valid"])
    return {"mask": ((valid == F32(1.0)) & (warped < sampled)).astype(F32)}


def uncertainty_loss(inputs, params):
    """`out = errors / sigma + ln(sigma)` (the division rounded to float32, then the log
    added)."""
    errors = _f32(inputs["errors"])
    sigma = _f32(inputs["sigma"])
    return {"out": errors / sigma + np.log(sigma)}


def sqrt_sparsity(inputs, params):
    """`a = |t|`, `m = mean over W then H of a` per (batch, channel),
    `loss = mean(sqrt(a/(m + 1e-24) + 1) * m * 2)` over all elements."""
    a = np.abs(_f32(inputs["motion"]))
    m = np.mean(np.mean(a, axis=3, keepdims=True, dtype=F32), axis=2, keepdims=True,
                dtype=F32)
    terms = np.sqrt(a / (m + F32(1e-24)) + F32(1.0)) * m * F32(2.0)
    return {"loss": _scalar_mean(terms)}


def motion_smoothness(inputs, params):
    """`d1 = t - roll(t, 1, H)`, `d2 = t - roll(t, 1, W)`, cropped to `[:, :, 1:, 1:]` unless
    `wrap_around`; `loss = mean(sqrt(d1^2 + d2^2 + 1e-24))` over B, C and the positions."""
    t = _f32(inputs["motion"])
    wrap = bool(params.get("wrap_around", False))
    d1 = t - np.roll(t, 1, axis=2)
    d2 = t - np.roll(t, 1, axis=3)
    if not wrap:
        d1 = d1[:, :, 1:, 1:]
        d2 = d2[:, :, 1:, 1:]
    return {"loss": _scalar_mean(np.sqrt(d1 * d1 + d2 * d2 + F32(1e-24)))}


FUNCTIONS = {
    "min_reprojection": min_reprojection,
    "auto_mask": auto_mask,
    "depth_consistency_mask": depth_consistency_mask,
    "uncertainty_loss": uncertainty_loss,
    "sqrt_sparsity": sqrt_sparsity,
    "motion_smoothness": motion_smoothness,
}
