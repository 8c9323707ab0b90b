//! Depth errors on a region of an image against the rest, and [`TruthRegions`], the record of
//! a run's regions (`diagnostics.json`'s `regions`).

use crate::ops::metrics::{DepthErrors, depth_errors};

/// The depth errors of the valid pixels inside a region and outside it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionErrors {
    /// Inside the region; `None` when no valid pixel is inside.
    pub inside: Option<DepthErrors>,
    /// Outside the region; `None` when no valid pixel is outside.
    pub outside: Option<DepthErrors>,
    /// Valid pixels inside.
    pub inside_pixels: usize,
    /// Valid pixels outside.
    pub outside_pixels: usize,
}

/// The seven depth errors on the valid pixels of `region` and on the other valid pixels.
///
/// # Formula
/// ```text
/// inside  = depth_errors(gt[i], pred[i])  for i with valid[i] and region[i]
/// outside = depth_errors(gt[i], pred[i])  for i with valid[i] and not region[i]
/// ```
/// `pred` is the prediction as the evaluation scores it (median-scaled per image over all
/// valid pixels and clamped), so both parts share the image's scale.
///
/// # Panics
/// If the four slices differ in length, or a valid pixel has `gt` or `pred` <= 0.
///
/// # Reference
/// The Eigen protocol's errors (`ops::metrics::depth_errors`, reference-semantics.md 7.5)
/// on a subset of its valid pixels.
///
/// # Difference
/// None; the split is ours (the synthetic data knows the regions).
pub fn region_errors(gt: &[f32], pred: &[f32], valid: &[bool], region: &[bool]) -> RegionErrors {
    let n = gt.len();
    assert!(
        pred.len() == n && valid.len() == n && region.len() == n,
        "region_errors: expected gt, pred, valid and region of one length, found {}, {}, {}, {}",
        n,
        pred.len(),
        valid.len(),
        region.len()
    );
    let (mut inside, mut outside) = ((Vec::new(), Vec::new()), (Vec::new(), Vec::new()));
    for i in (0..n).filter(|&i| valid[i]) {
        let part = if region[i] { &mut inside } else { &mut outside };
        part.0.push(gt[i]);
        part.1.push(pred[i]);
    }
    let errors = |(g, p): &(Vec<f32>, Vec<f32>)| (!g.is_empty()).then(|| depth_errors(g, p));
    RegionErrors {
        inside: errors(&inside),
        outside: errors(&outside),
        inside_pixels: inside.0.len(),
        outside_pixels: outside.0.len(),
    }
}

/// The pixels next to a depth discontinuity: where the true depth of a 4-neighbour differs
/// by more than `ratio` (e.g. 1.1 for 10%). Occlusions happen at these edges, so errors on
/// them are errors near occlusion boundaries.
///
/// # Formula
/// ```text
/// edge[y,x] = exists n in N4(y,x) with valid(n) and max(d[y,x]/d[n], d[n]/d[y,x]) > ratio
/// ```
/// Only pixels with `depth > 0` take part (0 marks no depth, as in the KITTI ground truth).
///
/// # Panics
/// If `depth` does not hold `height * width` values or `ratio` is not above 1.
pub fn depth_edges(depth: &[f32], height: usize, width: usize, ratio: f32) -> Vec<bool> {
    assert_eq!(depth.len(), height * width, "depth_edges: expected {height} x {width} values");
    assert!(ratio > 1.0, "depth_edges: expected a ratio above 1, found {ratio}");
    let mut edge = vec![false; depth.len()];
    let apart = |a: f32, b: f32| a > 0.0 && b > 0.0 && (a / b).max(b / a) > ratio;
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            let right = x + 1 < width && apart(depth[i], depth[i + 1]);
            let below = y + 1 < height && apart(depth[i], depth[i + width]);
            if right {
                edge[i] = true;
                edge[i + 1] = true;
            }
            if below {
                edge[i] = true;
                edge[i + width] = true;
            }
        }
    }
    edge
}

/// The rows' errors on the regions the renderer knows, pooled over the pixels of every test
/// image.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TruthRegions {
    /// Inside: pixels of moving objects (the generator's `moving_mask`); outside: the rest.
    pub moving: RegionErrors,
    /// Inside: pixels next to a true depth discontinuity of more than 10% (where occlusions
    /// happen, [`depth_edges`] of the dense depth); outside: the rest.
    pub depth_edges: RegionErrors,
    /// Inside: every pixel of the images whose triplet has an exposure change
    /// ([`crate::diagnostics::frame_class`]); outside: the other images. Absent in runs recorded before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exposure_change: Option<RegionErrors>,
    /// Inside: every pixel of the images where the camera stands still; outside: the others.
    /// Absent in runs recorded before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera_still: Option<RegionErrors>,
}
