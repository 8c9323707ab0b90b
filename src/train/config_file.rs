//! The `config.json` format of a run: the resolved [`TrainConfig`] as the paper's switches
//! (`settings`), the network heads and every constant of the loss (`loss`). This layout is
//! what every committed record holds, and the record layer ([`crate::record::state`]) compares
//! it parsed, against what this code resolves; the in-memory form keeps only the [`LossPlan`],
//! and reading a file checks that its switches, heads and constants agree with each other.

use serde::{Deserialize, Serialize};

use crate::backend::ComputeDevice;
use crate::experiment::{DepthEncoder, ExperimentRow};
use crate::nn::{BrightnessHead, DepthHead, EncoderKind, UncertaintyChannel};
use crate::train::axes::{LossConfig, plan_from_file, plan_to_file};
use crate::train::config::{
    DataConfig, EncoderInit, OptimizerConfig, PoseInit, TrainConfig, TrainProfile, TrainingSignal,
    encoder_kind,
};
use crate::train::plan::LossPlan;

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

impl From<TrainConfig> for ConfigFile {
    fn from(c: TrainConfig) -> ConfigFile {
        let plan = c.plan;
        let loss = plan_to_file(&plan);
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
