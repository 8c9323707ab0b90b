"""Family `depth_repr` (docs/contract.md, "Function by function"): numpy, float32."""

import numpy as np

from monodepth_contract._common import F32, scalar_mean


def scaled_disparity_to_depth(inputs, params):
    """disp = sigmoid * a + b, depth = 1 / disp, with a = f32(1/min_depth - 1/max_depth) and
    b = f32(1/max_depth), the constants computed in float64 and rounded once (monodepth2
    `disp_to_depth`). Multiply first, then add; no eps, no clamp."""
    sigmoid = inputs["sigmoid"].astype(F32)
    min_depth = float(params.get("min_depth", 0.1))
    max_depth = float(params.get("max_depth", 100.0))
    if not 0.0 < min_depth < max_depth:
        raise ValueError("need 0 < min_depth < max_depth")
    min_disp = 1.0 / max_depth
    max_disp = 1.0 / min_depth
    a = F32(max_disp - min_disp)
    b = F32(min_disp)
    disp = (sigmoid * a).astype(F32) + b
    depth = F32(1.0) / disp
    return {"disp": disp, "depth": depth}


def disparity_to_depth(inputs, params):
    """depth = f32(1 / disp), element-wise; disp must be > 0 (paper eq. 1)."""
    disp = inputs["disp"].astype(F32)
    if not np.all(disp > 0):
        raise ValueError("disp must be > 0")
    return {"depth": F32(1.0) / disp}


def softplus_depth(inputs, params):
    """depth = x where x > 20 (strict), else log1p(exp(min(x, 20))), in float32 (PyTorch
    `Softplus(beta=1, threshold=20)`)."""
    x = inputs["x"].astype(F32)
    threshold = F32(20.0)
    soft = np.log1p(np.exp(np.minimum(x, threshold)))
    return {"depth": np.where(x > threshold, x, soft).astype(F32)}


def _inverse_variance(depth, mean=scalar_mean, zero_variance_error=True):
    """`1 / mean((depth / mu - 1)^2)`, `mu = mean(depth)`, each `mean` (default: one dimension
    at a time, last first) over all elements; a zero variance raises unless told not to."""
    mu = mean(depth)
    var = mean(((depth / mu) - F32(1.0)) ** 2)
    if zero_variance_error and not var > 0:
        raise ValueError("constant depth: the variance is 0 and the loss infinite")
    return F32(F32(1.0) / var)


def depth_variance_loss(inputs, params):
    """loss = 1 / mean((depth / mu - 1)^2), mu = mean(depth) over all elements; no eps, no
    Bessel correction (DML `loss_aggregator._calculate`). A zero variance is an error."""
    return {"loss": np.asarray(_inverse_variance(inputs["depth"].astype(F32)), dtype=F32)}


FUNCTIONS = {
    "scaled_disparity_to_depth": scaled_disparity_to_depth,
    "disparity_to_depth": disparity_to_depth,
    "softplus_depth": softplus_depth,
    "depth_variance_loss": depth_variance_loss,
}
