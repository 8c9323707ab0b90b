"""Family `loss`, id `row_loss` (docs/contract.md, "Function by function", `row_loss`): one
row's whole training loss given its maps, in float32 numpy.

Every piece is the other modules' implementation: the warp from `geometry.py` (with an
analytic K^-1 and K[:3,:3] applied to the moved points), the photometric, mask and regulariser
pieces from `photometric.py`, `masks.py`, `depth_repr.py` and `loss.py`. Where the contract's
section for a piece fixes one order of a reduction and `row_loss` takes another (its plain
means, the depth-error weight's joint sum, the sampler's weight products), a parameter of the
shared piece keeps `row_loss`'s.
"""

import numpy as np

from monodepth_contract._common import F32, channel_mean, f32, flat_mean
from monodepth_contract.depth_repr import _inverse_variance
from monodepth_contract.geometry import _backproject, _grid_sample, _to_grid, _transform_points
from monodepth_contract.loss import (
    _brightness_penalty,
    _consistency_masked_mean,
    _dw_photometric_error,
    _invert_brightness,
    _normalize_motion_field,
    _penalized_min_reprojection,
    _projection_validity,
)
from monodepth_contract.masks import (
    _auto_mask,
    _depth_consistency,
    _first_min,
    _motion_smoothness,
    _sqrt_sparsity,
    _uncertainty,
)
from monodepth_contract.photometric import (
    _brightness_affine,
    _depth_error_weight,
    _edge_aware_smoothness,
    _mean_normalize,
    _photometric_error,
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
# Warp and scale helpers (contract: `row_loss` step 1; DIFFERENCE(inv-k-analytic-f64)).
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
    project with K[:3,:3]: returns grid [B,H,W,2] (x first, in [-1,1] on the image) and z
    [B,1,H,W]."""
    b, h, w = depth.shape
    if motion is not None:
        motion = motion.reshape(b, 3, h * w)
    points = _transform_points(transform, _backproject(depth[:, None], inv_k3), motion)
    return _to_grid(k[:, 0:3, 0:3] @ points, h, w)


def _sample_border(image, grid, align_corners=True):
    """`bilinear_sample` with border padding, in float64, cast to float32."""
    return _grid_sample(image, grid, align_corners, padding="border", pair_weights=False)


def _box_downsample(image, f):
    """f x f box average with stride f (DIFFERENCE(smoothness-image-box-average))."""
    if f == 1:
        return image
    b, c, h, w = image.shape
    return image.reshape(b, c, h // f, f, w // f, f).mean(axis=(3, 5), dtype=F32)


def _sum_in_order(terms):
    """Float32 sum of `terms`, left to right."""
    total = F32(0.0)
    for t in terms:
        total = F32(total + t)
    return total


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
        pairs = [_invert_brightness(ba[0], bb[0]), (ba[1], bb[1])]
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
                warped = _brightness_affine(
                    warped, a_j.reshape(b, 1, 1, 1), b_j.reshape(b, 1, 1, 1)
                )
            need_sd = p["photometric"] == "dw_ssim" or uses_counted
            if need_sd:
                sd = _sample_border(inputs["source_depth"][s, j][:, None], grid, align)
                valid = _projection_validity(grid, z)
            if p["photometric"] == "dw_ssim":
                weight = _depth_error_weight(z, sd, valid.astype(F32), joint_hw_sum=True)
                pe = _dw_photometric_error(
                    warped, target, weight, p["c2"], p["weight_epsilon"], alpha
                )
            else:
                pe = _photometric_error(warped, target, alpha)
            errs.append(pe)
            if uses_counted:
                kept.append(_depth_consistency(z, sd, valid).astype(F32))
        errs = np.concatenate(errs, axis=1)  # [B,2,H,W]

        counted = None
        if occl == "average":
            r = channel_mean(errs)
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
            r, _ = _auto_mask(r, identity, inputs["tie_noise"][s])

        if p["uncertainty"] == "on":
            sig = inputs["sigma"][s][:, None] * f32(p["sigma_scale"]) + f32(p["sigma_offset"])
            r = _uncertainty(r, sig)

        if counted is None:
            photo_terms.append(flat_mean(r))
        else:
            photo_terms.append(
                F32((r * counted).sum(dtype=F32) / max(F32(counted.sum(dtype=F32)), F32(1.0)))
            )

        scale = 2**s
        disp = inputs[f"disparity_{s}"]
        img_s = _box_downsample(target, scale)
        smooth_terms.append(
            f32(p["smoothness_weight"] / scale)
            * _edge_aware_smoothness(_mean_normalize(disp), img_s, mean=flat_mean)
        )
        if brightness_on:
            pen = _brightness_penalty(ba[0], bb[0]) + _brightness_penalty(ba[1], bb[1])
            bright_terms.append(
                F32(pen * f32(p["smoothness_weight"] / scale * p["brightness_weight"]))
            )

    def scale_mean(terms):
        return F32(_sum_in_order(terms) / F32(n_scales))

    out = {"photometric": scale_mean(photo_terms), "smoothness": scale_mean(smooth_terms)}
    if brightness_on:
        out["brightness"] = scale_mean(bright_terms)
    if p["variance"] == "on":
        if "source_depth" in inputs:
            sd0 = inputs["source_depth"][0]
            d = np.concatenate([sd0[0], depth[0], sd0[1]], axis=0)
        else:
            d = depth[0]
        variance = _inverse_variance(d, mean=flat_mean, zero_variance_error=False)
        out["variance"] = F32(variance * f32(p["variance_weight"]))
    if motion is not None:
        field = motion.reshape(2 * b, 3, h, w)
        background = transform[:, :, 0:3, 3].reshape(2 * b, 3, 1, 1)
        m = _normalize_motion_field(field, background)
        out["motion_sparsity"] = F32(
            f32(p["motion_sparsity_weight"]) * _sqrt_sparsity(m, mean=flat_mean)
        )
        out["motion_smoothness"] = F32(
            f32(p["motion_smoothness_weight"]) * _motion_smoothness(m, False, mean=flat_mean)
        )
    order = ("photometric", "smoothness", "brightness", "variance", "motion_sparsity",
             "motion_smoothness")
    out["total"] = _sum_in_order(out[name] for name in order if name in out)
    return {name: np.asarray(v, dtype=F32) for name, v in out.items()}


FUNCTIONS = {"row_loss": row_loss}
