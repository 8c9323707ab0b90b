//! Evaluation of a trained run on the test split: predictions, the seven metrics with
//! per-image median scaling (src/eval.rs), the scale ratios, and the constant-depth baseline
//! (DIFFERENCE(run-evaluation)).

use std::path::Path;

use burn::tensor::{Device, Tensor};

use crate::data::kitti_format::encode_rgb_png;
use crate::data::loader::{AugmentMode, FrameSet, GroundTruthSource, KittiDataset, LoaderOptions};
use crate::data::preview::colour_map;
use crate::data::spec::Split;
use crate::data::split_files::SplitFiles;
use crate::determinism::checksum_f32;
use crate::error::Result;
use crate::eval::{EvalConfig, evaluate};
use crate::host::HostTensor;
use crate::record::RunMetrics;
use crate::train::config::TrainConfig;
use crate::train::model::Model;
use crate::train::step::representation_depth;

/// Test-set predictions as disparity maps `[H, W]` at the training resolution.
pub struct Predictions {
    /// One map per test image, in split order.
    pub disparity: Vec<HostTensor>,
}

impl Predictions {
    /// sha256 of all maps in order (shape `[N, H, W]`).
    pub fn checksum(&self) -> String {
        let (h, w) = match self.disparity.first() {
            Some(t) => (t.shape[0], t.shape[1]),
            None => (0, 0),
        };
        let data: Vec<f32> = self.disparity.iter().flat_map(|t| t.data.iter().copied()).collect();
        checksum_f32(&[self.disparity.len(), h, w], &data)
    }
}

/// The target frames of `split` (test, val) of the run's data at the training resolution.
///
/// # Errors
/// If the split or a frame is missing.
pub fn split_set(
    root: &Path,
    splits: &SplitFiles,
    config: &TrainConfig,
    split: Split,
) -> Result<KittiDataset> {
    let (width, height) = config.resolution;
    KittiDataset::open(
        root,
        splits.get(split),
        LoaderOptions { width, height, frames: FrameSet::Target, images: config.data.image_format },
    )
}

/// The test split of the run's data at the training resolution ([`split_set`]).
///
/// # Errors
/// If the split or a frame is missing.
pub fn test_set(root: &Path, splits: &SplitFiles, config: &TrainConfig) -> Result<KittiDataset> {
    split_set(root, splits, config, Split::Test)
}

/// Predicts every test image with `model` (put in validation mode by the caller).
///
/// # Errors
/// If an image cannot be read.
pub fn predict(
    model: &Model,
    config: &TrainConfig,
    test: &KittiDataset,
    device: &Device,
) -> Result<Predictions> {
    let mut disparity = Vec::with_capacity(test.len());
    let indices: Vec<usize> = (0..test.len()).collect();
    for chunk in indices.chunks(config.eval_batch_size) {
        let batch = test.batch(chunk, config.seed, 0, AugmentMode::Off, device)?;
        let out = model.depth(batch.color[0].clone())?;
        let depth: Tensor<4> =
            representation_depth(&config.plan.representation, out.depth[0].clone());
        let disp = HostTensor::from_tensor(depth.recip());
        let (h, w) = (disp.shape[2], disp.shape[3]);
        for i in 0..chunk.len() {
            let data = disp.data[i * h * w..(i + 1) * h * w].to_vec();
            disparity.push(HostTensor { shape: vec![h, w], data });
        }
    }
    Ok(Predictions { disparity })
}

/// Evaluates the predictions against the test set's LiDAR ground truth.
///
/// # Errors
/// If the ground truth cannot be read or an image has no valid pixel.
pub fn run_metrics(
    config: &TrainConfig,
    test: &KittiDataset,
    predictions: &Predictions,
) -> Result<RunMetrics> {
    let gt: Vec<HostTensor> = (0..test.len())
        .map(|i| {
            let map = test.ground_truth(i, GroundTruthSource::Velodyne)?;
            Ok(HostTensor { shape: vec![map.height as usize, map.width as usize], data: map.data })
        })
        .collect::<Result<_>>()?;
    let eval = EvalConfig::default();
    let report = evaluate(&predictions.disparity, &gt, &eval)?;
    let constant: Vec<HostTensor> = predictions
        .disparity
        .iter()
        .map(|t| HostTensor { shape: t.shape.clone(), data: vec![1.0; t.data.len()] })
        .collect();
    let baseline = evaluate(&constant, &gt, &eval)?;
    Ok(RunMetrics {
        row: config.row.clone(),
        profile: config.profile.name().to_string(),
        seed: config.seed,
        steps: config.steps,
        test_images: test.len(),
        metrics: report.errors,
        ratio_median: report.ratio_median,
        ratio_std: report.ratio_std,
        ratios: report.images.iter().map(|image| image.ratio).collect(),
        constant_depth_baseline: baseline.errors,
    })
}

/// A colour-mapped PNG of one predicted disparity map (normalised by its maximum).
///
/// # Errors
/// If PNG encoding fails.
pub fn depth_png(disparity: &HostTensor) -> Result<Vec<u8>> {
    let (h, w) = (disparity.shape[0], disparity.shape[1]);
    let max = disparity.data.iter().copied().fold(f32::MIN_POSITIVE, f32::max) as f64;
    let rgb: Vec<[u8; 3]> = disparity.data.iter().map(|&d| colour_map(d as f64 / max)).collect();
    encode_rgb_png(w as u32, h as u32, &rgb)
}
