"""Family `loss`, id `row_loss` (docs/contract.md, "Function by function", `row_loss`): one
row's whole training loss given its maps, in float32 numpy.

The warp (back-projection with an analytic K^-1, transform, projection, float64 bilinear
sampling with border padding) is written here; the photometric, mask and regulariser pieces
come from `loss.py`'s private helpers.
"""

import numpy as np

from monodepth_contract.loss import (
    F32,
    _brightness_penalty,
    _consistency_masked_mean,
    _depth_error_weight,
    _dw_photometric_error,
    _f32,
    _first_min,
    _normalize_motion_field,
    _penalized_min_reprojection,
    _photometric_error,
    _projection_validity,
)

DEFAULTS = {
    "photometric": "ssim_l1",
    "ssim_weight": 0.85,
    "c2": 9e-6,
    "weight_epsilon": 0.01,
    "occlusion": "min_reprojection",
    "penalty": 10,
    "auto_mask": True,
    "brightness": "off",
    "brightness_weight": 1e-2,
    "uncertainty": "off",
    "sigma_scale": 10,
    "sigma_offset": 0.1,
    "motion": "off",
    "motion_sparsity_weight": 0.08,
    "motion_smoothness_weight": 0.4,
    "smoothness_weight": 1e-3,
    "variance": "off",
    "variance_weight": 1e-6,
    "align_corners": True,
}


# --------------------------------------------------------------------------------------
# Geometry (contract: `row_loss` step 1; `backproject_depth`, `project_3d`,
# `bilinear_sample`; DIFFERENCE(inv-k-analytic-f64)).
# --------------------------------------------------------------------------------------


def _inv_k(k):
    """Analytic pinhole inverse from K's fx, fy, cx, cy, in float64, cast once: [B,3,3]."""
    k64 = k.astype(np.float64)
    fx, fy, cx, cy = k64[:, 0, 0], k64[:, 1, 1], k64[:, 0, 2], k64[:, 1, 2]
    inv = np.zeros((k.shape[0], 3, 3), dtype=np.float64)
    inv[:, 0, 0] = 1.0 / fx
    inv[:, 0, 2] = -cx / fx
    inv[:, 1, 1] = 1.0 / fy
    inv[:, 1, 2] = -cy / fy
    inv[:, 2, 2] = 1.0
    return inv.astype(F32)


def _project(depth, inv_k3, k, transform, motion=None):
    """Back-project `depth` [B,H,W], move by `transform` [B,4,4] (+ `motion` [B,3,H,W]),
    project with K: returns grid [B,H,W,2] (x first, in [-1,1] on the image) and z [B,1,H,W]."""
    b, h, w = depth.shape
    i = np.arange(h * w)
    pix = np.stack([i % w, i // w, np.ones_like(i)]).astype(F32)  # [3,HW]
    rays = inv_k3 @ pix  # [B,3,HW]
    x = depth.reshape(b, 1, h * w) * rays
    xh = np.concatenate([x, np.ones((b, 1, h * w), dtype=F32)], axis=1)
    p = (transform @ xh)[:, 0:3, :]
    if motion is not None:
        p = p + motion.reshape(b, 3, h * w)
    y = k[:, 0:3, 0:3] @ p
    z = y[:, 2]
    den = z + F32(1e-7)
    gx = (y[:, 0] / den / F32(w - 1) - F32(0.5)) * F32(2.0)
    gy = (y[:, 1] / den / F32(h - 1) - F32(0.5)) * F32(2.0)
    grid = np.stack([gx, gy], axis=-1).reshape(b, h, w, 2).astype(F32)
    return grid, z.reshape(b, 1, h, w).astype(F32)


def _sample_border(image, grid, align_corners=True):
    """Bilinear sampling with border padding, in float64, cast to float32 (`bilinear_sample`):
    image [B,C,H,W], grid [B,H2,W2,2] -> [B,C,H2,W2]."""
    _, _, h, w = image.shape
    gx = grid[..., 0].astype(np.float64)
    gy = grid[..., 1].astype(np.float64)
    if align_corners:
        px = (gx + 1.0) * (w - 1) / 2.0
        py = (gy + 1.0) * (h - 1) / 2.0
    else:
        px = ((gx + 1.0) * w - 1.0) / 2.0
        py = ((gy + 1.0) * h - 1.0) / 2.0
    bad = ~(np.isfinite(px) & np.isfinite(py))
    px = np.where(bad, (w - 1) / 2.0, px)
    py = np.where(bad, (h - 1) / 2.0, py)
    px = np.clip(px, 0.0, w - 1)
    py = np.clip(py, 0.0, h - 1)
    x0, y0 = np.floor(px), np.floor(py)
    fx, fy = px - x0, py - y0
    x0i, y0i = x0.astype(np.int64), y0.astype(np.int64)
    x1i, y1i = np.minimum(x0i + 1, w - 1), np.minimum(y0i + 1, h - 1)
    img = image.astype(np.float64)
    bidx = np.arange(image.shape[0])[:, None, None]

    def read(yi, xi):
        return np.moveaxis(img[bidx, :, yi, xi], -1, 1)  # [B,C,H2,W2]

    fx, fy = fx[:, None], fy[:, None]
    out = (
        read(y0i, x0i) * (1 - fx) * (1 - fy)
        + read(y1i, x0i) * (1 - fx) * fy
        + read(y0i, x1i) * fx * (1 - fy)
        + read(y1i, x1i) * fx * fy
    )
    return out.astype(F32)


# --------------------------------------------------------------------------------------
# Regularisers (`mean_normalize`, `edge_aware_smoothness`, `depth_variance_loss`,
# `sqrt_sparsity`, cropped `motion_smoothness`).
# --------------------------------------------------------------------------------------


def _mean_normalize(d):
    """d / (mean over H then W + 1e-7), per batch element."""
    m = d.mean(axis=2, keepdims=True, dtype=F32).mean(axis=3, keepdims=True, dtype=F32)
    return (d / (m + F32(1e-7))).astype(F32)


def _edge_aware_smoothness(disp, image):
    """mean(|dx disp| e^(-mean_c |dx image|)) + the same in y (forward differences)."""
    dxd = np.abs(disp[..., :, :-1] - disp[..., :, 1:])
    dyd = np.abs(disp[..., :-1, :] - disp[..., 1:, :])
    gx = np.abs(image[..., :, :-1] - image[..., :, 1:]).mean(axis=1, keepdims=True, dtype=F32)
    gy = np.abs(image[..., :-1, :] - image[..., 1:, :]).mean(axis=1, keepdims=True, dtype=F32)
    return F32((dxd * np.exp(-gx)).mean(dtype=F32) + (dyd * np.exp(-gy)).mean(dtype=F32))


def _box_downsample(image, f):
    """f x f box average with stride f (DIFFERENCE(smoothness-image-box-average))."""
    if f == 1:
        return image
    b, c, h, w = image.shape
    return image.reshape(b, c, h // f, f, w // f, f).mean(axis=(3, 5), dtype=F32)


def _variance_loss(d):
    """1 / mean((d / mean(d) - 1)^2) (`depth_variance_loss`)."""
    mu = d.mean(dtype=F32)
    var = ((d / mu - F32(1.0)) ** 2).mean(dtype=F32)
    return F32(F32(1.0) / var)


def _sqrt_sparsity(m):
    """mean(2 g sqrt(|m| / (g + 1e-24) + 1)), g = mean over H, W of |m| per (n, c)."""
    a = np.abs(m)
    g = a.mean(axis=3, keepdims=True, dtype=F32).mean(axis=2, keepdims=True, dtype=F32)
    terms = np.sqrt(a / (g + F32(1e-24)) + F32(1.0)) * g * F32(2.0)
    return F32(terms.mean(dtype=F32))


def _motion_smoothness_cropped(m):
    """mean(sqrt(d1^2 + d2^2 + 1e-24)) over [:, :, 1:, 1:] with backward differences."""
    c = m[:, :, 1:, 1:]
    d1 = c - m[:, :, :-1, 1:]
    d2 = c - m[:, :, 1:, :-1]
    return F32(np.sqrt(d1 * d1 + d2 * d2 + F32(1e-24)).mean(dtype=F32))


# --------------------------------------------------------------------------------------
# The row.
# --------------------------------------------------------------------------------------


def _check_inputs(inputs, p, n_scales):
    """Every input the switches use is present and none other is (contract: "an input the
    switches do not use is an error")."""
    dc = p["occlusion"] in ("depth_consistency", "both")
    dw = p["photometric"] == "dw_ssim"
    motion = p["motion"] == "on"
    allowed = {"frames", "depth", "transform", "k"} | {f"disparity_{s}" for s in range(n_scales)}
    required = set(allowed)
    if dc or dw:
        required.add("source_depth")
    if dc or dw or motion:
        allowed.add("source_depth")
    if p["uncertainty"] == "on":
        required.add("sigma")
    if p["auto_mask"]:
        required.add("tie_noise")
    if p["brightness"] == "affine":
        required |= {"brightness_a", "brightness_b"}
    if motion:
        required.add("motion")
    allowed |= required
    missing, extra = required - set(inputs), set(inputs) - allowed
    if missing or extra:
        raise ValueError(f"row_loss inputs: missing {sorted(missing)}, unused {sorted(extra)}")


def row_loss(inputs, params):
    """`row_loss`: the training loss of one row (photometric over sources and scales with its
    occlusion mode, auto-mask after the reduction, uncertainty; edge-aware smoothness of the
    mean-normalised native disparity; brightness penalty; variance loss; motion regularisers),
    composed as the contract's `row_loss` section's steps 1-8 and its final sums."""
    p = dict(DEFAULTS)
    p.update(params)
    frames, depth, transform, k = inputs["frames"], inputs["depth"], inputs["transform"], inputs["k"]
    n_scales = depth.shape[0]
    _check_inputs(inputs, p, n_scales)
    _, b, _, h, w = frames.shape
    target = frames[1]
    sources = [frames[0], frames[2]]  # frames -1, +1
    inv_k3 = _inv_k(k)
    align = bool(p["align_corners"])
    occl = p["occlusion"]
    alpha = p["ssim_weight"]
    uses_counted = occl in ("depth_consistency", "both")

    brightness_on = p["brightness"] == "affine"
    if brightness_on:
        ba, bb = inputs["brightness_a"], inputs["brightness_b"]
        if not np.all(ba > 0):
            raise ValueError("brightness_a must be > 0")
        # source -1's pair inverted (invert_brightness), source +1's as predicted
        pairs = [(F32(1.0) / ba[0], (-bb[0]) / ba[0]), (ba[1], bb[1])]
    motion = inputs.get("motion") if p["motion"] == "on" else None

    if p["auto_mask"]:
        identity = np.concatenate(
            [_photometric_error(src, target, alpha) for src in sources], axis=1
        )

    photo_terms, smooth_terms, bright_terms = [], [], []
    for s in range(n_scales):
        errs, kept = [], []
        for j in range(2):
            grid, z = _project(
                depth[s], inv_k3, k, transform[j], None if motion is None else motion[j]
            )
            warped = _sample_border(sources[j], grid, align)
            if brightness_on:
                a_j, b_j = pairs[j]
                warped = warped * a_j.reshape(b, 1, 1, 1) + b_j.reshape(b, 1, 1, 1)
            need_sd = p["photometric"] == "dw_ssim" or uses_counted
            if need_sd:
                sd = _sample_border(inputs["source_depth"][s, j][:, None], grid, align)
                valid = _projection_validity(grid, z)
            if p["photometric"] == "dw_ssim":
                weight = _depth_error_weight(z, sd, valid.astype(F32))
                pe = _dw_photometric_error(
                    warped, target, weight, p["c2"], p["weight_epsilon"], alpha
                )
            else:
                pe = _photometric_error(warped, target, alpha)
            errs.append(pe)
            if uses_counted:
                kept.append((valid & (z < sd)).astype(F32))
        errs = np.concatenate(errs, axis=1)  # [B,2,H,W]

        counted = None
        if occl == "average":
            r = (errs.sum(axis=1, keepdims=True, dtype=F32) / F32(2.0)).astype(F32)
        elif occl == "min_reprojection":
            r, _ = _first_min(errs)
        elif occl == "depth_consistency":
            r, counted = _consistency_masked_mean(errs, np.concatenate(kept, axis=1))
        elif occl == "both":
            r, counted = _penalized_min_reprojection(
                errs, np.concatenate(kept, axis=1), p["penalty"]
            )
        else:
            raise ValueError(f"unknown occlusion {occl!r}")

        if p["auto_mask"]:
            idn, _ = _first_min(identity + inputs["tie_noise"][s])
            r = np.where(r < idn, r, idn)

        if p["uncertainty"] == "on":
            sig = inputs["sigma"][s][:, None] * _f32(p["sigma_scale"]) + _f32(p["sigma_offset"])
            r = r / sig + np.log(sig)

        if counted is None:
            photo_terms.append(F32(r.mean(dtype=F32)))
        else:
            photo_terms.append(
                F32((r * counted).sum(dtype=F32) / max(F32(counted.sum(dtype=F32)), F32(1.0)))
            )

        scale = 2**s
        disp = inputs[f"disparity_{s}"]
        img_s = _box_downsample(target, scale)
        smooth_terms.append(
            _f32(p["smoothness_weight"] / scale) * _edge_aware_smoothness(_mean_normalize(disp), img_s)
        )
        if brightness_on:
            pen = _brightness_penalty(ba[0], bb[0]) + _brightness_penalty(ba[1], bb[1])
            bright_terms.append(
                F32(pen * _f32(p["smoothness_weight"] / scale * p["brightness_weight"]))
            )

    def scale_mean(terms):
        total = F32(0.0)
        for t in terms:
            total = F32(total + t)
        return F32(total / F32(n_scales))

    out = {"photometric": scale_mean(photo_terms), "smoothness": scale_mean(smooth_terms)}
    if brightness_on:
        out["brightness"] = scale_mean(bright_terms)
    if p["variance"] == "on":
        if "source_depth" in inputs:
            sd0 = inputs["source_depth"][0]
            d = np.concatenate([sd0[0], depth[0], sd0[1]], axis=0)
        else:
            d = depth[0]
        out["variance"] = F32(_variance_loss(d) * _f32(p["variance_weight"]))
    if motion is not None:
        field = motion.reshape(2 * b, 3, h, w)
        background = transform[:, :, 0:3, 3].reshape(2 * b, 3, 1, 1)
        m = _normalize_motion_field(field, background)
        out["motion_sparsity"] = F32(_f32(p["motion_sparsity_weight"]) * _sqrt_sparsity(m))
        out["motion_smoothness"] = F32(
            _f32(p["motion_smoothness_weight"]) * _motion_smoothness_cropped(m)
        )
    total = F32(0.0)
    for name in ("photometric", "smoothness", "brightness", "variance",
                 "motion_sparsity", "motion_smoothness"):
        if name in out:
            total = F32(total + out[name])
    out["total"] = total
    return {name: np.asarray(v, dtype=F32) for name, v in out.items()}


FUNCTIONS = {"row_loss": row_loss}
