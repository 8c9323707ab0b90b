//! Camera geometry and warping (monodepth2's layers; reference-semantics.md section 6):
//! axis-angle rotations, rigid transforms, backprojection, projection, bilinear sampling and
//! the inverse warp that synthesises the target view from a source frame.
//!
//! Conventions: pixel `(u, v)` has its centre at integer coordinates (u the column, v the
//! row); camera coordinates are x right, y down, z forward; a transform `T` maps frame-0
//! (target) camera coordinates to frame-f (source) camera coordinates. Every constant tensor
//! is created in the dtype of the inputs, so the functions also run in f64 (the gradient
//! tests rely on it).

use burn::tensor::ops::{GridSampleOptions, GridSamplePaddingMode, InterpolateMode};
use burn::tensor::{Bool, DType, Device, Tensor, TensorData};

/// Added to the rotation angle before dividing the axis by it (monodepth2).
pub const AXIS_EPS: f32 = 1e-7;
/// Added to z before the perspective division, unconditionally (monodepth2 `Project3D`).
pub const PROJECT_EPS: f32 = 1e-7;
/// The squared angle is floored here before the square root, so the gradient at a zero
/// rotation is 0 instead of NaN (see the Difference of [`rot_from_axisangle`]).
pub const ANGLE_SQ_FLOOR: f32 = 1e-30;
/// monodepth2's normalised KITTI intrinsics `[fx/W, fy/H, cx/W, cy/H]` (reference 6.1).
pub const KITTI_NORMALISED_K: [f64; 4] = [0.58, 1.92, 0.5, 0.5];

/// How normalised grid coordinates in `[-1, 1]` map to pixels when sampling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CornerAlignment {
    /// -1 and +1 are the centres of the first and last pixel: `x = (g + 1) / 2 * (W - 1)`
    /// (PyTorch `align_corners=True`, the default before 1.3; exact for monodepth2's
    /// normalisation). The harness's default (DIFFERENCE(align-corners-default-true)).
    Aligned,
    /// -1 and +1 are the outer edges of the image: `x = ((g + 1) * W - 1) / 2` (PyTorch
    /// `align_corners=False`, the default from 1.3 on, which the paper's PyTorch 1.4 used).
    HalfPixel,
}

/// What a sample outside the image reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Padding {
    /// The coordinate is clipped to the image first (monodepth2's warp).
    Border,
    /// Corners outside the image contribute 0.
    Zeros,
}

/// Intrinsics `K` and `K^-1` (4x4, row-major, f32) of monodepth2's KITTI camera at
/// `width` x `height`: `fx = 0.58 W`, `fy = 1.92 H`, `cx = 0.5 W`, `cy = 0.5 H`.
///
/// The inverse is the analytic one in f64, cast once (the reference uses float32 `pinv`;
/// the two differ by about 1e-7 relative): DIFFERENCE(inv-k-analytic-f64).
pub fn kitti_intrinsics(width: usize, height: usize) -> ([f32; 16], [f32; 16]) {
    let [fx, fy, cx, cy] = KITTI_NORMALISED_K;
    // The reference scales in float32: round each entry to f32 first.
    let round = |v: f64| v as f32 as f64;
    let (fx, fy, cx, cy) = (
        round(fx * width as f64),
        round(fy * height as f64),
        round(cx * width as f64),
        round(cy * height as f64),
    );
    let k = [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let inv = [
        1.0 / fx,
        0.0,
        -cx / fx,
        0.0,
        0.0,
        1.0 / fy,
        -cy / fy,
        0.0,
        0.0,
        0.0,
        1.0,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
    ];
    (k.map(|v| v as f32), inv.map(|v| v as f32))
}

fn constant<const D: usize>(
    data: Vec<f32>,
    shape: [usize; D],
    device: &Device,
    dtype: DType,
) -> Tensor<D> {
    Tensor::<D>::from_data(TensorData::new(data, shape), device).cast(dtype)
}

/// Rotation matrices from axis-angle vectors (Rodrigues), embedded in 4x4.
///
/// # Formula
/// ```text
/// theta = |v|,  k = v / (theta + 1e-7),  c = cos theta,  s = sin theta,  C = 1 - c
/// R = [[kx kx C + c,    kx ky C - kz s, kz kx C + ky s],
///      [kx ky C + kz s, ky ky C + c,    ky kz C - kx s],
///      [kz kx C - ky s, ky kz C + kx s, kz kz C + c   ]],  R[3][3] = 1
/// ```
///
/// # Shapes
/// `axisangle`: `[B,1,3]`; returns `[B,4,4]`.
///
/// # Panics
/// If `axisangle` is not `[B,1,3]`.
///
/// # Reference
/// monodepth2 `layers.py rot_from_axisangle` (reference-semantics.md 6.4), same operation
/// order.
///
/// # Difference
/// theta = sqrt(max(|v|^2, 1e-30)): identical values for |v| >= 1e-15 (and R = I exactly at
/// v = 0), but a zero gradient at v = 0 where PyTorch's norm also gives 0 and a plain sqrt
/// would give NaN: DIFFERENCE(rotation-angle-floor).
pub fn rot_from_axisangle(axisangle: Tensor<3>) -> Tensor<3> {
    let [b, one, three] = axisangle.dims();
    assert!(
        one == 1 && three == 3,
        "rot_from_axisangle: `axisangle` must be [B,1,3], found {:?}",
        axisangle.dims()
    );
    let (device, dtype) = (axisangle.device(), axisangle.dtype());
    let angle = axisangle.clone().square().sum_dim(2).clamp_min(ANGLE_SQ_FLOOR).sqrt(); // [B,1,1]
    let axis = axisangle.div(angle.clone().add_scalar(AXIS_EPS));
    let ca = angle.clone().cos();
    let sa = angle.sin();
    let c = ca.clone().neg().add_scalar(1.0);
    let component = |i: usize| axis.clone().slice([0..b, 0..1, i..i + 1]);
    let (x, y, z) = (component(0), component(1), component(2));
    let (xs, ys, zs) = (x.clone() * sa.clone(), y.clone() * sa.clone(), z.clone() * sa);
    let (xc, yc, zc) = (x.clone() * c.clone(), y.clone() * c.clone(), z.clone() * c);
    let (xyc, yzc, zxc) = (x.clone() * yc.clone(), y.clone() * zc.clone(), z.clone() * xc.clone());
    let zero = Tensor::<3>::zeros([b, 1, 1], (&device, dtype));
    let row = |entries: [Tensor<3>; 3]| {
        let [a, b2, c2] = entries;
        Tensor::cat(vec![a, b2, c2, zero.clone()], 2)
    };
    let rows = vec![
        row([x * xc + ca.clone(), xyc.clone() - zs.clone(), zxc.clone() + ys.clone()]),
        row([xyc + zs, y * yc + ca.clone(), yzc.clone() - xs.clone()]),
        row([zxc - ys, yzc + xs, z * zc + ca]),
        constant(vec![0.0, 0.0, 0.0, 1.0], [1, 1, 4], &device, dtype).repeat_dim(0, b),
    ];
    Tensor::cat(rows, 1)
}

/// Rigid transforms from axis-angle and translation, optionally inverted.
///
/// # Formula
/// ```text
/// R = rot_from_axisangle(axisangle),  t = translation
/// invert = false:  T = Tt(t) R        = [R | t]
/// invert = true:   T = R^T Tt(-t)     = [R^T | -R^T t]   (the exact inverse of [R | t])
/// ```
///
/// # Shapes
/// `axisangle`, `translation`: `[B,1,3]`; returns `[B,4,4]`.
///
/// # Panics
/// If either input is not `[B,1,3]` or their batch sizes differ.
///
/// # Reference
/// monodepth2 `layers.py transformation_from_parameters`, `get_translation_matrix`
/// (reference-semantics.md 6.4).
///
/// # Difference
/// None.
pub fn transformation_from_parameters(
    axisangle: Tensor<3>,
    translation: Tensor<3>,
    invert: bool,
) -> Tensor<3> {
    assert_eq!(
        axisangle.dims(),
        translation.dims(),
        "transformation_from_parameters: `axisangle` and `translation` must have the same shape [B,1,3], found {:?} and {:?}",
        axisangle.dims(),
        translation.dims()
    );
    let rotation = rot_from_axisangle(axisangle);
    if invert {
        let matrix = translation_matrix(translation.neg());
        rotation.swap_dims(1, 2).matmul(matrix)
    } else {
        translation_matrix(translation).matmul(rotation)
    }
}

/// `[B,4,4]` identity matrices with `t` in the last column.
fn translation_matrix(translation: Tensor<3>) -> Tensor<3> {
    let [b, _, _] = translation.dims();
    let (device, dtype) = (translation.device(), translation.dtype());
    let eye =
        constant(vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], [1, 3, 3], &device, dtype)
            .repeat_dim(0, b);
    let top = Tensor::cat(vec![eye, translation.reshape([b, 3, 1])], 2);
    let bottom = constant(vec![0.0, 0.0, 0.0, 1.0], [1, 1, 4], &device, dtype).repeat_dim(0, b);
    Tensor::cat(vec![top, bottom], 1)
}

/// The homogeneous pixel grid `[u; v; 1]` of an image, `[1,3,H*W]`, row-major (index v W + u).
fn pixel_grid(height: usize, width: usize, device: &Device, dtype: DType) -> Tensor<3> {
    let n = height * width;
    let mut data = Vec::with_capacity(3 * n);
    data.extend((0..n).map(|i| (i % width) as f32));
    data.extend((0..n).map(|i| (i / width) as f32));
    data.extend(std::iter::repeat_n(1.0, n));
    constant(data, [1, 3, n], device, dtype)
}

fn assert_matrices(function: &str, name: &str, m: &Tensor<3>, batch: usize) {
    assert_eq!(
        m.dims(),
        [batch, 4, 4],
        "{function}: `{name}` must be [{batch},4,4], found {:?}",
        m.dims()
    );
}

/// Backprojects every pixel to a 3-D point in camera coordinates, in homogeneous form.
///
/// # Formula
/// ```text
/// X(u, v) = depth(u, v) * K^-1[:3,:3] [u, v, 1]^T,   cam_points = [X; 1]
/// ```
///
/// # Shapes
/// `depth`: `[B,1,H,W]`; `inv_k`: `[B,4,4]`; returns `[B,4,H*W]`.
///
/// # Panics
/// If the shapes do not match.
///
/// # Reference
/// monodepth2 `layers.py BackprojectDepth` (reference-semantics.md 6.2).
///
/// # Difference
/// None.
pub fn backproject_depth(depth: Tensor<4>, inv_k: Tensor<3>) -> Tensor<3> {
    let [b, c, h, w] = depth.dims();
    assert_eq!(c, 1, "backproject_depth: `depth` must be [B,1,H,W], found {:?}", depth.dims());
    assert_matrices("backproject_depth", "inv_k", &inv_k, b);
    let (device, dtype) = (depth.device(), depth.dtype());
    let pixels = pixel_grid(h, w, &device, dtype).repeat_dim(0, b);
    let rays = inv_k.slice([0..b, 0..3, 0..3]).matmul(pixels);
    let points = depth.reshape([b, 1, h * w]) * rays;
    Tensor::cat(vec![points, Tensor::ones([b, 1, h * w], (&device, dtype))], 1)
}

/// Moves points by a rigid transform and, optionally, a per-point translation (the motion
/// map's residual field).
///
/// # Formula
/// ```text
/// points = (T cam_points)[:3] + motion = R X + t + motion
/// ```
///
/// # Shapes
/// `cam_points`: `[B,4,N]` (homogeneous); `transform`: `[B,4,4]`; `motion`: `[B,3,N]`;
/// returns `[B,3,N]`.
///
/// # Panics
/// If the shapes do not match.
///
/// # Reference
/// depth_and_motion_learning `losses/loss_aggregator.py _calculate`
/// (reference-semantics.md 4.3.5): the residual translation is added per target pixel.
///
/// # Difference
/// None (monodepth2 has no motion field; this is the harness's port of DML's composition).
pub fn transform_points(
    cam_points: Tensor<3>,
    transform: Tensor<3>,
    motion: Option<Tensor<3>>,
) -> Tensor<3> {
    let [b, four, n] = cam_points.dims();
    assert_eq!(
        four,
        4,
        "transform_points: `cam_points` must be [B,4,N], found {:?}",
        cam_points.dims()
    );
    assert_matrices("transform_points", "transform", &transform, b);
    let moved = transform.matmul(cam_points).slice([0..b, 0..3, 0..n]);
    match motion {
        None => moved,
        Some(motion) => {
            assert_eq!(
                motion.dims(),
                [b, 3, n],
                "transform_points: `motion` must be [{b},3,{n}] like the points, found {:?}",
                motion.dims()
            );
            moved + motion
        }
    }
}

/// Projects homogeneous camera points with `K T` to normalised sampling coordinates.
///
/// # Formula
/// ```text
/// Y = (K T)[:3] X,   x = Y0 / (Y2 + 1e-7),   y = Y1 / (Y2 + 1e-7)
/// gx = (x / (W - 1) - 0.5) * 2,   gy = (y / (H - 1) - 0.5) * 2,   z = Y2
/// ```
/// There is no mask: points behind the camera (Y2 <= 0) get mirrored coordinates, as in
/// the reference.
///
/// # Shapes
/// `cam_points`: `[B,4,H*W]`; `k`, `transform`: `[B,4,4]`; returns
/// `(pix_coords [B,H,W,2] (x first), z [B,1,H,W])`.
///
/// # Panics
/// If the shapes do not match or `H*W` differs from the number of points, or H or W is 1.
///
/// # Reference
/// monodepth2 `layers.py Project3D` (reference-semantics.md 6.3), same operation order.
///
/// # Difference
/// None.
pub fn project_3d(
    cam_points: Tensor<3>,
    k: Tensor<3>,
    transform: Tensor<3>,
    height: usize,
    width: usize,
) -> (Tensor<4>, Tensor<4>) {
    let [b, four, n] = cam_points.dims();
    assert!(
        four == 4 && n == height * width && height > 1 && width > 1,
        "project_3d: `cam_points` must be [B,4,{height}*{width}] with height, width > 1, found {:?}",
        cam_points.dims()
    );
    assert_matrices("project_3d", "k", &k, b);
    assert_matrices("project_3d", "transform", &transform, b);
    let projection = k.matmul(transform).slice([0..b, 0..3, 0..4]);
    let cam = projection.matmul(cam_points);
    normalise(cam, b, height, width)
}

/// Projects 3-D camera points (already transformed) with `K`; see [`project_3d`].
///
/// # Shapes
/// `points`: `[B,3,H*W]`; `k`: `[B,4,4]`; returns `(pix_coords [B,H,W,2], z [B,1,H,W])`.
///
/// # Panics
/// As [`project_3d`].
pub fn project_points(
    points: Tensor<3>,
    k: Tensor<3>,
    height: usize,
    width: usize,
) -> (Tensor<4>, Tensor<4>) {
    let [b, three, n] = points.dims();
    assert!(
        three == 3 && n == height * width && height > 1 && width > 1,
        "project_points: `points` must be [B,3,{height}*{width}] with height, width > 1, found {:?}",
        points.dims()
    );
    assert_matrices("project_points", "k", &k, b);
    let cam = k.slice([0..b, 0..3, 0..3]).matmul(points);
    normalise(cam, b, height, width)
}

fn normalise(cam: Tensor<3>, b: usize, height: usize, width: usize) -> (Tensor<4>, Tensor<4>) {
    let n = height * width;
    let z = cam.clone().slice([0..b, 2..3, 0..n]);
    let denominator = z.clone().add_scalar(PROJECT_EPS);
    let x = cam
        .clone()
        .slice([0..b, 0..1, 0..n])
        .div(denominator.clone())
        .div_scalar((width - 1) as f32);
    let y = cam.slice([0..b, 1..2, 0..n]).div(denominator).div_scalar((height - 1) as f32);
    let grid = Tensor::cat(vec![x, y], 1).sub_scalar(0.5).mul_scalar(2.0);
    let grid = grid.reshape([b, 2, height, width]).permute([0, 2, 3, 1]);
    (grid, z.reshape([b, 1, height, width]))
}

/// Which projections land inside the source image with positive depth: the validity mask of
/// the depth-consistency test and the depth-error weight.
///
/// # Formula
/// ```text
/// valid = -1 <= gx < 1  and  -1 <= gy < 1  and  z > 0
/// ```
/// With aligned corners, `[-1, 1)` is the pixel range `[0, W - 1)`: left and top inclusive,
/// right and bottom exclusive. A NaN coordinate or depth is invalid.
///
/// # Shapes
/// `grid`: `[B,H,W,2]` (x first, as [`project_points`] returns it); `z`: `[B,1,H,W]`; returns
/// `[B,1,H,W]`.
///
/// # Panics
/// If the grid's last dim is not 2 or `z` is not `[B,1,H,W]` for the grid's B, H, W.
///
/// # Reference
/// depth_and_motion_learning / WILD `consistency_losses.py`, conditions (a) and (b) of the
/// depth-consistency mask (reference-semantics.md 3.2).
///
/// # Difference
/// None.
pub fn projection_validity(grid: Tensor<4>, z: Tensor<4>) -> Tensor<4, Bool> {
    let [b, h, w, two] = grid.dims();
    assert!(two == 2, "projection_validity: `grid` must be [B,H,W,2], found {:?}", grid.dims());
    assert!(
        z.dims() == [b, 1, h, w],
        "projection_validity: `z` must be [{b},1,{h},{w}] (from `grid` of shape {:?}), found {:?}",
        grid.dims(),
        z.dims()
    );
    let coord = |i: usize| grid.clone().narrow(3, i, 1).reshape([b, 1, h, w]);
    let inside = |g: Tensor<4>| g.clone().greater_equal_elem(-1.0).bool_and(g.lower_elem(1.0));
    inside(coord(0)).bool_and(inside(coord(1))).bool_and(z.greater_elem(0.0))
}

/// Bilinear sampling of `image` at normalised coordinates.
///
/// # Formula
/// ```text
/// Aligned:   x = (gx + 1) / 2 * (W - 1)          HalfPixel: x = ((gx + 1) W - 1) / 2
/// Border: x clipped to [0, W - 1] first;  Zeros: corners outside contribute 0
/// out = sum over the 4 corners (floor and floor + 1) of weight * image
/// ```
/// (the same in y with H). The gradient w.r.t. the grid is 0 where clipping acts.
///
/// # Shapes
/// `image`: `[B,C,H,W]`; `grid`: `[B,H2,W2,2]` (x first); returns `[B,C,H2,W2]`.
///
/// # Panics
/// If the batch sizes differ or the grid's last dim is not 2.
///
/// # Reference
/// PyTorch `F.grid_sample(mode="bilinear")` as monodepth2 calls it (reference-semantics.md
/// 6.3); computed by burn's `grid_sample_2d`.
///
/// # Difference
/// The convention is explicit; monodepth2 inherits PyTorch's version-dependent default
/// (DIFFERENCE(align-corners-default-true)). The sampling is burn's `grid_sample_2d`, whose
/// forward interpolates in f64 on flex and its autodiff path in f32
/// (DIFFERENCE(grid-sample-burn)).
pub fn bilinear_sample(
    image: Tensor<4>,
    grid: Tensor<4>,
    alignment: CornerAlignment,
    padding: Padding,
) -> Tensor<4> {
    let (image_dims, grid_dims) = (image.dims(), grid.dims());
    assert!(
        image_dims[0] == grid_dims[0] && grid_dims[3] == 2,
        "bilinear_sample: `image` [B,C,H,W] and `grid` [B,H2,W2,2] must share B, found {image_dims:?} and {grid_dims:?}"
    );
    let padding = match padding {
        Padding::Border => GridSamplePaddingMode::Border,
        Padding::Zeros => GridSamplePaddingMode::Zeros,
    };
    let options = GridSampleOptions::new(InterpolateMode::Bilinear)
        .with_padding_mode(padding)
        .with_align_corners(alignment == CornerAlignment::Aligned);
    image.grid_sample_2d(grid, options)
}

/// Synthesises the target view from a source image, the target's depth and the
/// target-to-source transform.
///
/// # Formula
/// ```text
/// warped = bilinear_sample(source, project_3d(backproject_depth(depth, K^-1), K, T), border)
/// ```
///
/// # Shapes
/// `source`: `[B,C,H,W]`; `depth`: `[B,1,H,W]`; `transform`, `k`, `inv_k`: `[B,4,4]`;
/// returns `[B,C,H,W]`.
///
/// # Panics
/// If the shapes do not match.
///
/// # Reference
/// monodepth2 `trainer.py Trainer.generate_images_pred` (reference-semantics.md 3.1, 6.3).
///
/// # Difference
/// The sampling convention is a parameter (DIFFERENCE(align-corners-default-true)).
pub fn inverse_warp(
    source: Tensor<4>,
    depth: Tensor<4>,
    transform: Tensor<3>,
    k: Tensor<3>,
    inv_k: Tensor<3>,
    alignment: CornerAlignment,
) -> Tensor<4> {
    let [b, _, h, w] = source.dims();
    assert_eq!(
        depth.dims(),
        [b, 1, h, w],
        "inverse_warp: `depth` must be [{b},1,{h},{w}] like `source`, found {:?}",
        depth.dims()
    );
    let cam_points = backproject_depth(depth, inv_k);
    let (grid, _) = project_3d(cam_points, k, transform, h, w);
    bilinear_sample(source, grid, alignment, Padding::Border)
}
