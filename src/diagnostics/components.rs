//! The record of what a row's components did on the test drives (`diagnostics.json`'s
//! `components`): the brightness transform against the rendered exposure, the uncertainty
//! map against its floor, the motion map on moving and static pixels. The measurement runs
//! the trained networks ([`crate::train::components`]); these are its plain values.

use serde::{Deserialize, Serialize};

use crate::diagnostics::MaskAgreement;

/// What each component of a row did on the test drives (absent: the row has no such
/// component).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentActivity {
    /// The affine brightness transform.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brightness: Option<BrightnessActivity>,
    /// The uncertainty map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<UncertaintyActivity>,
    /// The motion map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionActivity>,
}

/// The brightness head's predictions against the rendered exposure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrightnessActivity {
    /// Frame pairs (target, next) measured.
    pub pairs: usize,
    /// The bound of `|b|`.
    pub bias_bound: f64,
    /// Share of pairs whose `|b|` is within 5% of the bound.
    pub bias_bound_share: f64,
    /// Mean `|b|` predicted.
    pub predicted_bias_mean_abs: f64,
    /// Mean `|ln a|` predicted.
    pub predicted_gain_mean_abs_log: f64,
    /// Mean `|b*|` of the true transforms (`None`: no exposure truth, real KITTI).
    pub true_bias_mean_abs: Option<f64>,
    /// Mean `|ln a*|` of the true transforms.
    pub true_gain_mean_abs_log: Option<f64>,
    /// Pearson correlation of `b` with `b*` (`None` without truth or when either is constant).
    pub bias_correlation: Option<f64>,
}

/// The uncertainty map against its floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintyActivity {
    /// The floor of `Sigma` (the form's offset).
    pub floor: f64,
    /// Share of target pixels whose `Sigma` is within 5% of the floor.
    pub floor_share: f64,
    /// Median `Sigma`.
    pub median_sigma: f64,
}

/// The motion map on moving and static pixels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionActivity {
    /// Share of the run's optimiser steps in which the map was on (ramp above 0).
    pub active_step_share: f64,
    /// Mean length of the residual translation on moving-object pixels (`None`: no masks).
    pub moving_mean: Option<f64>,
    /// ... on static pixels (all pixels when there are no masks).
    pub static_mean: f64,
    /// Mean length of the pose net's camera translation, for scale.
    pub camera_translation_mean: f64,
    /// The map as a mask against the moving mask: a pixel is predicted moving when its
    /// residual translation is longer than [`MOTION_MASK_SHARE`] of the mean camera
    /// translation (`None`: no masks; absent in runs recorded before it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agreement: Option<MaskAgreement>,
}

/// The share of the mean camera translation above which the motion map calls a pixel
/// moving, for [`MotionActivity::agreement`]: a tenth of the camera's own motion.
pub const MOTION_MASK_SHARE: f64 = 0.1;
