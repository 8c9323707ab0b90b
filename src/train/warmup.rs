//! The shared pose warm-up: the mini profile's stand-in for the ImageNet weights the paper's
//! networks start from (DIFFERENCE(pose-warmup)).
//!
//! From random weights, auto-masking traps the pose net in a lateral motion on the synthetic
//! data: a sideways translation explains the flow of one half of the image, and auto-masking
//! drops the other half at no cost, so the loss falls on the way there and rises when the
//! true forward motion is added (REPRODUCING.md, findings; `examples/pose_probe.rs`).
//! Without auto-masking the same pose net learns the forward motion. So every row whose
//! [`PoseInit`] is [`PoseInit::WarmUp`] starts its pose net from the pose net of one warm-up
//! run: the warm-up row (S1) trained from scratch for its steps under the same profile and
//! seed. The depth networks still start from their seeds, and the optimiser from zero.
//!
//! The warm-up is an ordinary run with all its outputs, kept in
//! `runs/<profile>/warmup/<row>-<steps>steps-seed<seed>/`, trained (or resumed) on first use
//! and reused by every later row; its weights are checked against its `checksums.json`.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::tensor::Device;

use crate::data::io::build_once;
use crate::error::{Error, Result};
use crate::nn::pose::{PoseDecoder, PoseNet};
use crate::train::checkpoint;
use crate::train::config::{PoseInit, TrainConfig};
use crate::train::model::Model;
use crate::train::rows::find_rows;
use crate::train::run::{Checkpoints, RunChecksums, RunOptions, RunStatus, run_row_in};
use crate::train::run_dir::RunDir;

/// The warm-up run `config` starts from, if any (its own pose net starts from scratch).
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
    Ok(Some(warmup))
}

/// `<runs>/<profile>/warmup/<row>-<steps>steps-seed<seed>`.
pub fn warmup_dir(runs_dir: &Path, warmup: &TrainConfig) -> PathBuf {
    runs_dir
        .join(warmup.profile.name())
        .join("warmup")
        .join(format!("{}-{}steps-seed{}", warmup.row, warmup.steps, warmup.seed))
}

/// The networks of `config` at step 0: [`Model::new`], with the warm-up's pose net in place
/// of the seeded one when the row asks for it (training the warm-up first when it has not
/// finished). A brightness head, which the warm-up row has not, keeps its own start
/// (a = 1, b = 0).
///
/// # Errors
/// If the warm-up cannot be trained, its directory holds another configuration, or its
/// weights do not match its checksums.
pub fn initial_model(config: &TrainConfig, options: &RunOptions, device: &Device) -> Result<Model> {
    let mut model = Model::new(config, device);
    let Some(warmup) = warmup_config(config)? else {
        return Ok(model);
    };
    let dir = warmup_dir(&options.runs_dir, &warmup);
    let expected = finished_warmup(&dir, &warmup, options)?;
    let path = checkpoint::checkpoint_dir(&dir).join("model.bpk");
    let trained = Model::new(&warmup, device).try_load_file(&path).map_err(|e| {
        Error::invalid(
            path.display().to_string(),
            format!("expected the final checkpoint of the warm-up {}: {e}", warmup.row),
        )
    })?;
    let found = trained.weights_checksum().0;
    if found != expected.weights {
        return Err(Error::invalid(
            path.display().to_string(),
            format!(
                "expected the warm-up's weights of sha256 {} (its checksums.json), found {found}; remove {} to train it again",
                expected.weights,
                dir.display()
            ),
        ));
    }
    let PoseNet { encoder, decoder } = trained.pose;
    model.pose = PoseNet {
        encoder,
        decoder: PoseDecoder { brightness: model.pose.decoder.brightness, ..decoder },
    };
    Ok(model)
}

/// Trains (or resumes) the warm-up `warmup` in `dir` to its last step, with periodic
/// checkpoints whatever the row's own options say.
fn train_warmup(dir: &Path, warmup: &TrainConfig, options: &RunOptions) -> Result<()> {
    if options.progress {
        eprintln!(
            "pose warm-up: row {} for {} steps from scratch, shared by every {} row of seed {} (runs once; {})",
            warmup.row,
            warmup.steps,
            warmup.profile.name(),
            warmup.seed,
            dir.display()
        );
    }
    let warmup_options = RunOptions {
        resume: true,
        force: false,
        stop_after: None,
        checkpoints: Checkpoints::Periodic,
        ..options.clone()
    };
    match run_row_in(warmup, &warmup_options, dir)? {
        RunStatus::Finished { .. } => Ok(()),
        RunStatus::Stopped { steps } => Err(Error::invalid(
            dir.display().to_string(),
            format!("the warm-up stopped after {steps} of {} steps", warmup.steps),
        )),
    }
}

/// The checksums of the finished warm-up in `dir`, training or resuming it first.
fn finished_warmup(dir: &Path, warmup: &TrainConfig, options: &RunOptions) -> Result<RunChecksums> {
    let checksums_path = RunDir::new(dir).checksums();
    // A second process that needs the same warm-up waits for the first one's instead of
    // training into the same folder.
    let wait = || {
        if options.progress {
            eprintln!("waiting for another process that is training the warm-up {}", dir.display());
        }
    };
    build_once(dir, || checksums_path.is_file(), wait, || train_warmup(dir, warmup, options))?;
    let config_path = RunDir::new(dir).config();
    let written = crate::data::io::read(&config_path)?;
    if written != serde_json::to_vec_pretty(warmup).expect("config serialises") {
        return Err(Error::invalid(
            config_path.display().to_string(),
            format!(
                "expected the configuration of the warm-up {} ({} steps, seed {}), found another (an older code version?); remove {} to train it again",
                warmup.row,
                warmup.steps,
                warmup.seed,
                dir.display()
            ),
        ));
    }
    let bytes = crate::data::io::read(&checksums_path)?;
    serde_json::from_slice(&bytes).map_err(|e| {
        Error::parse(&checksums_path, format!("expected the warm-up's checksums: {e}"))
    })
}
