//! The shared warm-up's configuration and folder ([`crate::train::warmup`] says why it exists):
//! what the warm-up of a row is, and where it is kept. Plain configuration, read by the record
//! layer's judgment of a warm-up's folder and by the trainer alike.

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::record::RunDir;
use crate::train::config::{EncoderInit, PoseInit, TrainConfig, device_suffix, encoder_kind};
use crate::train::rows::find_rows;

/// The warm-up run `config` starts from, if any: the warm-up row under the same profile and
/// seed for its steps, every network from scratch; with `config`'s depth encoder when
/// `config` starts its depth encoder from the warm-up ([`EncoderInit::WarmUp`]).
///
/// # Errors
/// If the warm-up row is unknown.
pub fn warmup_config(config: &TrainConfig) -> Result<Option<TrainConfig>> {
    let PoseInit::WarmUp { row, steps } = &config.pose_init else {
        return Ok(None);
    };
    let row = find_rows(std::slice::from_ref(row))?.remove(0);
    let mut warmup = TrainConfig::resolve(&row, config.profile, config.seed)?.with_steps(*steps);
    warmup.pose_init = PoseInit::Scratch;
    warmup.encoder_init = EncoderInit::Seeded;
    if config.encoder_init == EncoderInit::WarmUp {
        warmup.encoder = config.encoder;
        warmup.efficientnet_bn_momentum = config.efficientnet_bn_momentum;
    }
    warmup.device = config.device;
    Ok(Some(warmup))
}

/// `<runs>/<profile>/warmup/<row>[-<encoder>]-<steps>steps-seed<seed>`: the encoder in lower
/// case (`S1-resnet-50-100steps-seed2021`) when it is not the warm-up row's own, and
/// `-<device>` at the end for a warm-up on a GPU backend.
pub fn warmup_dir(runs_dir: &Path, warmup: &TrainConfig) -> PathBuf {
    let own = find_rows(std::slice::from_ref(&warmup.row))
        .ok()
        .map(|rows| encoder_kind(rows[0].settings.depth_encoder));
    let encoder = match own {
        Some(own) if own == warmup.encoder => String::new(),
        _ => format!("-{}", warmup.encoder.name().to_ascii_lowercase()),
    };
    runs_dir.join(warmup.profile.name()).join(RunDir::WARMUPS).join(format!(
        "{}{encoder}-{}steps-seed{}{}",
        warmup.row,
        warmup.steps,
        warmup.seed,
        device_suffix(warmup.device)
    ))
}
