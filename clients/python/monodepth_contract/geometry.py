"""Family `geometry` (docs/contract.md, "Function by function"): numpy, float32 (bilinear
sampling in float64, cast to float32)."""

import numpy as np

from monodepth_contract._common import F32


def _rot(axisangle):
    """[B,1,3] axis-angle -> [B,4,4] rotation, float32, in the contract's operation order."""
    v = axisangle.astype(F32)
    theta = np.sqrt(np.maximum((v * v).sum(axis=2, keepdims=True, dtype=F32), F32(1e-30)))
    k = v / (theta + F32(1e-7))
    c = np.cos(theta)[:, 0, 0]
    s = np.sin(theta)[:, 0, 0]
    cc = F32(1.0) - c
    kx, ky, kz = k[:, 0, 0], k[:, 0, 1], k[:, 0, 2]
    xs, ys, zs = kx * s, ky * s, kz * s
    xc, yc, zc = kx * cc, ky * cc, kz * cc
    xyc, yzc, zxc = kx * yc, ky * zc, kz * xc
    rot = np.zeros((v.shape[0], 4, 4), dtype=F32)
    rot[:, 0, 0] = kx * xc + c
    rot[:, 0, 1] = xyc - zs
    rot[:, 0, 2] = zxc + ys
    rot[:, 1, 0] = xyc + zs
    rot[:, 1, 1] = ky * yc + c
    rot[:, 1, 2] = yzc - xs
    rot[:, 2, 0] = zxc - ys
    rot[:, 2, 1] = yzc + xs
    rot[:, 2, 2] = kz * zc + c
    rot[:, 3, 3] = 1.0
    return rot


def rot_from_axisangle(inputs, params):
    """Rodrigues (monodepth2 `rot_from_axisangle`): theta = sqrt(max(|v|^2, 1e-30)),
    k = v / (theta + 1e-7), c = cos, s = sin, C = 1 - c; R = c I + s [k]x + C k k^T with the
    products formed as xyC = kx (ky C) etc., bottom row [0,0,0,1]."""
    return {"rot": _rot(inputs["axisangle"])}


def _translation_matrix(t):
    """[B,1,3] -> the 4x4 identity with t in column 3, rows 0-2."""
    m = np.tile(np.eye(4, dtype=F32), (t.shape[0], 1, 1))
    m[:, 0:3, 3] = t[:, 0, :]
    return m


def transformation_from_parameters(inputs, params):
    """T = Tt(t) @ R, or with invert T = R^T @ Tt(-t) (R^T of the full 4x4), float32 matmuls
    (monodepth2 `transformation_from_parameters`)."""
    rot = _rot(inputs["axisangle"])
    t = inputs["translation"].astype(F32)
    if params.get("invert", False):
        transform = np.matmul(np.transpose(rot, (0, 2, 1)), _translation_matrix(-t))
    else:
        transform = np.matmul(_translation_matrix(t), rot)
    return {"transform": transform.astype(F32)}


def _backproject(depth, inv_k):
    b, _, h, w = depth.shape
    v, u = np.meshgrid(np.arange(h, dtype=F32), np.arange(w, dtype=F32), indexing="ij")
    pix = np.stack([u.reshape(-1), v.reshape(-1), np.ones(h * w, dtype=F32)], axis=0)
    rays = np.matmul(inv_k[:, :3, :3].astype(F32), pix)
    points = depth.astype(F32).reshape(b, 1, h * w) * rays
    return np.concatenate([points, np.ones((b, 1, h * w), dtype=F32)], axis=1)


def backproject_depth(inputs, params):
    """cam_points = [depth * (inv_k[:3,:3] @ [u; v; 1]); 1], pixel i = v W + u (monodepth2
    `BackprojectDepth`)."""
    return {"cam_points": _backproject(inputs["depth"], inputs["inv_k"])}


def _transform_points(transform, cam_points, motion=None):
    """`(transform @ cam_points)[:, 0:3]` (+ motion [B,3,N]), a full 4x4 by 4xN matmul."""
    points = np.matmul(transform.astype(F32), cam_points.astype(F32))[:, 0:3]
    if motion is not None:
        points = points + motion.astype(F32)
    return points.astype(F32)


def transform_points(inputs, params):
    """points = (transform @ cam_points)[:, 0:3] (+ motion), a full 4x4 by 4xN matmul."""
    return {"points": _transform_points(inputs["transform"], inputs["cam_points"],
                                        inputs.get("motion"))}


def _to_grid(y, height, width):
    """Camera-frame `Y` [B,3,H*W] (before the division by depth) -> (pix [B,H,W,2], z
    [B,1,H,W]): `gx = (Y0/(Y2+1e-7)/(W-1) - 0.5)*2`, gy with Y1 and H-1, `z = Y2`."""
    b = y.shape[0]
    den = y[:, 2] + F32(1e-7)
    x = y[:, 0] / den / F32(width - 1)
    yy = y[:, 1] / den / F32(height - 1)
    gx = (x - F32(0.5)) * F32(2.0)
    gy = (yy - F32(0.5)) * F32(2.0)
    pix = np.stack([gx, gy], axis=-1).reshape(b, height, width, 2)
    z = y[:, 2].reshape(b, 1, height, width)
    return pix.astype(F32), z.astype(F32)


def _project(cam_points, k, transform, height, width):
    if cam_points.shape[2] != height * width:
        raise ValueError("the point count must equal height * width")
    m = np.matmul(k.astype(F32), transform.astype(F32))[:, 0:3, :]
    return _to_grid(np.matmul(m, cam_points.astype(F32)), height, width)


def project_3d(inputs, params):
    """Y = (k @ transform)[:, :3] @ cam_points; gx = (Y0/(Y2+1e-7)/(W-1) - 0.5)*2, gy with Y1
    and H-1; z = Y2 (monodepth2 `Project3D`). No mask, no clip."""
    height, width = int(params["height"]), int(params["width"])
    pix, z = _project(inputs["cam_points"], inputs["k"], inputs["transform"], height, width)
    return {"pix_coords": pix, "z": z}


def _grid_sample(image, grid, align_corners=True, padding="border", pair_weights=True):
    """Bilinear sampling in float64 of a float32 image at a normalised grid (x first). Each
    corner reads `I * (wx * wy)`, or `(I * wx) * wy` without `pair_weights` (`row_loss`'s
    float64 order)."""
    img = image.astype(np.float64)
    b, _, h, w = img.shape
    gx = grid[..., 0].astype(np.float64)
    gy = grid[..., 1].astype(np.float64)
    if align_corners:
        px = (gx + 1.0) * (w - 1) / 2.0
        py = (gy + 1.0) * (h - 1) / 2.0
    else:
        px = (gx + 1.0) * w / 2.0 - 0.5
        py = (gy + 1.0) * h / 2.0 - 0.5
    if padding == "border":
        finite = np.isfinite(px) & np.isfinite(py)
        px = np.where(finite, np.clip(px, 0.0, w - 1), (w - 1) / 2.0)
        py = np.where(finite, np.clip(py, 0.0, h - 1), (h - 1) / 2.0)
    elif padding != "zeros":
        raise ValueError(f"unknown padding {padding!r}")
    x0 = np.floor(px)
    y0 = np.floor(py)
    fx = px - x0
    fy = py - y0
    # Non-finite coordinates (zeros padding only) read index -1, i.e. 0; their weights stay NaN.
    x0 = np.where(np.isfinite(x0), x0, -1.0).astype(np.int64)
    y0 = np.where(np.isfinite(y0), y0, -1.0).astype(np.int64)
    x1 = x0 + 1
    y1 = y0 + 1

    batch = np.arange(b).reshape(b, 1, 1)

    def read(yi, xi):
        inside = (xi >= 0) & (xi < w) & (yi >= 0) & (yi < h)
        values = img[batch, :, np.clip(yi, 0, h - 1), np.clip(xi, 0, w - 1)]  # [B,H2,W2,C]
        if padding == "zeros":
            values = np.where(inside[..., None], values, 0.0)
        return np.moveaxis(values, -1, 1)  # [B,C,H2,W2]

    wx0, wy0 = (1.0 - fx)[:, None], (1.0 - fy)[:, None]
    wx1, wy1 = fx[:, None], fy[:, None]
    out = None
    for yi, xi, wx, wy in ((y0, x0, wx0, wy0), (y1, x0, wx0, wy1), (y0, x1, wx1, wy0),
                           (y1, x1, wx1, wy1)):
        term = read(yi, xi) * (wx * wy) if pair_weights else read(yi, xi) * wx * wy
        out = term if out is None else out + term
    return out.astype(F32)


def bilinear_sample(inputs, params):
    """grid_sample(bilinear) in float64: aligned px = (gx+1)(W-1)/2, else (gx+1)W/2 - 0.5;
    border clips the coordinates to [0, W-1] (non-finite -> centre) and clamps corner
    indices, zeros reads 0 outside; value = sum of the four corners, floor weights."""
    out = _grid_sample(
        inputs["image"],
        inputs["grid"],
        align_corners=bool(params.get("align_corners", True)),
        padding=params.get("padding", "border"),
    )
    return {"out": out}


def inverse_warp(inputs, params):
    """warped = bilinear_sample(source, project_3d(backproject_depth(depth, inv_k), k,
    transform, H, W).grid, align_corners, border) (monodepth2 `generate_images_pred`)."""
    source = inputs["source"]
    _, _, h, w = source.shape
    cam = _backproject(inputs["depth"], inputs["inv_k"])
    grid, _ = _project(cam, inputs["k"], inputs["transform"], h, w)
    warped = _grid_sample(
        source, grid, align_corners=bool(params.get("align_corners", True)), padding="border"
    )
    return {"warped": warped}


FUNCTIONS = {
    "rot_from_axisangle": rot_from_axisangle,
    "transformation_from_parameters": transformation_from_parameters,
    "backproject_depth": backproject_depth,
    "transform_points": transform_points,
    "project_3d": project_3d,
    "bilinear_sample": bilinear_sample,
    "inverse_warp": inverse_warp,
}
