"""Family `loss` (docs/contract.md, "Function by function"): the pieces the training loss
composes, as pure numpy functions in float32.

The other families' pieces these compose (SSIM, weighted SSIM, the first minimum, ...) are
imported from their modules; the private helpers here are what `row_loss` composes too.
"""

import numpy as np

from monodepth_contract._common import F32, channel_mean, f32, reduce_in_order, scalar_mean
from monodepth_contract.masks import _first_min
from monodepth_contract.photometric import _mix_ssim_l1, _reflect_pad1, _weighted_ssim


def _check_mask(mask):
    if not np.all((mask == 0.0) | (mask == 1.0)):
        raise ValueError("mask must hold exactly 0.0 or 1.0")


# --------------------------------------------------------------------------------------
# The family's function ids.
# --------------------------------------------------------------------------------------


def _invert_brightness(a, b):
    """(1/a, (-b)/a): the pair that undoes I' = a I + b (a true division), in float32."""
    return F32(1.0) / a, (-b) / a


def invert_brightness(inputs, params):
    """`invert_brightness`: inv_a = 1/a, inv_b = (-b)/a (a true division), in float32;
    the pair that undoes I' = a I + b. Every a must be > 0."""
    a, b = inputs["a"], inputs["b"]
    if not np.all(a > 0):
        raise ValueError("every a must be > 0")
    inv_a, inv_b = _invert_brightness(a, b)
    return {"inv_a": inv_a, "inv_b": inv_b}


def _brightness_penalty(a, b):
    """`brightness_regularizer`'s value: mean over dim 1 then dim 0 of (a-1)^2 + b^2."""
    t = (a - F32(1.0)) ** 2 + b**2
    return scalar_mean(t.reshape(t.shape[0], -1))


def brightness_regularizer(inputs, params):
    """`brightness_regularizer`: loss [] = mean over B of (a - 1)^2 + b^2 (float32)."""
    return {"loss": np.asarray(_brightness_penalty(inputs["a"], inputs["b"]), dtype=F32)}


def _dw_photometric_error(warped, target, weight, c2=9e-6, weight_epsilon=0.01, ssim_weight=0.85):
    """`dw_photometric_error` as an array function (see the id's docstring): the weighted
    SSIM (c1 infinite) of the three inputs reflection-padded by 1, back at HxW."""
    s, wbar = _weighted_ssim(
        _reflect_pad1(warped), _reflect_pad1(target), _reflect_pad1(weight), f32(c2),
        f32(weight_epsilon),
    )
    l1 = channel_mean(np.abs(target - warped))
    return _mix_ssim_l1(channel_mean(s * wbar), l1, ssim_weight)


def dw_photometric_error(inputs, params):
    """`dw_photometric_error`: f32(ssim_weight) mean_c(s wbar) + f32(1 - ssim_weight)
    mean_c |target - warped|, (s, wbar) the weighted SSIM (c1 infinite) of the three inputs
    reflection-padded by 1 (DIFFERENCE(dw-ssim-full-size))."""
    out = _dw_photometric_error(
        inputs["warped"],
        inputs["target"],
        inputs["weight"],
        c2=params.get("c2", 9e-6),
        weight_epsilon=params.get("weight_epsilon", 0.01),
        ssim_weight=params.get("ssim_weight", 0.85),
    )
    return {"out": out}


def _consistency_masked_mean(errors, mask):
    """(mean, counted): sum_s(errors mask) / max(n, 1) and n > 0, n = sum_s mask."""
    n = mask.sum(axis=1, keepdims=True, dtype=F32)
    num = (errors * mask).sum(axis=1, keepdims=True, dtype=F32)
    mean = num / np.maximum(n, F32(1.0))
    counted = np.where(n > 0, F32(1.0), F32(0.0))
    return mean.astype(F32), counted


def consistency_masked_mean(inputs, params):
    """`consistency_masked_mean`: mean = sum_s(errors mask) / max(n, 1), counted = (n > 0),
    n = sum_s mask, per pixel (DIFFERENCE(dc-one-direction))."""
    _check_mask(inputs["mask"])
    mean, counted = _consistency_masked_mean(inputs["errors"], inputs["mask"])
    return {"mean": mean, "counted": counted}


def _penalized_min_reprojection(errors, mask, penalty=10.0):
    """(min, counted): first minimum over s of errors + (1 - mask) penalty, and n > 0."""
    p = errors + (F32(1.0) - mask) * f32(penalty)
    m, _ = _first_min(p)
    counted = np.where(mask.sum(axis=1, keepdims=True, dtype=F32) > 0, F32(1.0), F32(0.0))
    return m, counted


def penalized_min_reprojection(inputs, params):
    """`penalized_min_reprojection`: min = first minimum over s of errors + penalty (1 - mask)
    (ties to the lower index), counted = (sum_s mask > 0); penalty default 10."""
    _check_mask(inputs["mask"])
    penalty = params.get("penalty", 10)
    if penalty < 0:
        raise ValueError("penalty must be >= 0")
    m, counted = _penalized_min_reprojection(inputs["errors"], inputs["mask"], penalty)
    return {"min": m, "counted": counted}


def _normalize_motion_field(residual, background):
    """residual / sqrt(3 ms + 1e-12), ms = mean((residual + background)^2) per batch element,
    reduced over channels, then H, then W."""
    total = residual + background
    ms = reduce_in_order(total * total, (1, 2, 3))  # [N,1,1,1]
    denom = np.sqrt(F32(3.0) * ms + F32(1e-12)).astype(F32)
    return (residual / denom).astype(F32)


def normalize_motion_field(inputs, params):
    """`normalize_motion_field`: out = residual / sqrt(3 mean_{c,y,x}((residual +
    background)^2) + 1e-12) per batch element (DML `normalize_motion_map`)."""
    return {"out": _normalize_motion_field(inputs["residual"], inputs["background"])}


def _projection_validity(grid, z):
    """[B,1,H,W] bool: -1 <= gx < 1, -1 <= gy < 1, z > 0 (NaN invalid)."""
    b, h, w, _ = grid.shape
    gx = grid[..., 0].reshape(b, 1, h, w)
    gy = grid[..., 1].reshape(b, 1, h, w)
    return (gx >= -1) & (gx < 1) & (gy >= -1) & (gy < 1) & (z > 0)


def projection_validity(inputs, params):
    """`projection_validity`: valid = -1 <= gx < 1 and -1 <= gy < 1 and z > 0, as 0.0/1.0
    (left/top inclusive, right/bottom exclusive; any NaN is invalid)."""
    valid = _projection_validity(inputs["grid"], inputs["z"])
    return {"valid": valid.astype(F32)}


FUNCTIONS = {
    "invert_brightness": invert_brightness,
    "brightness_regularizer": brightness_regularizer,
    "dw_photometric_error": dw_photometric_error,
    "consistency_masked_mean": consistency_masked_mean,
    "penalized_min_reprojection": penalized_min_reprojection,
    "normalize_motion_field": normalize_motion_field,
    "projection_validity": projection_validity,
}
