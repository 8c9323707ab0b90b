//! What a user's command line adds to a row's resolved configuration: the number of steps,
//! the training signal (an oracle), the input size, ImageNet weights, the image format and
//! the device.
//! [`RunChoices::apply`] is the one place they enter a [`TrainConfig`]; `reproduce` applies
//! the command line's, and the record layer's judgment of a row's folder
//! ([`crate::record::Expected::Resolved`]) the ones a stored `config.json` holds, so that a run
//! is current exactly when this code resolves its row with its choices to the same
//! configuration.

use crate::backend::ComputeDevice;
use crate::data::layout::ImageFormat;
use crate::data::profile::{MAX_HEIGHT, MAX_WIDTH};
use crate::error::{Error, Result};
use crate::nn::EncoderKind;
use crate::train::config::{EncoderInit, PoseInit, TrainConfig, TrainingSignal, WeightsFile};
use crate::train::inputs::MAX_BATCH_SIZE;

/// The choices of one run beyond its row, profile and seed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunChoices {
    /// Optimiser steps instead of the profile's.
    pub steps: Option<u64>,
    /// The paper's self-supervision or an oracle.
    pub signal: TrainingSignal,
    /// Training resolution `(width, height)` instead of the profile's.
    pub resolution: Option<(u32, u32)>,
    /// Samples per step instead of the profile's.
    pub batch_size: Option<usize>,
    /// The depth encoder's ImageNet weights.
    pub encoder_weights: Option<WeightsFile>,
    /// The pose encoder's ImageNet weights (default: `encoder_weights` when the depth
    /// encoder is a ResNet-18, as the pose encoder is).
    pub pose_encoder_weights: Option<WeightsFile>,
    /// How the RGB frames are stored.
    pub image_format: ImageFormat,
    /// Where the run computes (`--device`).
    pub device: ComputeDevice,
}

impl RunChoices {
    /// The choices a resolved (or stored) configuration holds.
    pub fn of(config: &TrainConfig) -> RunChoices {
        let standard = TrainConfig::resolve_steps(config.profile);
        RunChoices {
            steps: Some(config.steps).filter(|&s| s != standard),
            signal: config.signal,
            resolution: Some(config.resolution),
            batch_size: Some(config.batch_size),
            encoder_weights: match &config.encoder_init {
                EncoderInit::Pretrained(w) => Some(w.clone()),
                EncoderInit::Seeded | EncoderInit::WarmUp => None,
            },
            pose_encoder_weights: match &config.pose_init {
                PoseInit::Pretrained(w) => Some(w.clone()),
                _ => None,
            },
            image_format: config.data.image_format,
            device: config.device,
        }
    }

    /// `config` with these choices.
    ///
    /// # Errors
    /// A resolution that is not a multiple of 32 from 64x64 to the synthetic data's
    /// maximum (2048x1024), a batch size of 0 or above [`MAX_BATCH_SIZE`];
    /// depth-encoder weights without pose-encoder weights for a depth encoder that is not a
    /// ResNet-18 (the pose encoder is one, so the depth encoder's file does not fit it).
    pub fn apply(&self, config: TrainConfig) -> Result<TrainConfig> {
        let mut config = config.with_signal(self.signal);
        if let Some(steps) = self.steps {
            config = config.with_steps(steps);
        }
        if let Some((width, height)) = self.resolution {
            let valid = |v: u32, max: u32| v >= 64 && v <= max && v.is_multiple_of(32);
            if !valid(width, MAX_WIDTH) || !valid(height, MAX_HEIGHT) {
                return Err(Error::invalid(
                    "--resolution",
                    format!(
                        "expected a width and height that are multiples of 32, at least 64 (the encoders downsample 32x) and at most {MAX_WIDTH}x{MAX_HEIGHT}, found {width}x{height}"
                    ),
                ));
            }
            config.resolution = (width, height);
        }
        if let Some(batch_size) = self.batch_size {
            if batch_size == 0 || batch_size > MAX_BATCH_SIZE {
                return Err(Error::invalid(
                    "--batch-size",
                    format!("expected 1 to {MAX_BATCH_SIZE} samples per step, found {batch_size}"),
                ));
            }
            config.batch_size = batch_size;
        }
        config.data.image_format = self.image_format;
        config.device = self.device;
        if let Some(weights) = &self.encoder_weights {
            config.encoder_init = EncoderInit::Pretrained(weights.clone());
        }
        let pose = match (&self.pose_encoder_weights, &self.encoder_weights) {
            (Some(pose), _) => Some(pose.clone()),
            (None, Some(depth)) => match config.encoder {
                EncoderKind::ResNet18 | EncoderKind::DeResNet18 => Some(depth.clone()),
                other => {
                    return Err(Error::invalid(
                        "--encoder-weights",
                        format!(
                            "row {}'s depth encoder is a {}, the pose encoder a ResNet-18: {} does not fit it; pass the ResNet-18 weights with --pose-encoder-weights FILE",
                            config.row,
                            other.name(),
                            depth.file
                        ),
                    ));
                }
            },
            (None, None) => None,
        };
        if let Some(pose) = pose {
            config.pose_init = PoseInit::Pretrained(pose);
            // Without a warm-up there is no warm-up encoder: a depth encoder without a file
            // starts from the seed.
            if config.encoder_init == EncoderInit::WarmUp {
                config.encoder_init = EncoderInit::Seeded;
            }
        }
        Ok(config)
    }
}
