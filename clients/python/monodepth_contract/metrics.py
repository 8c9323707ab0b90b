"""Family `metrics` (docs/contract.md, "Function by function"): numpy, float32."""

import numpy as np

from monodepth_contract._common import F32

# Garg crop fractions of monodepth2's eigen evaluation (rows, then columns).
GARG_ROWS = (0.40810811, 0.99189189)
GARG_COLS = (0.03594771, 0.96405229)


def _depth_range(params):
    min_depth = F32(params.get("min_depth", 1e-3))
    max_depth = F32(params.get("max_depth", 80.0))
    if not F32(0.0) <= min_depth < max_depth:
        raise ValueError("need 0 <= min_depth < max_depth")
    return min_depth, max_depth


def eval_mask(inputs, params):
    """mask[r,c] = (gt > min_depth) and (gt < max_depth) and r in rows and c in cols, strict
    float32 comparisons; crop "garg" keeps rows [int(0.40810811 H), int(0.99189189 H)) and
    cols [int(0.03594771 W), int(0.96405229 W)) (float64 products truncated), "none" keeps
    all (monodepth2 `evaluate_depth.py`)."""
    gt = inputs["gt_depth"].astype(F32)
    min_depth, max_depth = _depth_range(params)
    crop = params.get("crop", "garg")
    h, w = gt.shape
    mask = (gt > min_depth) & (gt < max_depth)
    if crop == "garg":
        r0, r1 = int(GARG_ROWS[0] * h), int(GARG_ROWS[1] * h)
        c0, c1 = int(GARG_COLS[0] * w), int(GARG_COLS[1] * w)
        region = np.zeros((h, w), dtype=bool)
        region[r0:r1, c0:c1] = True
        mask &= region
    elif crop != "none":
        raise ValueError(f"unknown crop {crop!r}")
    return {"mask": mask.astype(F32)}


def _median(v):
    """s[n//2] for odd n; f32(f32(s[n/2-1] + s[n/2]) / 2) for even n."""
    s = np.sort(v.astype(F32))
    n = s.shape[0]
    if n % 2 == 1:
        return s[n // 2]
    return F32(F32(s[n // 2 - 1] + s[n // 2]) / F32(2.0))


def _check_positive(*arrays):
    for a in arrays:
        if a.size < 1 or not np.all(a > 0):
            raise ValueError("need N >= 1 and every value > 0")


def median_scaling(inputs, params):
    """ratio = f32(median(gt) / median(pred)); scaled = clip(f32(pred * ratio), min_depth,
    max_depth), multiply first, then clamp (monodepth2 median scaling)."""
    gt = inputs["gt"].astype(F32)
    pred = inputs["pred"].astype(F32)
    _check_positive(gt, pred)
    min_depth, max_depth = _depth_range(params)
    ratio = F32(_median(gt) / _median(pred))
    scaled = np.clip((pred * ratio).astype(F32), min_depth, max_depth).astype(F32)
    return {"ratio": np.asarray(ratio, dtype=F32), "scaled": scaled}


def depth_errors(inputs, params):
    """abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3: float32 per-element terms (d = g - p,
    |d|/g, d*d/g, d*d, (ln g - ln p)^2, max(g/p, p/g) < 1.25 / 1.5625 / 1.953125 strictly),
    each summed in float64 and divided by N, rounded to float32; rmse and rmse_log are float32
    square roots of their means (monodepth2 `compute_errors`)."""
    g = inputs["gt"].astype(F32)
    p = inputs["pred"].astype(F32)
    _check_positive(g, p)
    d = g - p
    sq = d * d
    log_diff = np.log(g) - np.log(p)
    thr = np.maximum(g / p, p / g)
    terms = [
        np.abs(d) / g,
        sq / g,
        sq,
        log_diff * log_diff,
        (thr < F32(1.25)).astype(F32),
        (thr < F32(1.5625)).astype(F32),
        (thr < F32(1.953125)).astype(F32),
    ]
    n = g.shape[0]
    m = [F32(t.astype(np.float64).sum() / n) for t in terms]
    errors = np.array(
        [m[0], m[1], np.sqrt(m[2]), np.sqrt(m[3]), m[4], m[5], m[6]], dtype=F32
    )
    return {"errors": errors}


FUNCTIONS = {
    "eval_mask": eval_mask,
    "median_scaling": median_scaling,
    "depth_errors": depth_errors,
}
