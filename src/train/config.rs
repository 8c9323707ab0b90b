//! A row's resolved training configuration: every setting the loss, the networks, the data
//! and the optimiser use, derived from the row's settings and the profile. It is written to
//! `runs/<profile>/<row>/config.json` and pinned by a snapshot per row.

use serde::{Deserialize, Serialize};

use crate::backend::ComputeDevice;
use crate::data::layout::ImageFormat;
use crate::data::profile::{DEFAULT_SEED, Profile};
use crate::error::{Error, Result};
use crate::experiment::{DepthEncoder, Representation, TableRow};
use crate::nn::{EncoderConfig, EncoderKind};
use crate::record::{GroupStart, RunGroup};
use crate::train::loss_constants::{SIGMA_SCALE, UncertaintyConfig};
use crate::train::plan::{LossConstants, LossPlan, MotionTerm};

/// The default run seed (parameter initialisation, data order, augmentation, tie noise).
pub const DEFAULT_RUN_SEED: u64 = 2021;

/// How long and how large a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrainProfile {
    /// A few steps at the smallest valid resolution (64x64) on the smoke dataset: the tests.
    Smoke,
    /// The reproduction on the mini dataset (224x64, batch 4).
    Mini,
    /// The paper's settings (640x192, batch 12, 20 epochs) for real KITTI on a bigger machine.
    Full,
}

impl TrainProfile {
    /// Lower-case name (the `runs/<profile>/` folder).
    pub fn name(self) -> &'static str {
        match self {
            TrainProfile::Smoke => "smoke",
            TrainProfile::Mini => "mini",
            TrainProfile::Full => "full",
        }
    }
}

/// Where the training data comes from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataConfig {
    /// The synthetic preset generated when the data directory is missing (`None`: real KITTI,
    /// never generated).
    pub synthetic: Option<Profile>,
    /// The dataset seed of the synthetic preset.
    pub dataset_seed: u64,
    /// Stored RGB resolution `(width, height)` of the synthetic preset.
    pub stored_resolution: (u32, u32),
    /// How the RGB frames are stored (`--ext`; PNG unless a user converted KITTI to JPEG).
    #[serde(default, skip_serializing_if = "ImageFormat::is_png")]
    pub image_format: ImageFormat,
}

/// Adam and the learning-rate schedule (DIFFERENCE(adam-schedule)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizerConfig {
    /// Learning rate (paper: 1e-4).
    pub learning_rate: f64,
    /// Adam beta1, beta2 (paper: 0.9, 0.999).
    pub betas: (f32, f32),
    /// Adam epsilon (PyTorch's 1e-8; burn's default is 1e-5).
    pub epsilon: f32,
    /// From this step on the learning rate is multiplied by `lr_drop_factor`.
    pub lr_drop_step: Option<u64>,
    /// The drop factor (monodepth2: 0.1).
    pub lr_drop_factor: f64,
}

impl OptimizerConfig {
    /// The learning rate at `step`.
    pub fn learning_rate_at(&self, step: u64) -> f64 {
        match self.lr_drop_step {
            Some(drop) if step >= drop => self.learning_rate * self.lr_drop_factor,
            _ => self.learning_rate,
        }
    }
}

/// What a run learns from: the paper's self-supervision, or an oracle that replaces part of
/// it with the synthetic data's exact truth (the harness's reference
/// points, [`crate::train::supervision`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrainingSignal {
    /// The row's photometric loss with the networks' predictions (every paper row).
    #[default]
    SelfSupervised,
    /// The row's photometric loss with the exact camera motion (in metres) in place of the
    /// pose net's: the exact-pose oracle.
    ExactPoses,
    /// The depth network alone, trained on the true depth (mean absolute log error): the
    /// supervised oracle.
    SupervisedDepth,
}

impl TrainingSignal {
    /// The name used in folder names and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TrainingSignal::SelfSupervised => "self-supervised",
            TrainingSignal::ExactPoses => "exact-poses",
            TrainingSignal::SupervisedDepth => "supervised",
        }
    }

    /// Whether this is the paper's signal (`config.json` then leaves it out, as before the
    /// oracles existed).
    pub fn is_self_supervised(&self) -> bool {
        *self == TrainingSignal::SelfSupervised
    }
}

/// A state-dict file a network starts from ([`crate::train::pretrained`]): the path as the
/// user gave it and the sha256 of its bytes, checked again when the weights are loaded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightsFile {
    /// The path given on the command line.
    pub file: String,
    /// sha256 of the file's bytes (lower-case hex).
    pub sha256: String,
}

/// Where the depth encoder's weights start (the depth decoder always starts from the seed).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum EncoderInit {
    /// The seeded random initialisation of [`crate::train::model::Model::new`] (every paper
    /// row on the mini profile: no ImageNet weights can be downloaded here).
    #[default]
    Seeded,
    /// The depth encoder of the shared warm-up the pose net starts from
    /// ([`PoseInit::WarmUp`]): the warm-up row trained with this row's encoder from scratch
    /// for its steps under the same profile and seed ([`crate::train::warmup`]). The mini
    /// profile's stand-in for the ImageNet weights the paper's depth encoders start from
    /// (DIFFERENCE(encoder-warmup)); the depth decoder still starts from the seed.
    WarmUp,
    /// ImageNet weights from a user's file (torchvision or efficientnet_pytorch layout), as
    /// the paper's encoders start.
    Pretrained(WeightsFile),
}

impl EncoderInit {
    /// Whether this is the seeded start (`config.json` then leaves it out, as before
    /// pretrained weights could be given).
    pub fn is_seeded(&self) -> bool {
        *self == EncoderInit::Seeded
    }
}

/// Where the pose net's weights start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PoseInit {
    /// The seeded random initialisation of [`crate::train::model::Model::new`].
    Scratch,
    /// The pose net of one shared warm-up run: `row` trained from scratch for `steps` steps
    /// under the same profile and seed ([`crate::train::warmup`]). The mini profile's stand-in
    /// for the ImageNet weights the paper's pose encoder starts from.
    WarmUp {
        /// The warm-up's row (its loss has no auto-masking).
        row: String,
        /// Its optimiser steps.
        steps: u64,
    },
    /// The pose encoder from a user's ImageNet ResNet-18 state dict (its 6-channel first
    /// convolution built from the 3-channel one, monodepth2's way), the pose decoder from
    /// the seed.
    Pretrained(WeightsFile),
}

/// The complete configuration of one run. Written as `config.json` in the layout of
/// [`crate::train::config_file::ConfigFile`] (the paper's switches, the network heads and the
/// loss constants), read back through it (its `Serialize` and `Deserialize` are there).
#[derive(Debug, Clone, PartialEq)]
pub struct TrainConfig {
    /// The paper's row id of the run ([`TableRow::run_id`]: M3 for Table 3's ResNet-18).
    pub row: String,
    /// The profile.
    pub profile: TrainProfile,
    /// The run seed.
    pub seed: u64,
    /// The data.
    pub data: DataConfig,
    /// Training resolution `(width, height)`.
    pub resolution: (u32, u32),
    /// Samples per step.
    pub batch_size: usize,
    /// Optimiser steps.
    pub steps: u64,
    /// A checkpoint is written every this many steps (and at the end).
    pub checkpoint_every: u64,
    /// Test images per evaluation forward pass.
    pub eval_batch_size: usize,
    /// How many colour-mapped test predictions are written.
    pub depth_pngs: usize,
    /// The depth encoder.
    pub encoder: EncoderKind,
    /// Where the depth encoder's weights start.
    pub encoder_init: EncoderInit,
    /// Batch norm momentum of an EfficientNet encoder when it is not efficientnet_pytorch's
    /// 0.01: 0.1 on the mini profile (DIFFERENCE(efficientnet-bn-momentum-mini)); absent
    /// otherwise, and for ResNets (whose batch norms use PyTorch's 0.1 on every profile).
    pub efficientnet_bn_momentum: Option<f64>,
    /// The value a sigmoid depth head starts at, when it is not the seeded decoder's (about
    /// 0.5): [`MINI_SIGMOID_START`] for the disparity rows of the mini profile
    /// (DIFFERENCE(depth-unit-mini)); absent otherwise.
    pub depth_head_start: Option<f64>,
    /// The factor on every translation the networks predict (the pose net's and the motion
    /// net's) when it is not the references' 1: [`MINI_TRANSLATION_SCALE`] on the mini
    /// profile (DIFFERENCE(depth-unit-mini)); absent otherwise.
    pub translation_scale: Option<f64>,
    /// Where the pose net's weights start.
    pub pose_init: PoseInit,
    /// Adam and the schedule.
    pub optimizer: OptimizerConfig,
    /// The loss, one typed value per paper axis; it also decides the networks' heads.
    pub plan: LossPlan,
    /// What the run learns from (self-supervision for every paper row).
    pub signal: TrainingSignal,
    /// Where it computes: the CPU (flex, every record's) unless `--device` names a GPU
    /// backend; a GPU run's group ends in `-<device>` ([`TrainConfig::run_group`]).
    pub device: ComputeDevice,
}

/// `-<name>` of a GPU backend, nothing for the CPU: the suffix of a run's group before an
/// oracle's.
pub fn device_suffix(device: ComputeDevice) -> String {
    match device {
        ComputeDevice::Cpu => String::new(),
        gpu => format!("-{}", gpu.name()),
    }
}

impl TrainConfig {
    /// Resolves `row` under `profile` with run seed `seed`. A row that repeats an earlier
    /// row's settings ([`TableRow::same_run_as`]: M0 and M1 are L1 and L2, Table 3's ResNet-18
    /// is M3) resolves to that row's configuration, id included: one run serves both rows.
    ///
    /// # Errors
    /// If the row's settings are impossible ([`crate::experiment::ExperimentRow::validate`]).
    pub fn resolve(row: &TableRow, profile: TrainProfile, seed: u64) -> Result<TrainConfig> {
        let s = row.settings;
        s.validate().map_err(|message| Error::invalid(format!("row {}", row.id), message))?;
        let (resolution, batch_size, steps, checkpoint_every, data) = match profile {
            TrainProfile::Smoke => {
                let data = DataConfig {
                    synthetic: Some(Profile::Smoke),
                    dataset_seed: DEFAULT_SEED,
                    stored_resolution: (64, 64),
                    image_format: ImageFormat::Png,
                };
                let (resolution, batch_size) = TrainConfig::profile_input(profile);
                (resolution, batch_size, TrainConfig::resolve_steps(profile), 2, data)
            }
            TrainProfile::Mini => {
                let data = DataConfig {
                    synthetic: Some(Profile::Mini),
                    dataset_seed: DEFAULT_SEED,
                    stored_resolution: Profile::Mini.default_resolution(),
                    image_format: ImageFormat::Png,
                };
                let (resolution, batch_size) = TrainConfig::profile_input(profile);
                (resolution, batch_size, TrainConfig::resolve_steps(profile), 20, data)
            }
            TrainProfile::Full => {
                let data = DataConfig {
                    synthetic: None,
                    dataset_seed: DEFAULT_SEED,
                    stored_resolution: (1242, 375),
                    image_format: ImageFormat::Png,
                };
                // monodepth2: 39,810 // 12 = 3,317 steps per epoch, 20 epochs.
                let (resolution, batch_size) = TrainConfig::profile_input(profile);
                (resolution, batch_size, TrainConfig::resolve_steps(profile), 1000, data)
            }
        };
        let lr_drop_step = match profile {
            // The scheduler steps at the start of each epoch: epochs 0-13 at 1e-4.
            TrainProfile::Full => Some(3317 * 14),
            _ => None,
        };
        Ok(TrainConfig {
            row: row.run_id().to_string(),
            profile,
            seed,
            data,
            resolution,
            batch_size,
            steps,
            checkpoint_every,
            eval_batch_size: 4,
            depth_pngs: 3,
            encoder: encoder_kind(s.depth_encoder),
            encoder_init: match profile {
                TrainProfile::Mini => EncoderInit::WarmUp,
                TrainProfile::Smoke | TrainProfile::Full => EncoderInit::Seeded,
            },
            efficientnet_bn_momentum: match (profile, encoder_kind(s.depth_encoder).config()) {
                (TrainProfile::Mini, EncoderConfig::EfficientNet(_)) => {
                    Some(MINI_EFFICIENTNET_BN_MOMENTUM)
                }
                _ => None,
            },
            depth_head_start: match (profile, s.representation) {
                (
                    TrainProfile::Mini,
                    Representation::Disparity | Representation::ScaledDisparity,
                ) => Some(MINI_SIGMOID_START),
                _ => None,
            },
            translation_scale: match profile {
                TrainProfile::Mini => Some(MINI_TRANSLATION_SCALE),
                TrainProfile::Smoke | TrainProfile::Full => None,
            },
            pose_init: match profile {
                TrainProfile::Mini => PoseInit::WarmUp {
                    row: warmup_row(s.representation).to_string(),
                    steps: MINI_WARMUP_STEPS,
                },
                TrainProfile::Smoke | TrainProfile::Full => PoseInit::Scratch,
            },
            optimizer: OptimizerConfig {
                learning_rate: 1e-4,
                betas: (0.9, 0.999),
                epsilon: 1e-8,
                lr_drop_step,
                lr_drop_factor: 0.1,
            },
            plan: crate::train::axes::resolve_plan(&s, loss_constants(profile, steps)),
            signal: TrainingSignal::SelfSupervised,
            device: ComputeDevice::Cpu,
        })
    }

    /// How the depth encoder is built: [`TrainConfig::encoder`] with
    /// [`TrainConfig::efficientnet_bn_momentum`] applied.
    pub fn encoder_config(&self) -> EncoderConfig {
        match (self.encoder.config(), self.efficientnet_bn_momentum) {
            (EncoderConfig::EfficientNet(c), Some(m)) => {
                EncoderConfig::EfficientNet(c.with_bn_momentum(m))
            }
            (config, _) => config,
        }
    }

    /// The same row trained for `steps` steps instead of the profile's (the motion map's
    /// schedule keeps its shares of training: off for the first half, full from 3/4).
    pub fn with_steps(mut self, steps: u64) -> TrainConfig {
        self.steps = steps.max(1);
        if let MotionTerm::On(motion) = &mut self.plan.motion {
            (motion.start_step, motion.full_step) = motion_window(self.profile, self.steps);
        }
        self
    }

    /// The same row trained from `signal` (an oracle reference point, or the paper's).
    pub fn with_signal(mut self, signal: TrainingSignal) -> TrainConfig {
        self.signal = signal;
        self
    }

    /// The group under `runs/` (and `results/`) of this run ([`RunGroup`]): its profile, steps
    /// and seed, another resolution or batch size than the profile's, ImageNet weights, a GPU
    /// backend and an oracle's signal, so that such runs never mix with the profile's.
    pub fn run_group(&self) -> RunGroup {
        let (resolution, batch_size) = TrainConfig::profile_input(self.profile);
        let pretrained = matches!(self.encoder_init, EncoderInit::Pretrained(_))
            || matches!(self.pose_init, PoseInit::Pretrained(_));
        RunGroup {
            resolution: Some(self.resolution).filter(|&r| r != resolution),
            batch_size: Some(self.batch_size).filter(|&b| b != batch_size),
            start: if pretrained { GroupStart::Pretrained } else { GroupStart::Profile },
            device: self.device,
            signal: self.signal,
            ..RunGroup::of(self.profile, Some(self.steps), self.seed)
        }
    }

    /// The training resolution `(width, height)` and batch size of `profile`: smoke 64x64
    /// and 2, mini the mini dataset's 224x64 and 4, full the paper's 640x192 and 12.
    pub fn profile_input(profile: TrainProfile) -> ((u32, u32), usize) {
        match profile {
            TrainProfile::Smoke => ((64, 64), 2),
            TrainProfile::Mini => (Profile::Mini.default_resolution(), 4),
            TrainProfile::Full => ((640, 192), 12),
        }
    }

    /// The number of steps of `profile` (smoke 2, mini [`MINI_STEPS`], full 20 epochs).
    pub fn resolve_steps(profile: TrainProfile) -> u64 {
        match profile {
            TrainProfile::Smoke => 2,
            TrainProfile::Mini => MINI_STEPS,
            TrainProfile::Full => 3317 * 20,
        }
    }
}

/// The motion map's `(start_step, full_step)`: the paper switches it on "after a few
/// training epochs"; the full profile keeps it off for the first half and ramps it to full
/// over the next quarter (DML ramps 10k -> 20k steps of 20k+), the mini profile switches it
/// on after a fifth and ramps it over the next fifth (DIFFERENCE(motion-start-mini)).
/// Smoke: 0 -> 2, so its few steps cover both phases.
fn motion_window(profile: TrainProfile, steps: u64) -> (u64, u64) {
    match profile {
        TrainProfile::Smoke => (0, 2),
        TrainProfile::Mini => (steps / 5, steps * 2 / 5),
        TrainProfile::Full => (steps / 2, steps * 3 / 4),
    }
}

/// The loss constants of `profile` for a run of `steps` steps: the paper's, except the mini
/// profile's brightness range, sigma floor and motion-map start.
fn loss_constants(profile: TrainProfile, steps: u64) -> LossConstants {
    let paper = LossConstants::paper(motion_window(profile, steps));
    match profile {
        TrainProfile::Mini => LossConstants {
            brightness_scale: MINI_BRIGHTNESS_SCALE,
            uncertainty: UncertaintyConfig { scale: SIGMA_SCALE, offset: MINI_SIGMA_OFFSET },
            ..paper
        },
        TrainProfile::Smoke | TrainProfile::Full => paper,
    }
}

/// The floor of `Sigma` on the mini profile: below the data's photometric residuals. With
/// 0.1 the residuals (median about 0.05 after the first steps) lie below the floor, so
/// after 100 steps C4's `Sigma` has a median of 0.110 and 32% of its pixels within 5% of the
/// floor: the uncertainty term cannot weight pixels (DIFFERENCE(sigma-floor-mini)).
pub const MINI_SIGMA_OFFSET: f64 = 0.01;
/// The brightness transform's scale on the mini profile, `a = exp(0.1 x)`, `b = 0.1 tanh(y)`:
/// a bias range that covers the data's exposure changes (|b*| up to 0.06). With the paper
/// profile's 0.01 the bias is bounded by 0.01, and after 100 steps S3's |b| has a mean of
/// 0.0002 against the truth's 0.0063 (DIFFERENCE(brightness-range-mini)).
pub const MINI_BRIGHTNESS_SCALE: f64 = 0.1;

/// Optimiser steps of the mini profile: what a time budget of 4 hours allows (Table 2's
/// 33 rows in 4 hours on 2 cores at about 4 s per step, after the shared warm-up;
/// `docs/notes.md`, "Where a step's time goes", shows where a step's time goes).
pub const MINI_STEPS: u64 = 100;
/// The row whose loss warms the pose net up for rows of `representation` (mini profile):
/// min reprojection without auto-masking, the setting in which a pose net learns the forward
/// motion from random weights (REPRODUCING.md, findings; DIFFERENCE(pose-warmup)).
///
/// - Scaled disparity and softplus: S1, monodepth2's scaled disparity. Its depth (median
///   about 0.2 units after 100 steps) lies inside softplus's range, and the softplus rows
///   learn with its pose net; an L1 warm-up for them was not tried.
/// - Disparity: R1. Plain disparity's depth 1/sigmoid is at least 1, so S1's translations
///   are several times too short for it: with S1's pose net R0 and R2 did not beat the
///   constant-depth baseline (DIFFERENCE(pose-warmup)).
pub fn warmup_row(representation: Representation) -> &'static str {
    match representation {
        Representation::Disparity => "R1",
        Representation::ScaledDisparity | Representation::Softplus => "S1",
    }
}
/// The sigmoid value a disparity head starts at on the mini profile: 0.1, depth 10 for plain
/// disparity (range 1-100) and 0.99 for scaled disparity (0.1-100), a decade above each
/// floor. Self-supervision fixes depth only up to scale, and within 100 steps the networks
/// keep about the scale the depth head starts at: from the seeded decoder's 0.5 (depth 2 and
/// 0.2) the R rows' median depth ends at 1.03-1.06 against a floor of 1 and the S rows' at
/// 0.11-0.16 against 0.1 (DIFFERENCE(depth-unit-mini)).
pub const MINI_SIGMOID_START: f64 = 0.1;
/// Steps of the mini profile's warm-up (run once per seed and depth encoder, shared by the rows).
pub const MINI_WARMUP_STEPS: u64 = 100;
/// The factor on the predicted translations on the mini profile: the pose net's
/// `t = 10 x 0.01 p` (monodepth2: `0.01 p`), and the motion net's after its learned scale. From random weights the translation grows by
/// about the learning rate times 0.01 per step, so within the warm-up's 100 steps it stays a
/// few hundredths (0.008-0.011 per frame for S1), and the networks' depth follows it down:
/// the depth unit of a row is the translation its pose net can reach
/// (DIFFERENCE(depth-unit-mini)).
pub const MINI_TRANSLATION_SCALE: f64 = 10.0;
/// Batch norm momentum of the EfficientNet encoders on the mini profile: PyTorch's default,
/// which the ResNets use. efficientnet_pytorch's 0.01 averages the running statistics over
/// about 100 steps, so after the mini profile's 100 steps from random weights 0.99^100 = 37%
/// of them is still the initial (mean 0, variance 1), and the evaluated network is not the
/// trained one: EfficientNet-B0's abs_rel 0.530 with those statistics, 0.369 with each test
/// batch's own (DIFFERENCE(efficientnet-bn-momentum-mini)). The paper's encoders start from
/// ImageNet statistics, where 0.01 only refines them.
pub const MINI_EFFICIENTNET_BN_MOMENTUM: f64 = 0.1;
/// The network variant of an experiment row's encoder.
pub fn encoder_kind(encoder: DepthEncoder) -> EncoderKind {
    match encoder {
        DepthEncoder::Resnet18 => EncoderKind::ResNet18,
        DepthEncoder::Resnet50 => EncoderKind::ResNet50,
        DepthEncoder::Resnet101 => EncoderKind::ResNet101,
        DepthEncoder::Deresnet18 => EncoderKind::DeResNet18,
        DepthEncoder::Deresnet50 => EncoderKind::DeResNet50,
        DepthEncoder::Deresnet101 => EncoderKind::DeResNet101,
        DepthEncoder::EfficientnetB0 => EncoderKind::EfficientNetB0,
        DepthEncoder::EfficientnetB1 => EncoderKind::EfficientNetB1,
        DepthEncoder::EfficientnetB2 => EncoderKind::EfficientNetB2,
        DepthEncoder::EfficientnetB4 => EncoderKind::EfficientNetB4,
    }
}
