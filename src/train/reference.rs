//! Reference points that need no training: the layout prior, a depth map
//! that knows where the road and the sky usually are but nothing about the image; and the
//! truth diagnostics of a row's test predictions on the regions the renderer knows (item 7).

use crate::data::drive_files::{read_camera_positions, read_exposure};
use crate::data::layout;
use crate::data::loader::{GroundTruthSource, KittiDataset};
use crate::diagnostics::{FrameClass, TruthRegions, depth_edges, frame_class, region_errors};
use crate::error::{Error, Result};
use crate::eval::{EvalConfig, evaluate, resize_bilinear, valid_pairs};
use crate::host::HostTensor;
use crate::ops::metrics::{DepthErrors, eval_mask, median_scaling, scale_and_clamp};
use crate::train::evaluate::Predictions;

/// The layout prior of a training split, as a disparity map `[H, W]` at the ground truth's
/// resolution: per pixel, the mean of the training ground truth where it is valid.
///
/// # Formula
/// ```text
/// prior[p] = sum_i gt_i[p] / #{i : gt_i[p] > 0}     over training targets i with gt_i[p] > 0
///          = sum of every valid gt value / their count   where no target has a value at p
/// disparity = 1 / prior
/// ```
/// The evaluation median-scales it per test image, as it does the rows' predictions, so it
/// is the best depth one fixed map can give after that scaling, up to the mean.
///
/// # Errors
/// An empty split, unreadable ground truth, images of differing ground-truth size, or no
/// valid ground-truth pixel at all.
///
/// # Reference
/// None: a reference point of the harness, from the same LiDAR ground truth
/// ([`GroundTruthSource::Velodyne`]) the test set is scored against.
pub fn layout_prior(train: &KittiDataset) -> Result<HostTensor> {
    let split = || train.split_file().display().to_string();
    if train.is_empty() {
        return Err(Error::invalid(
            split(),
            "expected training samples for the layout prior, found none",
        ));
    }
    let mut mean = PixelMean::default();
    let mut size = (0, 0);
    for i in 0..train.len() {
        let gt = train.ground_truth(i, GroundTruthSource::Velodyne)?;
        if i == 0 {
            size = (gt.height, gt.width);
        } else if (gt.height, gt.width) != size {
            return Err(Error::invalid(
                split(),
                format!(
                    "expected one ground-truth size for the layout prior, found {}x{} and {}x{}",
                    size.1, size.0, gt.width, gt.height
                ),
            ));
        }
        mean.add(&gt.data);
    }
    let Some(depth) = mean.finish() else {
        return Err(Error::invalid(
            split(),
            "expected valid ground-truth pixels for the layout prior, found none",
        ));
    };
    let data = depth.iter().map(|d| 1.0 / d).collect();
    Ok(HostTensor { shape: vec![size.0 as usize, size.1 as usize], data })
}

/// The seven metrics of the layout prior of `train` on the `test` images, median-scaled
/// per image as the rows' predictions are ([`crate::eval::evaluate`]).
///
/// # Errors
/// As [`layout_prior`], or unreadable test ground truth.
pub fn layout_prior_errors(train: &KittiDataset, test: &KittiDataset) -> Result<DepthErrors> {
    let prior = layout_prior(train)?;
    let gt: Vec<HostTensor> = (0..test.len())
        .map(|i| {
            let map = test.ground_truth(i, GroundTruthSource::Velodyne)?;
            Ok(HostTensor { shape: vec![map.height as usize, map.width as usize], data: map.data })
        })
        .collect::<Result<_>>()?;
    let predictions = vec![prior; gt.len()];
    Ok(evaluate(&predictions, &gt, &EvalConfig::default())?.errors)
}

/// The per-pixel mean of depth maps over their valid (`> 0`) values, accumulated one map at
/// a time (in f64, in the order the maps are added).
#[derive(Debug, Clone, Default)]
pub struct PixelMean {
    sum: Vec<f64>,
    count: Vec<u32>,
}

impl PixelMean {
    /// Adds one map.
    ///
    /// # Panics
    /// If `depth` has another length than the maps added before.
    pub fn add(&mut self, depth: &[f32]) {
        if self.sum.is_empty() {
            self.sum = vec![0.0; depth.len()];
            self.count = vec![0; depth.len()];
        }
        assert_eq!(depth.len(), self.sum.len(), "PixelMean::add: maps of differing size");
        for (p, &d) in depth.iter().enumerate().filter(|(_, d)| **d > 0.0) {
            self.sum[p] += d as f64;
            self.count[p] += 1;
        }
    }

    /// Per pixel, the mean of its valid values; a pixel without any gets the mean of all
    /// valid values. `None` when no map had a valid value.
    pub fn finish(&self) -> Option<Vec<f32>> {
        let total: f64 = self.sum.iter().sum();
        let hits: u64 = self.count.iter().map(|&c| c as u64).sum();
        if hits == 0 {
            return None;
        }
        let fallback = total / hits as f64;
        Some(
            self.sum
                .iter()
                .zip(&self.count)
                .map(|(s, &c)| if c > 0 { s / c as f64 } else { fallback } as f32)
                .collect(),
        )
    }
}

/// The true-depth ratio across a 4-neighbour above which a pixel is at a depth edge.
pub const EDGE_RATIO: f32 = 1.1;

/// The errors of `predictions` on moving objects and near depth edges of the `test` images,
/// each image's prediction scaled by its own median ratio over all its valid pixels, as the
/// evaluation scores it; `None` for data without the synthetic truth (no moving masks).
///
/// # Errors
/// Unreadable ground truth, or masks and depth maps at another size than the LiDAR ground
/// truth.
pub fn truth_regions(
    test: &KittiDataset,
    predictions: &Predictions,
) -> Result<Option<TruthRegions>> {
    let config = EvalConfig::default();
    let (mut gt_all, mut pred_all, mut valid_all, mut moving_all, mut edges_all) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut exposure_all, mut still_all) = (Vec::new(), Vec::new());
    for (i, disp) in predictions.disparity.iter().enumerate() {
        // Real KITTI has no moving masks: no truth diagnostics. A mask that exists but does
        // not read is an error like any other damaged file.
        let entry = &test.entries()[i];
        let mask_path =
            layout::moving_mask_path(test.root(), &entry.folder, entry.frame, entry.side);
        if !mask_path.is_file() {
            return Ok(None);
        }
        let (moving, (mw, mh)) = test.moving_mask(i)?;
        let gt = test.ground_truth(i, GroundTruthSource::Velodyne)?;
        let dense = test.ground_truth(i, GroundTruthSource::DensePng)?;
        let (h, w) = (gt.height as usize, gt.width as usize);
        if (dense.height, dense.width) != (gt.height, gt.width) {
            return Err(Error::invalid(
                test.split_file().display().to_string(),
                format!(
                    "image {i}: expected the dense depth ({}x{}) at the ground truth's {w}x{h}",
                    dense.width, dense.height
                ),
            ));
        }
        // The mask is stored at the RGB resolution (the ground truth at twice it): nearest.
        let (mw, mh) = (mw as usize, mh as usize);
        let moving: Vec<bool> =
            (0..h * w).map(|p| moving[((p / w) * mh / h) * mw + (p % w) * mw / w]).collect();
        let disp = resize_bilinear(&disp.data, (disp.shape[0], disp.shape[1]), (h, w));
        let valid = eval_mask(&gt.data, h, w, config.crop, config.min_depth, config.max_depth);
        let (g, p) = valid_pairs(&valid, &gt.data, &disp);
        if g.is_empty() {
            continue;
        }
        let (ratio, _) = median_scaling(&g, &p, config.min_depth, config.max_depth);
        let depth: Vec<f32> = disp.iter().map(|d| 1.0 / d).collect();
        pred_all.extend(scale_and_clamp(&depth, ratio, config.min_depth, config.max_depth));
        gt_all.extend(gt.data.iter().map(|&g| if g > 0.0 { g } else { 1.0 }));
        valid_all.extend(valid);
        moving_all.extend(moving);
        edges_all.extend(depth_edges(&dense.data, h, w, EDGE_RATIO));
        let class = test_frame_class(test, i)?;
        exposure_all.extend(std::iter::repeat_n(class.exposure_change, h * w));
        still_all.extend(std::iter::repeat_n(class.camera_still, h * w));
    }
    if gt_all.is_empty() {
        return Ok(None);
    }
    Ok(Some(TruthRegions {
        moving: region_errors(&gt_all, &pred_all, &valid_all, &moving_all),
        depth_edges: region_errors(&gt_all, &pred_all, &valid_all, &edges_all),
        exposure_change: Some(region_errors(&gt_all, &pred_all, &valid_all, &exposure_all)),
        camera_still: Some(region_errors(&gt_all, &pred_all, &valid_all, &still_all)),
    }))
}

/// The classes of test image `i`'s target frame, from its drive's pose and exposure files.
///
/// # Errors
/// An unreadable or damaged file; a synthetic drive without them, or a frame without both
/// neighbours in them.
fn test_frame_class(test: &KittiDataset, i: usize) -> Result<FrameClass> {
    let entry = &test.entries()[i];
    let positions = read_camera_positions(test.root(), &entry.folder)?;
    let exposures = read_exposure(test.root(), &entry.folder)?;
    let missing = || {
        Error::invalid(
            test.split_file().display().to_string(),
            format!(
                "image {i} ({} frame {}): expected the drive's poses_02.txt and exposure_02.txt \
                 with both neighbours of the frame (a drive with moving masks is synthetic), \
                 found them missing or too short",
                entry.folder, entry.frame
            ),
        )
    };
    let (Some(positions), Some(exposures)) = (positions, exposures) else { return Err(missing()) };
    frame_class(&positions, &exposures, entry.frame as usize).ok_or_else(missing)
}
