"""Family `masks` of the contract (docs/contract.md, "Function by function"), in numpy.

Every function takes float32 NCHW arrays and computes in float32.
"""

import numpy as np

from monodepth_contract._common import F32, f32, reduce_in_order, scalar_mean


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
    best, index = _first_min(f32(inputs["errors"]))
    return {"min": best, "argmin": index}


def _auto_mask(reprojection_min, identity_errors, tie_noise):
    """(loss_map, won): `im` the first minimum over dim 1 of `identity_errors + tie_noise`,
    `won = reprojection_min < im` (identity wins ties),
    `loss_map = where(won, reprojection_min, im)`."""
    im, _ = _first_min(identity_errors + tie_noise)
    won = reprojection_min < im
    return np.where(won, reprojection_min, im), won


def auto_mask(inputs, params):
    """`ident = identity_errors + tie_noise`; `im`, `rm` the first minima over dim 1 of ident
    and of the reprojection errors; `won = rm < im` (identity wins ties);
    `loss_map = where(won, rm, im)`, `mask = float(won)`."""
    rm, _ = _first_min(f32(inputs["reprojection_errors"]))
    loss_map, won = _auto_mask(rm, f32(inputs["identity_errors"]), f32(inputs["tie_noise"]))
    return {"loss_map": loss_map, "mask": won.astype(F32)}


def _depth_consistency(warped, sampled, valid):
    """Boolean `(valid == 1) & (warped < sampled)`, strict `<`."""
    return (valid == F32(1.0)) & (warped < sampled)


def depth_consistency_mask(inputs, params):
    """`mask = float((valid == 1) & (warped_depth < sampled_depth))`, strict `<`."""
    mask = _depth_consistency(
        f32(inputs["warped_depth"]), f32(inputs["sampled_depth"]), f32(inputs["valid"])
    )
    return {"mask": mask.astype(F32)}


def _uncertainty(errors, sigma):
    """`errors / sigma + ln(sigma)` (the division rounded to float32, then the log added)."""
    return errors / sigma + np.log(sigma)


def uncertainty_loss(inputs, params):
    """`out = errors / sigma + ln(sigma)` (the division rounded to float32, then the log
    added)."""
    return {"out": _uncertainty(f32(inputs["errors"]), f32(inputs["sigma"]))}


def _sqrt_sparsity(motion, mean=scalar_mean):
    """`a = |t|`, `m = mean over W then H of a` per (batch, channel),
    `mean(sqrt(a/(m + 1e-24) + 1) * m * 2)`, `mean` by default one dimension at a time."""
    a = np.abs(motion)
    m = reduce_in_order(a, (3, 2))
    return mean(np.sqrt(a / (m + F32(1e-24)) + F32(1.0)) * m * F32(2.0))


def sqrt_sparsity(inputs, params):
    """`a = |t|`, `m = mean over W then H of a` per (batch, channel),
    `loss = mean(sqrt(a/(m + 1e-24) + 1) * m * 2)` over all elements."""
    return {"loss": _sqrt_sparsity(f32(inputs["motion"]))}


def _motion_smoothness(t, wrap_around=False, mean=scalar_mean):
    """`mean(sqrt(d1^2 + d2^2 + 1e-24))` of the backward differences `d1 = t - roll(t, 1, H)`,
    `d2 = t - roll(t, 1, W)`, cropped to `[:, :, 1:, 1:]` unless `wrap_around`."""
    d1 = t - np.roll(t, 1, axis=2)
    d2 = t - np.roll(t, 1, axis=3)
    if not wrap_around:
        d1 = d1[:, :, 1:, 1:]
        d2 = d2[:, :, 1:, 1:]
    return mean(np.sqrt(d1 * d1 + d2 * d2 + F32(1e-24)))


def motion_smoothness(inputs, params):
    """`d1 = t - roll(t, 1, H)`, `d2 = t - roll(t, 1, W)`, cropped to `[:, :, 1:, 1:]` unless
    `wrap_around`; `loss = mean(sqrt(d1^2 + d2^2 + 1e-24))` over B, C and the positions."""
    loss = _motion_smoothness(f32(inputs["motion"]), bool(params.get("wrap_around", False)))
    return {"loss": loss}


FUNCTIONS = {
    "min_reprojection": min_reprojection,
    "auto_mask": auto_mask,
    "depth_consistency_mask": depth_consistency_mask,
    "uncertainty_loss": uncertainty_loss,
    "sqrt_sparsity": sqrt_sparsity,
    "motion_smoothness": motion_smoothness,
}
