"""Family `loss` (docs/contract.md, "Function by function"): the pieces the training loss
composes, as pure numpy functions in float32.

The private helpers below (`_ssim_loss`, `_photometric_error`, `_weighted_ssim_padded`,
`_depth_error_weight`, `_first_min`, ...) are the other families' functions that `row_loss`
composes; they are written here from the contract, not imported from the other modules.
"""

import numpy as np

F32 = np.float32


def _f32(x):
    """A param (float64 number) rounded once to float32."""
    return F32(x)


# --------------------------------------------------------------------------------------
# Shared pieces (contract sections `ssim_loss`, `photometric_error`, `weighted_ssim`,
# `depth_error_weight`, `min_reprojection`).
# --------------------------------------------------------------------------------------


def _reflect_pad(z):
    """Reflection padding by 1 on H and W; index -1 reads 1 (numpy mode "reflect")."""
    return np.pad(z, ((0, 0), (0, 0), (1, 1), (1, 1)), mode="reflect")


def _box3(z):
    """3x3 box mean, stride 1, VALID: the nine shifted slices summed in row-major window
    order (dy outer, dx inner), then / 9 (DIFFERENCE(box-mean-shifted-slices))."""
    h, w = z.shape[-2] - 2, z.shape[-1] - 2
    total = None
    for dy in range(3):
        for dx in range(3):
            part = z[..., dy : dy + h, dx : dx + w]
            total = part.copy() if total is None else total + part
    return total / F32(9.0)


def _ssim_loss(x, y):
    """`ssim_loss`: clip((1 - SSIM)/2, 0, 1) per (b, c), reflection pad 1, 3x3 box mean,
    C1 = 1e-4, C2 = 9e-4 (float32)."""
    c1, c2 = F32(1e-4), F32(9e-4)
    xp, yp = _reflect_pad(x), _reflect_pad(y)
    mu_x, mu_y = _box3(xp), _box3(yp)
    mu_x2, mu_y2, mu_xy = mu_x * mu_x, mu_y * mu_y, mu_x * mu_y
    s_x = _box3(xp * xp) - mu_x2
    s_y = _box3(yp * yp) - mu_y2
    s_xy = _box3(xp * yp) - mu_xy
    n = (F32(2.0) * mu_xy + c1) * (F32(2.0) * s_xy + c2)
    d = ((mu_x2 + mu_y2) + c1) * ((s_x + s_y) + c2)
    return np.clip((F32(1.0) - n / d) / F32(2.0), F32(0.0), F32(1.0))


def _channel_mean(z):
    """Mean over dim 1 with keepdims: sum over channels / C, in float32."""
    return (z.sum(axis=1, keepdims=True, dtype=F32) / F32(z.shape[1])).astype(F32)


def _photometric_error(pred, target, alpha=0.85):
    """`photometric_error` with `use_ssim` true: f32(alpha) mean_c ssim_loss +
    f32(1 - alpha) mean_c |target - pred| (1 - alpha in float64, rounded once)."""
    l1 = _channel_mean(np.abs(target - pred))
    ssim = _channel_mean(_ssim_loss(pred, target))
    return ssim * _f32(alpha) + l1 * _f32(1.0 - float(alpha))


def _weighted_ssim_padded(x, y, weight, c2, eps):
    """`weighted_ssim` (c1 infinite) of the three inputs reflection-padded by 1, so the
    result is back at HxW: returns (s [B,C,H,W], wbar [B,1,H,W])."""
    c2, eps = _f32(c2), _f32(eps)
    xp, yp, wp = _reflect_pad(x), _reflect_pad(y), _reflect_pad(weight)
    wbar = _box3(wp)
    inv = F32(1.0) / (wbar + eps)
    wpe = wp + eps

    def wavg(z):
        return _box3(z * wpe) * inv

    mu_x, mu_y = wavg(xp), wavg(yp)
    s_x = wavg(xp * xp) - mu_x * mu_x
    s_y = wavg(yp * yp) - mu_y * mu_y
    s_xy = wavg(xp * yp) - mu_x * mu_y
    ssim = (F32(2.0) * s_xy + c2) / ((s_x + s_y) + c2)
    s = np.clip((F32(1.0) - ssim) / F32(2.0), F32(0.0), F32(1.0))
    return s, wbar


def _depth_error_weight(warped_depth, sampled_depth, valid):
    """`depth_error_weight`: M2/(delta^2 + M2) * valid per batch element, with
    M2 = sum(d2 closer) / (sum(closer) + 1) + 1e-4 and closer = valid & (warped < sampled)."""
    delta = sampled_depth - warped_depth
    d2 = delta * delta
    closer = np.where((valid == 1.0) & (warped_depth < sampled_depth), F32(1.0), F32(0.0))
    num = np.where(closer > 0, d2, F32(0.0)).sum(axis=(2, 3), keepdims=True, dtype=F32)
    cnt = closer.sum(axis=(2, 3), keepdims=True, dtype=F32)
    m2 = num / (cnt + F32(1.0)) + F32(1e-4)
    return np.where(valid > 0, m2 / (d2 + m2), F32(0.0)).astype(F32)


def _first_min(errors):
    """First minimum over dim 1 (strict <, ties to the lower index): ([B,1,H,W] values,
    [B,1,H,W] integer index). `min_reprojection`, DIFFERENCE(min-ties-first-channel)."""
    m = errors[:, 0:1].copy()
    idx = np.zeros(m.shape, dtype=np.int64)
    for s in range(1, errors.shape[1]):
        cand = errors[:, s : s + 1]
        better = cand < m
        m = np.where(better, cand, m)
        idx = np.where(better, s, idx)
    return m, idx


def _check_mask(mask):
    if not np.all((mask == 0.0) | (mask == 1.0)):
        raise ValueError("mask must hold exactly 0.0 or 1.0")


# --------------------------------------------------------------------------------------
# The family's function ids.
# --------------------------------------------------------------------------------------


def invert_brightness(inputs, params):
    """`invert_brightness`: inv_a = 1/a, inv_b = (-b)/a (a true division), in float32;
    the pair that undoes I' = a I + b. Every a must be > 0."""
    a, b = inputs["a"], inputs["b"]
    if not np.all(a > 0):
        raise ValueError("every a must be > 0")
    return {"inv_a": F32(1.0) / a, "inv_b": (-b) / a}


def _brightness_penalty(a, b):
    """`brightness_regularizer`'s value: mean over dim 1 then dim 0 of (a-1)^2 + b^2."""
    t = (a - F32(1.0)) ** 2 + b**2
    t = t.reshape(t.shape[0], -1)
    t = t.sum(axis=1, dtype=F32) / F32(t.shape[1])
    return F32(t.sum(dtype=F32) / F32(t.shape[0]))


def brightness_regularizer(inputs, params):
    """`brightness_regularizer`: loss [] = mean over B of (a - 1)^2 + b^2 (float32)."""
    return {"loss": np.asarray(_brightness_penalty(inputs["a"], inputs["b"]), dtype=F32)}


def _dw_photometric_error(warped, target, weight, c2=9e-6, weight_epsilon=0.01, ssim_weight=0.85):
    """`dw_photometric_error` as an array function (see the id's docstring)."""
    s, wbar = _weighted_ssim_padded(warped, target, weight, c2, weight_epsilon)
    l1 = _channel_mean(np.abs(target - warped))
    dw = _channel_mean(s * wbar)
    return _f32(ssim_weight) * dw + _f32(1.0 - float(ssim_weight)) * l1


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
    p = errors + (F32(1.0) - mask) * _f32(penalty)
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
    sq = total * total
    ms = sq.mean(axis=1, dtype=F32)  # [N,H,W]
    ms = ms.mean(axis=1, dtype=F32)  # [N,W]
    ms = ms.mean(axis=1, dtype=F32)  # [N]
    denom = np.sqrt(F32(3.0) * ms + F32(1e-12)).astype(F32)
    return (residual / denom[:, None, None, None]).astype(F32)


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
