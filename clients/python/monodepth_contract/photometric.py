"""Family `photometric` of the contract (docs/contract.md, "Function by function"), in numpy.

Every function takes float32 NCHW arrays and computes in float32; constants are cast to
float32 before use, as the contract says.
"""

import numpy as np

F32 = np.float32


def _f32(x):
    return np.asarray(x, dtype=F32)


def _mean_last_first(z, axes):
    """Mean over `axes`, one dimension at a time, the last axis first (float32)."""
    for axis in sorted(axes, reverse=True):
        z = np.mean(z, axis=axis, keepdims=True, dtype=F32)
    return z


def _scalar_mean(z):
    """Mean over every element, one dimension at a time, last first; shape []."""
    return _mean_last_first(z, range(z.ndim)).reshape(())


def _reflect_pad1(z):
    """Reflection pad by 1 on H and W (index -1 reads 1, index H reads H-2)."""
    return np.pad(z, ((0, 0), (0, 0), (1, 1), (1, 1)), mode="reflect")


def _box3(z):
    """3x3 box mean, stride 1, VALID: the nine shifted slices summed in row-major window
    order (dy outer, dx inner), then divided by 9."""
    h = z.shape[2] - 2
    w = z.shape[3] - 2
    total = None
    for dy in range(3):
        for dx in range(3):
            piece = z[:, :, dy:dy + h, dx:dx + w]
            total = piece.copy() if total is None else total + piece
    return total / F32(9.0)


def ssim_loss(inputs, params):
    """`out = clip((1 - n/d)/2, 0, 1)` per plane, with reflection pad 1, 3x3 box means,
    `n = (2 mu_xy + C1)(2 s_xy + C2)`, `d = ((mu_x2 + mu_y2) + C1)((s_x + s_y) + C2)`,
    C1 = 1e-4, C2 = 9e-4."""
    return {"out": _ssim(_f32(inputs["x"]), _f32(inputs["y"]))}


def _ssim(x, y):
    c1 = F32(1e-4)
    c2 = F32(9e-4)
    xp = _reflect_pad1(x)
    yp = _reflect_pad1(y)
    mu_x = _box3(xp)
    mu_y = _box3(yp)
    mu_x2 = mu_x * mu_x
    mu_y2 = mu_y * mu_y
    mu_xy = mu_x * mu_y
    s_x = _box3(xp * xp) - mu_x2
    s_y = _box3(yp * yp) - mu_y2
    s_xy = _box3(xp * yp) - mu_xy
    n = (F32(2.0) * mu_xy + c1) * (F32(2.0) * s_xy + c2)
    d = ((mu_x2 + mu_y2) + c1) * ((s_x + s_y) + c2)
    return np.clip((F32(1.0) - n / d) / F32(2.0), F32(0.0), F32(1.0))


def photometric_error(inputs, params):
    """`out = f32(alpha) mean_c ssim_loss(pred, target) + f32(1 - alpha) mean_c |target - pred|`
    (`1 - alpha` in float64, rounded once); `out = l1` when `use_ssim` is false."""
    pred = _f32(inputs["pred"])
    target = _f32(inputs["target"])
    alpha = float(params.get("alpha", 0.85))
    use_ssim = bool(params.get("use_ssim", True))
    l1 = np.mean(np.abs(target - pred), axis=1, keepdims=True, dtype=F32)
    if not use_ssim:
        return {"out": l1}
    ssim = np.mean(_ssim(pred, target), axis=1, keepdims=True, dtype=F32)
    return {"out": ssim * F32(alpha) + l1 * F32(1.0 - alpha)}


def brightness_affine(inputs, params):
    """`out = image * a + b`, broadcast per batch element (product rounded, then b added)."""
    image = _f32(inputs["image"])
    return {"out": image * _f32(inputs["a"]) + _f32(inputs["b"])}


def _weighted_ssim(x, y, weight, c2, eps):
    """(out, avg_weight) of `weighted_ssim` on VALID 3x3 windows."""
    avg_weight = _box3(weight)
    wpe = weight + eps
    inv = F32(1.0) / (avg_weight + eps)

    def wavg(z):
        return _box3(z * wpe) * inv

    mu_x = wavg(x)
    mu_y = wavg(y)
    s_x = wavg(x * x) - mu_x * mu_x
    s_y = wavg(y * y) - mu_y * mu_y
    s_xy = wavg(x * y) - mu_x * mu_y
    ssim = (F32(2.0) * s_xy + c2) / ((s_x + s_y) + c2)
    out = np.clip((F32(1.0) - ssim) / F32(2.0), F32(0.0), F32(1.0))
    return out, avg_weight


def weighted_ssim(inputs, params):
    """`avg_weight = avg(w)`, `wavg(z) = avg(z (w + eps)) * 1/(avg_weight + eps)`,
    `ssim = (2 s_xy + c2)/((s_x + s_y) + c2)` (c1 infinite), `out = clip((1-ssim)/2, 0, 1)`;
    VALID 3x3 box means; c2 (9e-6) and weight_epsilon (0.01) cast to float32."""
    c2 = F32(params.get("c2", 9e-6))
    eps = F32(params.get("weight_epsilon", 0.01))
    out, avg_weight = _weighted_ssim(
        _f32(inputs["x"]), _f32(inputs["y"]), _f32(inputs["weight"]), c2, eps
    )
    return {"out": out, "avg_weight": avg_weight}


def depth_error_weight(inputs, params):
    """Per batch element: `d2 = (sampled - warped)^2`, `closer = valid (warped < sampled)`,
    `M2 = sum(d2 closer)/(sum(closer) + 1) + 1e-4` (sums over W then H),
    `weight = M2/(d2 + M2) * valid`."""
    warped = _f32(inputs["warped_depth"])
    sampled = _f32(inputs["sampled_depth"])
    valid = _f32(inputs["valid"])
    delta = sampled - warped
    d2 = delta * delta
    closer = valid * (warped < sampled).astype(F32)
    # "no-NaN" product: 0 wherever the mask is 0.
    d2_closer = np.where(closer != 0, d2 * closer, F32(0.0))

    def sum_hw(z):
        return np.sum(np.sum(z, axis=3, keepdims=True, dtype=F32), axis=2, keepdims=True,
                      dtype=F32)

    m2 = sum_hw(d2_closer) / (sum_hw(closer) + F32(1.0)) + F32(1e-4)
    weight = m2 / (d2 + m2)
    weight = np.where(valid != 0, weight * valid, F32(0.0)).astype(F32)
    return {"weight": weight}


def mean_normalize(inputs, params):
    """`out = disp / (m + 1e-7)`, m the mean over H, then over W, per batch element."""
    disp = _f32(inputs["disp"])
    m = np.mean(np.mean(disp, axis=2, keepdims=True, dtype=F32), axis=3, keepdims=True,
                dtype=F32)
    return {"out": disp / (m + F32(1e-7))}


def edge_aware_smoothness(inputs, params):
    """`loss = mean(|d_x disp| exp(-mean_c |d_x image|)) + mean(|d_y disp| exp(-mean_c
    |d_y image|))`, forward differences on the valid region, each mean over its own count."""
    disp = _f32(inputs["disp"])
    image = _f32(inputs["image"])
    dxd = np.abs(disp[:, :, :, :-1] - disp[:, :, :, 1:])
    dyd = np.abs(disp[:, :, :-1, :] - disp[:, :, 1:, :])
    gx = np.mean(np.abs(image[:, :, :, :-1] - image[:, :, :, 1:]), axis=1, keepdims=True,
                 dtype=F32)
    gy = np.mean(np.abs(image[:, :, :-1, :] - image[:, :, 1:, :]), axis=1, keepdims=True,
                 dtype=F32)
    loss = _scalar_mean(dxd * np.exp(-gx)) + _scalar_mean(dyd * np.exp(-gy))
    return {"loss": loss.astype(F32)}


FUNCTIONS = {
    "ssim_loss": ssim_loss,
    "photometric_error": photometric_error,
    "brightness_affine": brightness_affine,
    "weighted_ssim": weighted_ssim,
    "depth_error_weight": depth_error_weight,
    "mean_normalize": mean_normalize,
    "edge_aware_smoothness": edge_aware_smoothness,
}
