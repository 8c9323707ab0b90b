//! `metrics.json`: a run's seven metrics on the test split, its scale ratios and the
//! constant-depth baseline. Deterministic (no times, no paths): `checksums.json` holds its
//! sha256.

use serde::{Deserialize, Serialize};

use crate::ops::metrics::DepthErrors;

/// What `metrics.json` holds (deterministic: no times, no paths).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunMetrics {
    /// The row id.
    pub row: String,
    /// The profile name.
    pub profile: String,
    /// The run seed.
    pub seed: u64,
    /// Optimiser steps trained.
    pub steps: u64,
    /// Test images evaluated.
    pub test_images: usize,
    /// The seven metrics (mean over test images).
    pub metrics: DepthErrors,
    /// Median of the per-image scale ratios (paper Fig. 4).
    pub ratio_median: f32,
    /// Std of ratio / median.
    pub ratio_std: f32,
    /// Per-image scale ratios.
    pub ratios: Vec<f32>,
    /// The constant-depth baseline on the same images (a constant prediction, which median
    /// scaling turns into each image's median ground truth).
    pub constant_depth_baseline: DepthErrors,
}
