//! The learning curve of a run: the model evaluated on the validation
//! split every `--curve-every` steps while it trains, one line per evaluation in
//! `curve.csv`, so that the mini budget can be chosen from data.
//!
//! An evaluation reads the model in validation mode and changes nothing the training reads:
//! a run with a curve trains bit for bit as the same run without one.

use std::path::Path;

use burn::tensor::Device;

use crate::data::loader::KittiDataset;
use crate::data::spec::Split;
use crate::data::split_files::SplitFiles;
use crate::diagnostics::{BOUND_TOLERANCE, Saturation, saturation};
use crate::error::Result;
use crate::record::CurvePoint;
use crate::train::config::TrainConfig;
use crate::train::evaluate::{Predictions, predict, run_metrics, split_set};
use crate::train::model::Model;

/// The validation split of the run's data at the training resolution.
///
/// # Errors
/// If the split file or a frame is missing.
pub fn validation_set(
    root: &Path,
    splits: &SplitFiles,
    config: &TrainConfig,
) -> Result<KittiDataset> {
    split_set(root, splits, config, Split::Val)
}

/// The saturation of a set of predictions against the run's representation.
pub fn predictions_saturation(config: &TrainConfig, predictions: &Predictions) -> Saturation {
    let depth: Vec<f32> =
        predictions.disparity.iter().flat_map(|d| d.data.iter().map(|v| 1.0 / v)).collect();
    saturation(&depth, config.plan.representation.bounds(), BOUND_TOLERANCE)
}

/// Evaluates `model` (in validation mode) on `validation` after `step` steps.
///
/// # Errors
/// If an image or its ground truth cannot be read.
pub fn curve_point(
    model: &Model,
    config: &TrainConfig,
    validation: &KittiDataset,
    step: u64,
    device: &Device,
) -> Result<CurvePoint> {
    let predictions = predict(model, config, validation, device)?;
    let metrics = run_metrics(config, validation, &predictions)?;
    let saturation = predictions_saturation(config, &predictions);
    Ok(CurvePoint {
        step,
        abs_rel: metrics.metrics.abs_rel,
        a1: metrics.metrics.a1,
        rmse: metrics.metrics.rmse,
        baseline_abs_rel: metrics.constant_depth_baseline.abs_rel,
        ratio_median: metrics.ratio_median,
        bound_share: saturation.bound_share,
        median_depth: saturation.median_depth,
    })
}
