//! A row's loss resolved once into one typed value per paper axis: the [`LossPlan`] that the
//! networks ([`crate::train::model::Model::new`]), the forward pass
//! ([`crate::train::step::forward`]) and the loss ([`crate::train::loss::loss`]) read. Nothing
//! after resolution reads the row's raw switches.

use crate::diagnostics::DepthBounds;
use crate::experiment::{ExperimentRow, Occlusion, Representation};
use crate::nn::pose::BRIGHTNESS_SCALE;
use crate::nn::{BrightnessHead, DepthHead, UncertaintyChannel};
use crate::ops::depth_repr::{DEFAULT_MAX_DEPTH, DEFAULT_MIN_DEPTH};
use crate::ops::geometry::CornerAlignment;
use crate::train::loss_constants::{MotionConfig, SIGMA_OFFSET, SIGMA_SCALE, UncertaintyConfig};

/// Depth bounds `(min, max)` in the harness's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthRange {
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// The scaled-disparity bounds (monodepth2's 0.1 and 100), also the clamp of plain disparity.
pub const DEFAULT_DEPTH_RANGE: DepthRange =
    DepthRange { min: DEFAULT_MIN_DEPTH, max: DEFAULT_MAX_DEPTH };

/// How the decoder's output becomes depth (paper section 3.1, Repr).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DepthRepresentation {
    /// R rows: `1 / sigmoid`, the sigmoid clamped to `[1/max, 1/min]` when `clamp` is set
    /// (harness choice: the scaled-disparity bounds; DIFFERENCE(disparity-sigmoid-clamped)).
    Disparity {
        /// The depth bounds of the clamp, or `None`: unclamped.
        clamp: Option<DepthRange>,
    },
    /// S rows: monodepth2's sigmoid scaled to disparity in `[1/max, 1/min]`.
    ScaledDisparity {
        /// The bounds.
        range: DepthRange,
    },
    /// L, M, D, C rows: `softplus(x)`, clamped to the range when `clamp` is set.
    Softplus {
        /// The depth bounds of the clamp, or `None`: used as predicted
        /// (DIFFERENCE(softplus-unclamped)).
        clamp: Option<DepthRange>,
    },
}

impl DepthRepresentation {
    /// The paper's name of the representation.
    pub fn kind(&self) -> Representation {
        match self {
            DepthRepresentation::Disparity { .. } => Representation::Disparity,
            DepthRepresentation::ScaledDisparity { .. } => Representation::ScaledDisparity,
            DepthRepresentation::Softplus { .. } => Representation::Softplus,
        }
    }

    /// The depths this representation can output: plain disparity `1 / sigmoid` is at least
    /// 1 (its clamp, when set, narrows that), scaled disparity lies in its range, softplus is
    /// unbounded unless clamped.
    pub fn bounds(&self) -> DepthBounds {
        let range =
            |r: &DepthRange| DepthBounds { floor: Some(r.min as f32), ceiling: Some(r.max as f32) };
        match self {
            DepthRepresentation::Disparity { clamp: None } => {
                DepthBounds { floor: Some(1.0), ceiling: None }
            }
            DepthRepresentation::Disparity { clamp: Some(r) } => {
                DepthBounds { floor: Some((r.min as f32).max(1.0)), ceiling: Some(r.max as f32) }
            }
            DepthRepresentation::ScaledDisparity { range: r } => range(r),
            DepthRepresentation::Softplus { clamp: Some(r) } => range(r),
            DepthRepresentation::Softplus { clamp: None } => {
                DepthBounds { floor: None, ceiling: None }
            }
        }
    }

    /// The decoder's output activation this representation reads.
    pub fn depth_head(&self) -> DepthHead {
        match self {
            DepthRepresentation::Softplus { .. } => DepthHead::Raw,
            DepthRepresentation::Disparity { .. } | DepthRepresentation::ScaledDisparity { .. } => {
                DepthHead::Sigmoid
            }
        }
    }
}

/// The per-pixel photometric error of a warped source (paper section 3.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PhotometricTerm {
    /// `ssim_weight (1 - SSIM) / 2 + (1 - ssim_weight) L1`.
    SsimAndL1 {
        /// 0.85.
        ssim_weight: f64,
    },
    /// The depth-error weighted SSIM in place of SSIM (DW-SSIM rows).
    DepthWeightedSsim {
        /// 0.85.
        ssim_weight: f64,
        /// 9e-6.
        c2: f64,
        /// 0.01.
        epsilon: f64,
    },
}

impl PhotometricTerm {
    /// The SSIM weight of either form.
    pub fn ssim_weight(&self) -> f64 {
        match *self {
            PhotometricTerm::SsimAndL1 { ssim_weight }
            | PhotometricTerm::DepthWeightedSsim { ssim_weight, .. } => ssim_weight,
        }
    }
}

/// The brightness transform `I' = a I + b` of the source (paper section 3.2, aI + b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BrightnessTerm {
    /// No transform.
    Off,
    /// The pose net's affine pair `a = exp(scale x)`, `b = scale tanh(y)` applied to the
    /// warped source, with the regulariser `weight * sum_f (a_f - 1)^2 + b_f^2` inside the
    /// smoothness weight (D3VO: 1e-2; DIFFERENCE(brightness-exp-tanh)).
    Affine {
        /// The regulariser's weight.
        weight: f64,
        /// The scale inside `exp` and before `tanh`: the bound of `|b|`
        /// ([`crate::nn::pose::BRIGHTNESS_SCALE`], 0.01, except on the mini profile:
        /// DIFFERENCE(brightness-range-mini)).
        scale: f64,
    },
}

/// How the per-source errors become one error per pixel (paper section 3.3, Occ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OcclusionHandling {
    /// The mean over the sources.
    Average,
    /// MR: the per-pixel minimum.
    MinReprojection,
    /// DC: the mean over the sources the depth-consistency mask keeps.
    DepthConsistency,
    /// M+D: the minimum after adding `penalty` to the sources the mask rejects.
    Both {
        /// Larger than any photometric error (10).
        penalty: f64,
    },
}

impl OcclusionHandling {
    /// Whether the depth-consistency mask is computed (DC, M+D).
    pub fn uses_depth_consistency(&self) -> bool {
        matches!(self, OcclusionHandling::DepthConsistency | OcclusionHandling::Both { .. })
    }

    /// The paper's name of the handling.
    pub fn kind(&self) -> Occlusion {
        match self {
            OcclusionHandling::Average => Occlusion::None,
            OcclusionHandling::MinReprojection => Occlusion::MinReprojection,
            OcclusionHandling::DepthConsistency => Occlusion::DepthConsistency,
            OcclusionHandling::Both { .. } => Occlusion::Both,
        }
    }
}

/// Auto-masking of pixels the unwarped sources explain (paper section 3.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AutoMasking {
    /// No auto-mask.
    Off,
    /// monodepth2's auto-mask, the identity errors tie-broken by `tie_noise_std * N(0, 1)`.
    On {
        /// 1e-5.
        tie_noise_std: f64,
    },
}

/// The heteroscedastic uncertainty (paper section 3.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UncertaintyTerm {
    /// No uncertainty channel.
    Off,
    /// `r / Sigma + ln Sigma` with `Sigma = scale sigmoid + offset` from the decoder
    /// (DIFFERENCE(uncertainty-sigma-affine)).
    On(UncertaintyConfig),
}

/// The motion map (paper section 3.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotionTerm {
    /// No motion net.
    Off,
    /// The motion net's residual translation field, ramped in, with its regularisers
    /// (DIFFERENCE(motion-map-residual)).
    On(MotionConfig),
}

/// The regularisers every row has or may have.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regularisers {
    /// Edge-aware smoothness weight before the `1 / 2^s` factor (1e-3).
    pub smoothness_weight: f64,
    /// Weight of the inverse depth variance (1e-6 for disparity and softplus; `None`: off).
    pub variance_weight: Option<f64>,
}

/// A row's loss, one typed value per paper axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossPlan {
    /// Output scales (monodepth2: 4), each upsampled to full resolution.
    pub scales: usize,
    /// Repr.
    pub representation: DepthRepresentation,
    /// SSIM + L1 or DW-SSIM.
    pub photometric: PhotometricTerm,
    /// aI + b.
    pub brightness: BrightnessTerm,
    /// Occ.
    pub occlusion: OcclusionHandling,
    /// Auto-masking.
    pub auto_mask: AutoMasking,
    /// Uncertainty.
    pub uncertainty: UncertaintyTerm,
    /// Motion map.
    pub motion: MotionTerm,
    /// Smoothness and depth variance.
    pub regularisers: Regularisers,
    /// Grid-sampling convention of the warp.
    pub alignment: CornerAlignment,
}

/// The loss constants that a profile decides: the paper's values except where the mini
/// profile's data and budget need others ([`crate::train::config::TrainConfig::resolve`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossConstants {
    /// The motion map's `(start_step, full_step)`.
    pub motion_window: (u64, u64),
    /// The brightness transform's scale ([`BrightnessTerm::Affine`]).
    pub brightness_scale: f64,
    /// The uncertainty's `Sigma = scale sigmoid + offset`.
    pub uncertainty: UncertaintyConfig,
}

impl LossConstants {
    /// The paper's constants (the reference implementations' where the paper is silent) with
    /// the motion map switched on at `start_step` and full from `full_step`.
    pub fn paper(motion_window: (u64, u64)) -> LossConstants {
        LossConstants {
            motion_window,
            brightness_scale: BRIGHTNESS_SCALE,
            uncertainty: UncertaintyConfig { scale: SIGMA_SCALE, offset: SIGMA_OFFSET },
        }
    }
}

impl LossPlan {
    /// Whether the depth net must also predict the source frames' depth at `step`: depth
    /// consistency and DW-SSIM always need it, the motion net once its ramp has started.
    pub fn needs_source_depth(&self, step: u64) -> bool {
        self.occlusion.uses_depth_consistency()
            || matches!(self.photometric, PhotometricTerm::DepthWeightedSsim { .. })
            || self.motion_ramp(step) > 0.0
    }

    /// The motion map's ramp factor at `step` (0 without a motion map).
    pub fn motion_ramp(&self, step: u64) -> f64 {
        match self.motion {
            MotionTerm::On(schedule) => schedule.ramp(step),
            MotionTerm::Off => 0.0,
        }
    }

    /// The decoder's uncertainty channel the plan needs.
    pub fn uncertainty_channel(&self) -> UncertaintyChannel {
        match self.uncertainty {
            UncertaintyTerm::On(_) => UncertaintyChannel::Sigmoid,
            UncertaintyTerm::Off => UncertaintyChannel::Absent,
        }
    }

    /// The brightness transform's scale ([`BRIGHTNESS_SCALE`] without a transform: the
    /// pose net then has no head to scale).
    pub fn brightness_scale(&self) -> f64 {
        match self.brightness {
            BrightnessTerm::Affine { scale, .. } => scale,
            BrightnessTerm::Off => BRIGHTNESS_SCALE,
        }
    }

    /// The pose net's brightness head the plan needs.
    pub fn brightness_head(&self) -> BrightnessHead {
        match self.brightness {
            BrightnessTerm::Affine { .. } => BrightnessHead::Affine,
            BrightnessTerm::Off => BrightnessHead::Absent,
        }
    }

    /// The row's switches as the paper writes them (and `depth_encoder` as given): the
    /// inverse of [`crate::train::axes::resolve_plan`] for the switches.
    pub fn settings(&self, depth_encoder: crate::experiment::DepthEncoder) -> ExperimentRow {
        ExperimentRow {
            representation: self.representation.kind(),
            brightness_transform: matches!(self.brightness, BrightnessTerm::Affine { .. }),
            dw_ssim: matches!(self.photometric, PhotometricTerm::DepthWeightedSsim { .. }),
            occlusion: self.occlusion.kind(),
            auto_mask: matches!(self.auto_mask, AutoMasking::On { .. }),
            uncertainty: matches!(self.uncertainty, UncertaintyTerm::On(_)),
            motion_map: matches!(self.motion, MotionTerm::On(_)),
            depth_encoder,
        }
    }
}
