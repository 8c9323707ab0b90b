//! What a source frame truly sees of each target pixel, from the renderer's depth and the
//! exact camera poses (synthetic data only): the truth that the min-reprojection and
//! depth-consistency choices are measured against.

/// What a source frame sees of one target pixel's surface point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Visibility {
    /// The point lies in the source's view and nothing nearer its camera covers it.
    Visible,
    /// A surface nearer the source's camera covers it: a true occlusion.
    Occluded,
    /// It projects outside the source image, or behind its camera.
    OutOfView,
    /// No truth: the target pixel has no depth (sky) or lies on a moving object (whose motion
    /// the poses do not give), or it lands on a source pixel without depth or on a moving
    /// object.
    Unknown,
}

impl Visibility {
    /// Whether the source does not see the point (occluded or out of view).
    pub fn hidden(self) -> bool {
        matches!(self, Visibility::Occluded | Visibility::OutOfView)
    }
}

/// How much nearer the source's own depth must be than the point's depth in the source
/// camera for the point to count as occluded: 5%, well above the ground truth's quantisation
/// (1/256 m) and the nearest-pixel lookup's error on a smooth surface, so that only a
/// different surface in front counts.
pub const OCCLUSION_MARGIN: f64 = 0.05;

/// One frame's truth at the training resolution: the depth of the ray through every pixel
/// (camera z; 0 = no surface) and its moving-object mask, row-major `width * height`.
#[derive(Debug, Clone, Copy)]
pub struct FrameDepth<'a> {
    /// Depth per pixel.
    pub depth: &'a [f32],
    /// Moving object per pixel.
    pub moving: &'a [bool],
}

/// The pinhole camera `(fx, fy, cx, cy)` in pixels, with integer pixel centres.
pub type Pinhole = (f64, f64, f64, f64);

/// Per target pixel, what the source sees of it.
///
/// # Formula
/// ```text
/// X   = d (u - cx) / fx, d (v - cy) / fy, d            target camera, d = target depth
/// X_s = R X + t                                          [R | t] = target_to_source
/// (u_s, v_s) = (fx x_s / z_s + cx, fy y_s / z_s + cy), rounded to the nearest pixel
/// OutOfView  if z_s <= 0 or (u_s, v_s) outside the image
/// Occluded   if d_s(u_s, v_s) < (1 - OCCLUSION_MARGIN) z_s      d_s = source depth
/// Visible    otherwise
/// ```
/// Unknown where `d = 0` or the target pixel moves, or where `d_s = 0` or the source pixel
/// moves at `(u_s, v_s)`.
///
/// # Shapes
/// `target` and `source` hold `width * height` pixels each; returns as many.
///
/// # Panics
/// If a frame's arrays do not hold `width * height` pixels.
pub fn true_visibility(
    target: FrameDepth<'_>,
    source: FrameDepth<'_>,
    (width, height): (usize, usize),
    (fx, fy, cx, cy): Pinhole,
    target_to_source: [[f64; 4]; 3],
) -> Vec<Visibility> {
    let n = width * height;
    for (what, frame) in [("target", target), ("source", source)] {
        assert!(
            frame.depth.len() == n && frame.moving.len() == n,
            "true_visibility: the {what} has {} depths and {} mask pixels, expected {n} ({width}x{height})",
            frame.depth.len(),
            frame.moving.len()
        );
    }
    let m = target_to_source;
    (0..n)
        .map(|p| {
            let d = f64::from(target.depth[p]);
            if d <= 0.0 || target.moving[p] {
                return Visibility::Unknown;
            }
            let (u, v) = ((p % width) as f64, (p / width) as f64);
            let x = [d * (u - cx) / fx, d * (v - cy) / fy, d];
            let s: Vec<f64> =
                m.iter().map(|r| r[0] * x[0] + r[1] * x[1] + r[2] * x[2] + r[3]).collect();
            if s[2] <= 0.0 {
                return Visibility::OutOfView;
            }
            let (us, vs) = ((fx * s[0] / s[2] + cx).round(), (fy * s[1] / s[2] + cy).round());
            if us < 0.0 || vs < 0.0 || us >= width as f64 || vs >= height as f64 {
                return Visibility::OutOfView;
            }
            let q = vs as usize * width + us as usize;
            let seen = f64::from(source.depth[q]);
            if seen <= 0.0 || source.moving[q] {
                Visibility::Unknown
            } else if seen < (1.0 - OCCLUSION_MARGIN) * s[2] {
                Visibility::Occluded
            } else {
                Visibility::Visible
            }
        })
        .collect()
}

/// `[R | t]` of `inverse(source_pose) * target_pose` for camera-to-world poses `[R | t]`:
/// the transform from the target camera's coordinates to the source camera's.
pub fn target_to_source(target: [[f64; 4]; 3], source: [[f64; 4]; 3]) -> [[f64; 4]; 3] {
    // inverse(source) = [S^T | -S^T s]; times target = [S^T T | S^T (t - s)].
    let mut out = [[0.0; 4]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, value) in row.iter_mut().enumerate().take(3) {
            *value = (0..3).map(|k| source[k][i] * target[k][j]).sum();
        }
        row[3] = (0..3).map(|k| source[k][i] * (target[k][3] - source[k][3])).sum();
    }
    out
}
