//! The `config.json` format of a run: the resolved [`TrainConfig`] as the paper's switches
//! (`settings`), the network heads and every constant of the loss (`loss`). This layout is
//! what every committed record holds, and the record layer ([`crate::record::state`]) compares
//! it parsed, against what this code resolves; the in-memory form keeps only the [`LossPlan`],
//! and reading a file checks that its switches, heads and constants agree with each other.

use serde::{Deserialize, Serialize};

use crate::backend::ComputeDevice;
use crate::experiment::{DepthEncoder, ExperimentRow, Occlusion, Representation};
use crate::nn::pose::BRIGHTNESS_SCALE;
use crate::nn::{BrightnessHead, DepthHead, EncoderKind, UncertaintyChannel};
use crate::ops::geometry::CornerAlignment;
use crate::train::config::{
    DataConfig, EncoderInit, OptimizerConfig, PoseInit, TrainConfig, TrainProfile, TrainingSignal,
    encoder_kind,
};
use crate::train::loss_constants::{MotionConfig, OCCLUDED_PENALTY, UncertaintyConfig};
use crate::train::plan::{
    AutoMasking, BrightnessTerm, DEFAULT_DEPTH_RANGE, DepthRange, DepthRepresentation, LossPlan,
    MotionTerm, OcclusionHandling, PhotometricTerm, Regularisers, UncertaintyTerm,
};

/// Every constant of the loss, as `config.json` writes them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LossConfig {
    /// Output scales (monodepth2: 4), each upsampled to full resolution.
    pub scales: usize,
    /// Weight of the SSIM (or DW-SSIM) term; L1 gets `1 - ssim_weight` (0.85).
    pub ssim_weight: f64,
    /// Edge-aware smoothness weight before the `1 / 2^s` factor (1e-3).
    pub smoothness_weight: f64,
    /// Scaled-disparity bounds (0.1, 100); the same values on the other rows.
    pub min_depth: f64,
    /// Scaled-disparity bounds (0.1, 100); the same values on the other rows.
    pub max_depth: f64,
    /// Depth bounds `(min, max)` of plain disparity's or softplus's clamp
    /// ([`DepthRepresentation`]); `None` for scaled disparity.
    pub depth_clamp: Option<(f64, f64)>,
    /// Weight of the inverse depth variance; `None`: off.
    pub variance_weight: Option<f64>,
    /// Weight of `sum_f (a_f - 1)^2 + b_f^2` inside the smoothness weight; `None`: off.
    pub brightness_weight: Option<f64>,
    /// The brightness transform's scale when it is not [`BRIGHTNESS_SCALE`] (the mini
    /// profile's); left out otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brightness_scale: Option<f64>,
    /// Depth-error weighted SSIM constants `(c2, weight_epsilon)`; `None`: SSIM.
    pub dw_ssim: Option<(f64, f64)>,
    /// Uncertainty form; `None`: off.
    pub uncertainty: Option<UncertaintyConfig>,
    /// Std of the auto-mask tie noise; `None`: no auto-mask.
    pub auto_mask_noise: Option<f64>,
    /// Added to the error of a source the depth-consistency mask rejects (M+D rows; the same
    /// value on the other rows).
    pub occluded_penalty: f64,
    /// Motion map; `None`: off.
    pub motion: Option<MotionConfig>,
    /// Grid-sampling convention of the warp.
    pub alignment: CornerAlignment,
}

/// `config.json`: see the fields of [`TrainConfig`]; `settings`, the three heads and `loss`
/// together hold its [`LossPlan`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    row: String,
    settings: ExperimentRow,
    profile: TrainProfile,
    seed: u64,
    data: DataConfig,
    resolution: (u32, u32),
    batch_size: usize,
    steps: u64,
    checkpoint_every: u64,
    eval_batch_size: usize,
    depth_pngs: usize,
    encoder: EncoderKind,
    #[serde(default, skip_serializing_if = "EncoderInit::is_seeded")]
    encoder_init: EncoderInit,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    efficientnet_bn_momentum: Option<f64>,
    depth_head: DepthHead,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    depth_head_start: Option<f64>,
    uncertainty_channel: UncertaintyChannel,
    brightness_head: BrightnessHead,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    translation_scale: Option<f64>,
    pose_init: PoseInit,
    optimizer: OptimizerConfig,
    loss: LossConfig,
    #[serde(default, skip_serializing_if = "TrainingSignal::is_self_supervised")]
    signal: TrainingSignal,
    #[serde(default, skip_serializing_if = "ComputeDevice::is_cpu")]
    device: ComputeDevice,
}

/// The experiment row's encoder name of a network variant (the inverse of [`encoder_kind`]).
fn depth_encoder_of(kind: EncoderKind) -> DepthEncoder {
    use DepthEncoder as D;
    [
        D::Resnet18,
        D::Resnet50,
        D::Resnet101,
        D::Deresnet18,
        D::Deresnet50,
        D::Deresnet101,
        D::EfficientnetB0,
        D::EfficientnetB1,
        D::EfficientnetB2,
        D::EfficientnetB4,
    ]
    .into_iter()
    .find(|&d| encoder_kind(d) == kind)
    .expect("every encoder variant is a row's encoder")
}

fn range_pair(range: DepthRange) -> (f64, f64) {
    (range.min, range.max)
}

fn pair_range((min, max): (f64, f64)) -> DepthRange {
    DepthRange { min, max }
}

impl From<TrainConfig> for ConfigFile {
    fn from(c: TrainConfig) -> ConfigFile {
        let plan = c.plan;
        let (range, depth_clamp) = representation_to_file(plan.representation);
        let (brightness_weight, brightness_scale) = brightness_to_file(plan.brightness);
        let loss = LossConfig {
            scales: plan.scales,
            ssim_weight: plan.photometric.ssim_weight(),
            smoothness_weight: plan.regularisers.smoothness_weight,
            min_depth: range.min,
            max_depth: range.max,
            depth_clamp,
            variance_weight: plan.regularisers.variance_weight,
            brightness_weight,
            brightness_scale,
            dw_ssim: photometric_to_file(plan.photometric),
            uncertainty: match plan.uncertainty {
                UncertaintyTerm::On(form) => Some(form),
                UncertaintyTerm::Off => None,
            },
            auto_mask_noise: match plan.auto_mask {
                AutoMasking::On { tie_noise_std } => Some(tie_noise_std),
                AutoMasking::Off => None,
            },
            occluded_penalty: occlusion_to_file(plan.occlusion),
            motion: match plan.motion {
                MotionTerm::On(schedule) => Some(schedule),
                MotionTerm::Off => None,
            },
            alignment: plan.alignment,
        };
        ConfigFile {
            settings: plan.settings(depth_encoder_of(c.encoder)),
            depth_head: plan.representation.depth_head(),
            uncertainty_channel: plan.uncertainty_channel(),
            brightness_head: plan.brightness_head(),
            loss,
            row: c.row,
            profile: c.profile,
            seed: c.seed,
            data: c.data,
            resolution: c.resolution,
            batch_size: c.batch_size,
            steps: c.steps,
            checkpoint_every: c.checkpoint_every,
            eval_batch_size: c.eval_batch_size,
            depth_pngs: c.depth_pngs,
            encoder: c.encoder,
            encoder_init: c.encoder_init,
            efficientnet_bn_momentum: c.efficientnet_bn_momentum,
            depth_head_start: c.depth_head_start,
            translation_scale: c.translation_scale,
            pose_init: c.pose_init,
            optimizer: c.optimizer,
            signal: c.signal,
            device: c.device,
        }
    }
}

// Each axis of the loss as `config.json` spells it, its writer beside its reader: the switch
// in `settings` (written by `LossPlan::settings`) and the constants in `loss`.

/// Representation: `loss.min_depth`/`max_depth` (scaled disparity's range) and
/// `loss.depth_clamp` (plain disparity's and softplus's clamp).
fn representation_to_file(r: DepthRepresentation) -> (DepthRange, Option<(f64, f64)>) {
    match r {
        DepthRepresentation::ScaledDisparity { range } => (range, None),
        DepthRepresentation::Disparity { clamp } | DepthRepresentation::Softplus { clamp } => {
            (DEFAULT_DEPTH_RANGE, clamp.map(range_pair))
        }
    }
}

fn representation_from_file(
    representation: Representation,
    l: &LossConfig,
) -> Result<DepthRepresentation, String> {
    Ok(match (representation, l.depth_clamp) {
        (Representation::Disparity, clamp) => {
            DepthRepresentation::Disparity { clamp: clamp.map(pair_range) }
        }
        (Representation::Softplus, clamp) => {
            DepthRepresentation::Softplus { clamp: clamp.map(pair_range) }
        }
        (Representation::ScaledDisparity, None) => DepthRepresentation::ScaledDisparity {
            range: DepthRange { min: l.min_depth, max: l.max_depth },
        },
        (Representation::ScaledDisparity, Some(_)) => {
            return Err("scaled disparity is bounded by construction: expected \
                        `loss.depth_clamp` null, found a value"
                .into());
        }
    })
}

/// Photometric term: `settings.dw_ssim` and `loss.dw_ssim` (`(c2, epsilon)`), with
/// `loss.ssim_weight`.
fn photometric_to_file(p: PhotometricTerm) -> Option<(f64, f64)> {
    match p {
        PhotometricTerm::DepthWeightedSsim { c2, epsilon, .. } => Some((c2, epsilon)),
        PhotometricTerm::SsimAndL1 { .. } => None,
    }
}

fn photometric_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<PhotometricTerm, String> {
    Ok(match paired(s.dw_ssim, l.dw_ssim, "dw_ssim", "dw_ssim")? {
        Some((c2, epsilon)) => {
            PhotometricTerm::DepthWeightedSsim { ssim_weight: l.ssim_weight, c2, epsilon }
        }
        None => PhotometricTerm::SsimAndL1 { ssim_weight: l.ssim_weight },
    })
}

/// Brightness transform: `settings.brightness_transform`, `loss.brightness_weight`, and
/// `loss.brightness_scale` when it is not [`BRIGHTNESS_SCALE`].
fn brightness_to_file(b: BrightnessTerm) -> (Option<f64>, Option<f64>) {
    match b {
        BrightnessTerm::Affine { weight, scale } => {
            (Some(weight), Some(scale).filter(|&scale| scale != BRIGHTNESS_SCALE))
        }
        BrightnessTerm::Off => (None, None),
    }
}

fn brightness_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<BrightnessTerm, String> {
    let weight = paired(
        s.brightness_transform,
        l.brightness_weight,
        "brightness_weight",
        "brightness_transform",
    )?;
    Ok(match weight {
        Some(weight) => {
            BrightnessTerm::Affine { weight, scale: l.brightness_scale.unwrap_or(BRIGHTNESS_SCALE) }
        }
        None if l.brightness_scale.is_some() => {
            return Err("`loss.brightness_scale` without a brightness transform: expected \
                        it null, found a value"
                .into());
        }
        None => BrightnessTerm::Off,
    })
}

/// Occlusion: `settings.occlusion` and `loss.occluded_penalty` (M+D's; the same value on the
/// other rows).
fn occlusion_to_file(o: OcclusionHandling) -> f64 {
    match o {
        OcclusionHandling::Both { penalty } => penalty,
        _ => OCCLUDED_PENALTY,
    }
}

fn occlusion_from_file(occlusion: Occlusion, l: &LossConfig) -> OcclusionHandling {
    match occlusion {
        Occlusion::None => OcclusionHandling::Average,
        Occlusion::MinReprojection => OcclusionHandling::MinReprojection,
        Occlusion::DepthConsistency => OcclusionHandling::DepthConsistency,
        Occlusion::Both => OcclusionHandling::Both { penalty: l.occluded_penalty },
    }
}

/// The whole plan from `settings` and `loss`: each axis's reader, and the switches whose
/// constants are one optional field each (auto-mask, uncertainty, motion map).
fn plan_from_file(s: &ExperimentRow, l: &LossConfig) -> Result<LossPlan, String> {
    // The axes are read in a fixed order (representation, photometric, brightness, occlusion,
    // auto-mask, uncertainty, motion): a file with several disagreements names the first.
    let representation = representation_from_file(s.representation, l)?;
    let photometric = photometric_from_file(s, l)?;
    let brightness = brightness_from_file(s, l)?;
    let occlusion = occlusion_from_file(s.occlusion, l);
    let auto_mask = match paired(s.auto_mask, l.auto_mask_noise, "auto_mask_noise", "auto_mask")? {
        Some(tie_noise_std) => AutoMasking::On { tie_noise_std },
        None => AutoMasking::Off,
    };
    let uncertainty = match paired(s.uncertainty, l.uncertainty, "uncertainty", "uncertainty")? {
        Some(form) => UncertaintyTerm::On(form),
        None => UncertaintyTerm::Off,
    };
    let motion = match paired(s.motion_map, l.motion, "motion", "motion_map")? {
        Some(schedule) => MotionTerm::On(schedule),
        None => MotionTerm::Off,
    };
    Ok(LossPlan {
        scales: l.scales,
        representation,
        photometric,
        brightness,
        occlusion,
        auto_mask,
        uncertainty,
        motion,
        regularisers: Regularisers {
            smoothness_weight: l.smoothness_weight,
            variance_weight: l.variance_weight,
        },
        alignment: l.alignment,
    })
}

/// Both `Some` or both `None`: a switch and its constants.
fn paired<T>(switch: bool, value: Option<T>, field: &str, name: &str) -> Result<Option<T>, String> {
    match (switch, value) {
        (true, Some(v)) => Ok(Some(v)),
        (false, None) => Ok(None),
        (true, None) => {
            Err(format!("`settings.{name}` is true: expected `loss.{field}` set, found null"))
        }
        (false, Some(_)) => {
            Err(format!("`settings.{name}` is false: expected `loss.{field}` null, found a value"))
        }
    }
}

impl Serialize for TrainConfig {
    /// As its [`ConfigFile`].
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        ConfigFile::from(self.clone()).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for TrainConfig {
    /// From a [`ConfigFile`] whose parts agree with each other ([`TryFrom`]).
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let file = ConfigFile::deserialize(deserializer)?;
        TrainConfig::try_from(file).map_err(serde::de::Error::custom)
    }
}

/// The parts of `f` beside the loss agree with its settings and plan: the encoder, the heads
/// the plan needs, the depth head's start, the translation scale, the warm-up starts.
fn check_file(f: &ConfigFile, plan: &LossPlan) -> Result<(), String> {
    if f.settings.depth_encoder != depth_encoder_of(f.encoder) {
        return Err(format!(
            "expected `settings.depth_encoder` to name `encoder` ({:?}), found {:?}",
            f.encoder, f.settings.depth_encoder
        ));
    }
    let heads = (f.depth_head, f.uncertainty_channel, f.brightness_head);
    let needed =
        (plan.representation.depth_head(), plan.uncertainty_channel(), plan.brightness_head());
    if heads != needed {
        return Err(format!(
            "expected the heads the settings need {needed:?} \
             (depth_head, uncertainty_channel, brightness_head), found {heads:?}"
        ));
    }
    if let Some(start) = f.depth_head_start
        && (f.depth_head != DepthHead::Sigmoid || !(start > 0.0 && start < 1.0))
    {
        return Err(format!(
            "expected `depth_head_start` in (0, 1) with a Sigmoid depth head, found \
             {start} with {:?}",
            f.depth_head
        ));
    }
    if let Some(factor) = f.translation_scale
        && !(factor.is_finite() && factor > 0.0)
    {
        return Err(format!("expected a finite positive `translation_scale`, found {factor}"));
    }
    if f.encoder_init == EncoderInit::WarmUp && !matches!(f.pose_init, PoseInit::WarmUp { .. }) {
        return Err(format!(
            "expected `pose_init` to name the warm-up that `encoder_init` \"warm_up\" starts \
             the depth encoder from, found {:?}",
            f.pose_init
        ));
    }
    Ok(())
}

impl TryFrom<ConfigFile> for TrainConfig {
    type Error = String;

    fn try_from(f: ConfigFile) -> Result<TrainConfig, String> {
        let plan = plan_from_file(&f.settings, &f.loss)?;
        check_file(&f, &plan)?;
        Ok(TrainConfig {
            row: f.row,
            profile: f.profile,
            seed: f.seed,
            data: f.data,
            resolution: f.resolution,
            batch_size: f.batch_size,
            steps: f.steps,
            checkpoint_every: f.checkpoint_every,
            eval_batch_size: f.eval_batch_size,
            depth_pngs: f.depth_pngs,
            encoder: f.encoder,
            encoder_init: f.encoder_init,
            efficientnet_bn_momentum: f.efficientnet_bn_momentum,
            depth_head_start: f.depth_head_start,
            translation_scale: f.translation_scale,
            pose_init: f.pose_init,
            optimizer: f.optimizer,
            plan,
            signal: f.signal,
            device: f.device,
        })
    }
}
