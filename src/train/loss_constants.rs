//! The loss's constants that the paper's rows share, and the parametrised forms of its
//! uncertainty and motion terms: read by the row's plan ([`crate::train::plan`]), the
//! configuration ([`crate::train::config`]) and its file ([`crate::train::config_file`]).

use serde::{Deserialize, Serialize};

/// The motion map's schedule and regulariser weights.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionConfig {
    /// The residual field is multiplied by 0 up to this step (the motion net is not run).
    pub start_step: u64,
    /// ... and by 1 from this step on; linear in between (DML's burn-in ramp).
    pub full_step: u64,
    /// Weight of the L1/2 sparsity of the normalised residual field (paper eq. 9).
    pub sparsity_weight: f64,
    /// Weight of the group smoothness of the normalised residual field.
    pub smoothness_weight: f64,
}

impl MotionConfig {
    /// The ramp factor at `step`: `clamp((step - start) / (full - start), 0, 1)`.
    pub fn ramp(&self, step: u64) -> f64 {
        if step <= self.start_step {
            0.0
        } else if step >= self.full_step {
            1.0
        } else {
            (step - self.start_step) as f64 / (self.full_step - self.start_step) as f64
        }
    }
}

/// The uncertainty map's form: `Sigma = scale * sigmoid + offset`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintyConfig {
    /// 10 (D3VO re-implementation).
    pub scale: f64,
    /// 0.1: keeps `log Sigma` bounded below.
    pub offset: f64,
}

/// `Sigma = 10 sigmoid + offset` (D3VO re-implementation).
pub const SIGMA_SCALE: f64 = 10.0;
/// The floor of `Sigma`, 0.1, which keeps `ln Sigma` bounded below (D3VO re-implementation).
pub const SIGMA_OFFSET: f64 = 0.1;
/// Harness choice: DML's effective motion weights (2 x 0.2 drift, 2 x 1.0 smoothing) scaled
/// by 1/5, the ratio of monodepth2's photometric coefficient (1) to DML's (3 + 2)
/// (DIFFERENCE(motion-map-residual)).
pub const MOTION_SPARSITY_WEIGHT: f64 = 0.08;
/// See [`MOTION_SPARSITY_WEIGHT`].
pub const MOTION_SMOOTHNESS_WEIGHT: f64 = 0.4;
/// Larger than any photometric error (they lie in [0, 1] for images in [0, 1]).
pub const OCCLUDED_PENALTY: f64 = 10.0;
