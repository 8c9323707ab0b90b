//! The shared warm-up: the mini profile's stand-in for the ImageNet weights the paper's
//! networks start from (DIFFERENCE(pose-warmup), DIFFERENCE(encoder-warmup)).
//!
//! From random weights, auto-masking traps the pose net in a lateral motion on the synthetic
//! data: a sideways translation explains the flow of one half of the image, and auto-masking
//! drops the other half at no cost, so the loss falls on the way there and rises when the
//! true forward motion is added (REPRODUCING.md, findings; `examples/pose_probe.rs`).
//! Without auto-masking the same pose net learns the forward motion. So every row whose
//! [`PoseInit`] is [`PoseInit::WarmUp`] starts its pose net from the pose net of one warm-up
//! run: the warm-up row (S1 or R1) trained from scratch for its steps under the same profile
//! and seed. A row whose [`EncoderInit`] is [`EncoderInit::WarmUp`] (every mini row) also
//! starts its depth encoder from the warm-up's, which is then trained with the row's own
//! encoder; its depth decoder starts from its seed, and the optimiser from zero.
//!
//! The warm-up is an ordinary run with all its outputs, kept in
//! `runs/<profile>/warmup/<row>[-<encoder>]-<steps>steps-seed<seed>/` (the encoder named when it
//! is not the warm-up row's own ResNet-18). It is a prerequisite of the rows that start from it,
//! planned and trained (or resumed) by [`crate::train::prerequisites`] before the row, and
//! reused by every later row. Its configuration and folder are in
//! [`crate::train::warmup_config`]; this module holds the check of a finished one
//! ([`FinishedWarmup::read`]) and the start it gives ([`initial_model`]); nothing here trains.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::tensor::Device;

use crate::error::{Error, Result};
use crate::nn::pose::{PoseDecoder, PoseNet};
use crate::record::{Expected, RunChecksums, RunDir, RunState};
use crate::train::checkpoint;
use crate::train::config::{EncoderInit, TrainConfig};
use crate::train::model::Model;
use crate::train::pretrained::load_pretrained;
use crate::train::warmup_config::warmup_config;

/// A finished warm-up, checked against the configuration this code resolves for it.
#[derive(Debug, Clone)]
pub struct FinishedWarmup {
    /// Its folder ([`warmup_dir`]).
    pub dir: PathBuf,
    /// Its configuration.
    pub config: TrainConfig,
    /// Its `checksums.json`.
    pub checksums: RunChecksums,
}

impl FinishedWarmup {
    /// The finished warm-up `warmup` in `dir`: its `config.json` must hold `warmup`
    /// ([`Expected::Config`]) and its `checksums.json` be readable.
    ///
    /// # Errors
    /// A missing or unreadable file, a warm-up that has not finished, or a configuration of
    /// another code version (the message says to remove the folder).
    pub fn read(dir: &Path, warmup: &TrainConfig) -> Result<FinishedWarmup> {
        let run = RunDir::new(dir);
        match run.state(Expected::Config(warmup))? {
            RunState::Finished(checksums) => Ok(FinishedWarmup {
                dir: dir.to_path_buf(),
                config: warmup.clone(),
                checksums: *checksums,
            }),
            RunState::Stale => Err(Error::invalid(
                run.config().display().to_string(),
                format!(
                    "expected the configuration of the warm-up {} ({} steps, seed {}), found another (an older code version?); remove {} to train it again",
                    warmup.row,
                    warmup.steps,
                    warmup.seed,
                    dir.display()
                ),
            )),
            // The caller trains the warm-up to its end first: its checksums are missing.
            _ => run.read_checksums().map(|checksums| FinishedWarmup {
                dir: dir.to_path_buf(),
                config: warmup.clone(),
                checksums,
            }),
        }
    }
}

/// Where a run's networks start.
#[derive(Debug, Clone)]
pub enum StartingPoint {
    /// Every network from the run's seed.
    Seeded,
    /// The pose net from a finished warm-up's, the rest from the seed.
    WarmUp(Box<FinishedWarmup>),
}

/// The networks of `config` at step 0: [`Model::new`], with the encoders a user's ImageNet
/// weights start loaded ([`load_pretrained`]) and the warm-up's pose net in place of the
/// seeded one when the row starts from one, and its depth encoder too when the row's
/// [`EncoderInit`] is [`EncoderInit::WarmUp`]. A brightness head, which the warm-up row
/// has not, keeps its own start (a = 1, b = 0); the depth decoder and the motion net keep
/// their seeded ones.
///
/// # Errors
/// If `start` is not the start `config` needs (a warm-up row given none, or another
/// warm-up; a row without one given one), or the warm-up's weights cannot be read or do not
/// match its checksums.
pub fn initial_model(
    config: &TrainConfig,
    start: &StartingPoint,
    device: &Device,
) -> Result<Model> {
    let mut model = load_pretrained(Model::new(config, device), config)?;
    let finished = match (warmup_config(config)?, start) {
        (None, StartingPoint::Seeded) => return Ok(model),
        (Some(warmup), StartingPoint::WarmUp(finished)) if finished.config == warmup => finished,
        (needed, given) => {
            let needed = needed.map_or("none".to_string(), |w| format!("the warm-up {}", w.row));
            let given = match given {
                StartingPoint::Seeded => "a seeded start".to_string(),
                StartingPoint::WarmUp(f) => format!("the warm-up in {}", f.dir.display()),
            };
            return Err(Error::invalid(
                "training start",
                format!("row {} needs {needed} as its start, found {given}", config.row),
            ));
        }
    };
    let path = checkpoint::checkpoint_dir(&finished.dir).join("model.bpk");
    let warmup = &finished.config;
    let trained = Model::new(warmup, device).try_load_file(&path).map_err(|e| {
        Error::invalid(
            path.display().to_string(),
            format!("expected the final checkpoint of the warm-up {}: {e}", warmup.row),
        )
    })?;
    let found = trained.weights_checksum().0;
    if found != finished.checksums.weights {
        return Err(Error::invalid(
            path.display().to_string(),
            format!(
                "expected the warm-up's weights of sha256 {} (its checksums.json), found {found}; remove {} to train it again",
                finished.checksums.weights,
                finished.dir.display()
            ),
        ));
    }
    if config.encoder_init == EncoderInit::WarmUp {
        model.depth_encoder = trained.depth_encoder;
    }
    let PoseNet { encoder, decoder } = trained.pose;
    model.pose = PoseNet {
        encoder,
        decoder: PoseDecoder {
            brightness: model.pose.decoder.brightness,
            brightness_scale: model.pose.decoder.brightness_scale,
            translation_scale: model.pose.decoder.translation_scale,
            ..decoder
        },
    };
    Ok(model)
}
