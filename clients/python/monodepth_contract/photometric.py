"""Family `photometric` of the contract (docs/contract.md, "Function by function"), in numpy.

Every function takes float32 NCHW arrays and computes in float32; constants are cast to
float32 before use, as the contract says.
"""

import numpy as np

from monodepth_contract._common import F32, channel_mean, f32, reduce_in_order, scalar_mean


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
    return {"out": _ssim(f32(inputs["x"]), f32(inputs["y"]))}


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


def _mix_ssim_l1(ssim, l1, alpha):
    """`ssim * f32(alpha) + l1 * f32(1 - alpha)`, `1 - alpha` in float64, rounded once."""
    return ssim * f32(alpha) + l1 * f32(1.0 - float(alpha))


def _photometric_error(pred, target, alpha=0.85, use_ssim=True):
    """`photometric_error` of two float32 arrays."""
    l1 = channel_mean(np.abs(target - pred))
    if not use_ssim:
        return l1
    return _mix_ssim_l1(channel_mean(_ssim(pred, target)), l1, alpha)


def photometric_error(inputs, params):
    """`out = f32(alpha) mean_c ssim_loss(pred, target) + f32(1 - alpha) mean_c |target - pred|`
    (`1 - alpha` in float64, rounded once); `out = l1` when `use_ssim` is false."""
    out = _photometric_error(
        f32(inputs["pred"]),
        f32(inputs["target"]),
        alpha=float(params.get("alpha", 0.85)),
        use_ssim=bool(params.get("use_ssim", True)),
    )
    return {"out": out}


def _brightness_affine(image, a, b):
    """`image * a + b` (product rounded, then b added)."""
    return image * a + b


def brightness_affine(inputs, params):
    """`out = image * a + b`, broadcast per batch element (product rounded, then b added)."""
    return {"out": _brightness_affine(f32(inputs["image"]), f32(inputs["a"]), f32(inputs["b"]))}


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
        f32(inputs["x"]), f32(inputs["y"]), f32(inputs["weight"]), c2, eps
    )
    return {"out": out, "avg_weight": avg_weight}


def _depth_error_weight(warped, sampled, valid, joint_hw_sum=False):
    """`depth_error_weight` of float32 arrays. The sums run over W then H, as the contract
    says; `joint_hw_sum` takes them as one reduction over (H, W) instead (`row_loss`'s)."""
    delta = sampled - warped
    d2 = delta * delta
    closer = valid * (warped < sampled).astype(F32)
    # "no-NaN" product: 0 wherever the mask is 0.
    d2_closer = np.where(closer != 0, d2 * closer, F32(0.0))

    def sum_hw(z):
        if joint_hw_sum:
            return np.sum(z, axis=(2, 3), keepdims=True, dtype=F32)
        return reduce_in_order(z, (3, 2), op=np.sum)

    m2 = sum_hw(d2_closer) / (sum_hw(closer) + F32(1.0)) + F32(1e-4)
    weight = m2 / (d2 + m2)
    return np.where(valid != 0, weight * valid, F32(0.0)).astype(F32)


def depth_error_weight(inputs, params):
    """Per batch element: `d2 = (sampled - warped)^2`, `closer = valid (warped < sampled)`,
    `M2 = sum(d2 closer)/(sum(closer) + 1) + 1e-4` (sums over W then H),
    `weight = M2/(d2 + M2) * valid`."""
    weight = _depth_error_weight(
        f32(inputs["warped_depth"]), f32(inputs["sampled_depth"]), f32(inputs["valid"])
    )
    return {"weight": weight}


def _mean_normalize(disp):
    """`disp / (m + 1e-7)`, m the mean over H, then over W, per batch element."""
    return disp / (reduce_in_order(disp, (2, 3)) + F32(1e-7))


def mean_normalize(inputs, params):
    """`out = disp / (m + 1e-7)`, m the mean over H, then over W, per batch element."""
    return {"out": _mean_normalize(f32(inputs["disp"]))}


def _edge_aware_smoothness(disp, image, mean=scalar_mean):
    """`mean(|d_x disp| exp(-mean_c |d_x image|)) + mean(|d_y disp| exp(-mean_c |d_y image|))`,
    each `mean` (default: one dimension at a time, last first) over its own count."""
    dxd = np.abs(disp[:, :, :, :-1] - disp[:, :, :, 1:])
    dyd = np.abs(disp[:, :, :-1, :] - disp[:, :, 1:, :])
    gx = channel_mean(np.abs(image[:, :, :, :-1] - image[:, :, :, 1:]))
    gy = channel_mean(np.abs(image[:, :, :-1, :] - image[:, :, 1:, :]))
    return mean(dxd * np.exp(-gx)) + mean(dyd * np.exp(-gy))


def edge_aware_smoothness(inputs, params):
    """`loss = mean(|d_x disp| exp(-mean_c |d_x image|)) + mean(|d_y disp| exp(-mean_c
    |d_y image|))`, forward differences on the valid region, each mean over its own count."""
    loss = _edge_aware_smoothness(f32(inputs["disp"]), f32(inputs["image"]))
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
