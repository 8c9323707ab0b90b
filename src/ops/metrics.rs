//! The evaluation metrics of the Eigen protocol: validity mask with the Garg crop, per-image
//! median scaling and the seven depth errors.
//!
//! These run on the host in plain f32 arrays, because evaluation reads ground truth from
//! disk and the reference computes them in numpy float32. Element-wise arithmetic is f32 as
//! in numpy; means are accumulated in f64 (numpy uses float32 pairwise summation; the two
//! agree to about 1e-7 relative, reference-semantics.md 7.5).

use std::ops::Range;

/// The smallest depth the evaluation keeps (strict `>`), and the clamp floor of predictions.
pub const EVAL_MIN_DEPTH: f32 = 1e-3;
/// The evaluation cap (strict `<`), and the clamp ceiling of predictions.
pub const EVAL_MAX_DEPTH: f32 = 80.0;
/// The Garg crop as fractions of the image height and width: top, bottom, left, right.
pub const GARG_CROP: [f64; 4] = [0.40810811, 0.99189189, 0.03594771, 0.96405229];
/// The thresholds of a1, a2, a3 (all exact in float32).
pub const DELTA_THRESHOLDS: [f32; 3] = [1.25, 1.25 * 1.25, 1.25 * 1.25 * 1.25];

/// Which region of the ground truth is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Crop {
    /// The Garg/Eigen crop used for the KITTI Eigen split.
    Garg,
    /// The whole image.
    None,
}

/// The rows and columns of the Garg crop for an image of `height` x `width`.
///
/// # Formula
/// ```text
/// rows = [floor(0.40810811 h), floor(0.99189189 h))
/// cols = [floor(0.03594771 w), floor(0.96405229 w))
/// ```
/// The products are f64, truncated as numpy's `astype(np.int32)` does.
///
/// # Reference
/// monodepth2 `evaluate_depth.py evaluate` (reference-semantics.md 7.3).
pub fn garg_crop(height: usize, width: usize) -> (Range<usize>, Range<usize>) {
    let [top, bottom, left, right] = GARG_CROP;
    let at = |fraction: f64, size: usize| (fraction * size as f64) as usize;
    (at(top, height)..at(bottom, height), at(left, width)..at(right, width))
}

/// The evaluation mask of a ground-truth depth map.
///
/// # Formula
/// ```text
/// mask = (gt > min_depth) and (gt < max_depth) and inside the crop
/// ```
///
/// # Shapes
/// `gt`: `height * width` values, row-major; returns as many booleans.
///
/// # Panics
/// If `gt.len() != height * width`.
///
/// # Reference
/// monodepth2 `evaluate_depth.py evaluate` (reference-semantics.md 7.3).
///
/// # Difference
/// None.
pub fn eval_mask(
    gt: &[f32],
    height: usize,
    width: usize,
    crop: Crop,
    min_depth: f32,
    max_depth: f32,
) -> Vec<bool> {
    assert_eq!(
        gt.len(),
        height * width,
        "eval_mask: gt has {} values, expected {height}x{width}",
        gt.len()
    );
    let (rows, cols) = match crop {
        Crop::Garg => garg_crop(height, width),
        Crop::None => (0..height, 0..width),
    };
    gt.iter()
        .enumerate()
        .map(|(index, &depth)| {
            let (row, col) = (index / width, index % width);
            depth > min_depth && depth < max_depth && rows.contains(&row) && cols.contains(&col)
        })
        .collect()
}

/// The median with numpy's semantics for float32 input: the middle value, or for an even
/// count the float32 sum of the two middle values halved.
///
/// # Panics
/// If `values` is empty or holds a NaN.
pub fn median(values: &[f32]) -> f32 {
    assert!(!values.is_empty(), "median: no values");
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| a.partial_cmp(b).expect("median: values must not be NaN"));
    let mid = sorted.len() / 2;
    if sorted.len() % 2 == 1 { sorted[mid] } else { (sorted[mid - 1] + sorted[mid]) / 2.0 }
}

/// Per-image median scaling of a monocular prediction, followed by the evaluation clamp.
///
/// # Formula
/// ```text
/// ratio  = median(gt) / median(pred)                       (float32)
/// scaled = clamp(pred * ratio, min_depth, max_depth)
/// ```
///
/// # Shapes
/// `gt`, `pred`: `N` valid pixels each; returns `(ratio, scaled)` with `scaled` of length N.
///
/// # Panics
/// If the lengths differ, or the inputs are empty or hold NaN.
///
/// # Reference
/// monodepth2 `evaluate_depth.py evaluate` (reference-semantics.md 7.4).
///
/// # Difference
/// None.
pub fn median_scaling(gt: &[f32], pred: &[f32], min_depth: f32, max_depth: f32) -> (f32, Vec<f32>) {
    assert_eq!(
        gt.len(),
        pred.len(),
        "median_scaling: gt has {} values, pred {}",
        gt.len(),
        pred.len()
    );
    let ratio = median(gt) / median(pred);
    (ratio, scale_and_clamp(pred, ratio, min_depth, max_depth))
}

/// `clamp(pred * scale, min_depth, max_depth)` element-wise (the fixed-scale path of the
/// evaluation, and the second half of [`median_scaling`]).
pub fn scale_and_clamp(pred: &[f32], scale: f32, min_depth: f32, max_depth: f32) -> Vec<f32> {
    pred.iter().map(|&p| (p * scale).clamp(min_depth, max_depth)).collect()
}

/// The seven depth errors of one image.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepthErrors {
    /// mean(|g - p| / g)
    pub abs_rel: f32,
    /// mean((g - p)^2 / g)
    pub sq_rel: f32,
    /// sqrt(mean((g - p)^2))
    pub rmse: f32,
    /// sqrt(mean((ln g - ln p)^2))
    pub rmse_log: f32,
    /// share of pixels with max(g/p, p/g) < 1.25
    pub a1: f32,
    /// share with ratio < 1.25^2
    pub a2: f32,
    /// share with ratio < 1.25^3
    pub a3: f32,
}

impl DepthErrors {
    /// The metric names in the paper's order.
    pub const NAMES: [&'static str; 7] =
        ["abs_rel", "sq_rel", "rmse", "rmse_log", "a1", "a2", "a3"];

    /// The seven values in the paper's order.
    pub fn to_array(self) -> [f32; 7] {
        [self.abs_rel, self.sq_rel, self.rmse, self.rmse_log, self.a1, self.a2, self.a3]
    }

    /// From seven values in the paper's order.
    pub fn from_array(v: [f32; 7]) -> Self {
        DepthErrors {
            abs_rel: v[0],
            sq_rel: v[1],
            rmse: v[2],
            rmse_log: v[3],
            a1: v[4],
            a2: v[5],
            a3: v[6],
        }
    }

    /// The element-wise mean of per-image errors (the paper averages over images).
    ///
    /// # Panics
    /// If `errors` is empty.
    pub fn mean(errors: &[DepthErrors]) -> DepthErrors {
        assert!(!errors.is_empty(), "DepthErrors::mean: no images");
        let mut sums = [0f64; 7];
        for e in errors {
            for (sum, value) in sums.iter_mut().zip(e.to_array()) {
                *sum += value as f64;
            }
        }
        DepthErrors::from_array(sums.map(|s| (s / errors.len() as f64) as f32))
    }
}

/// The seven depth errors between ground truth and prediction over valid pixels.
///
/// # Formula
/// ```text
/// abs_rel  = mean(|g - p| / g)          sq_rel = mean((g - p)^2 / g)
/// rmse     = sqrt(mean((g - p)^2))      rmse_log = sqrt(mean((ln g - ln p)^2))
/// a_k      = mean(max(g/p, p/g) < 1.25^k),  k = 1, 2, 3   (strict <)
/// ```
///
/// # Shapes
/// `gt`, `pred`: `N` values each, all > 0.
///
/// # Panics
/// If the lengths differ or are zero.
///
/// # Reference
/// monodepth2 `evaluate_depth.py compute_errors` (reference-semantics.md 7.5).
///
/// # Difference
/// Means are accumulated in f64 instead of numpy's float32 pairwise sums (about 1e-7
/// relative): DIFFERENCE(metric-means-f64).
pub fn depth_errors(gt: &[f32], pred: &[f32]) -> DepthErrors {
    assert_eq!(
        gt.len(),
        pred.len(),
        "depth_errors: gt has {} values, pred {}",
        gt.len(),
        pred.len()
    );
    assert!(!gt.is_empty(), "depth_errors: no valid pixels");
    let mut sums = [0f64; 7];
    for (&g, &p) in gt.iter().zip(pred) {
        let diff = g - p;
        let log_diff = g.ln() - p.ln();
        let thresh = (g / p).max(p / g);
        let terms = [
            diff.abs() / g,
            diff * diff / g,
            diff * diff,
            log_diff * log_diff,
            (thresh < DELTA_THRESHOLDS[0]) as u8 as f32,
            (thresh < DELTA_THRESHOLDS[1]) as u8 as f32,
            (thresh < DELTA_THRESHOLDS[2]) as u8 as f32,
        ];
        for (sum, term) in sums.iter_mut().zip(terms) {
            *sum += term as f64;
        }
    }
    let n = gt.len() as f64;
    let mean = |k: usize| (sums[k] / n) as f32;
    DepthErrors {
        abs_rel: mean(0),
        sq_rel: mean(1),
        rmse: mean(2).sqrt(),
        rmse_log: mean(3).sqrt(),
        a1: mean(4),
        a2: mean(5),
        a3: mean(6),
    }
}
