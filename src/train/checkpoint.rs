//! Checkpoints: the model (saved from `valid()`, so batch-norm statistics are current), the
//! Adam state, and the run state (next step, loss rows). All host randomness is a pure
//! function of (seed, stream, step), so the step is the whole RNG state.
//!
//! A checkpoint is written into `checkpoint.partial/` and renamed onto `checkpoint/`; the
//! previous one is moved to `checkpoint.old/` first and removed last, so an interruption at any
//! point leaves one complete checkpoint.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use crate::data::io::write_atomic;
use crate::error::{Error, Result};
use crate::record::LossRow;
use crate::train::config::TrainConfig;
use crate::train::model::Model;
use crate::train::spent::Spent;

/// The run state stored with a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingState {
    /// The next step to run.
    pub next_step: u64,
    /// Loss rows of steps `0..next_step`.
    pub losses: Vec<LossRow>,
    /// The time spent on steps `0..next_step` over every invocation; `None` in a checkpoint
    /// written before the time was kept (2026-12-22), whose run's time is then unknown.
    #[serde(default)]
    pub spent: Option<Spent>,
}

/// `<run>/checkpoint`.
pub fn checkpoint_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("checkpoint")
}

fn old_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("checkpoint.old")
}

/// Writes a checkpoint of `model`, `optim` and `state`.
///
/// # Errors
/// If a file cannot be written.
pub fn save(
    run_dir: &Path,
    model: &Model,
    optim: &ModuleOptimizer,
    state: &TrainingState,
) -> Result<()> {
    let partial = run_dir.join("checkpoint.partial");
    if partial.exists() {
        std::fs::remove_dir_all(&partial).map_err(|e| Error::io(&partial, "removing", e))?;
    }
    std::fs::create_dir_all(&partial).map_err(|e| Error::io(&partial, "creating directory", e))?;
    let model_path = partial.join("model.bpk");
    model
        .valid()
        .save_file(&model_path)
        .map_err(|e| Error::invalid(model_path.display().to_string(), format!("saving: {e}")))?;
    let optim_path = partial.join("optimizer.bpk");
    optim
        .save(&optim_path)
        .map_err(|e| Error::invalid(optim_path.display().to_string(), format!("saving: {e}")))?;
    let state_json = serde_json::to_vec_pretty(state).expect("run state serialises");
    write_atomic(&partial.join("state.json"), &state_json)?;
    let current = checkpoint_dir(run_dir);
    let old = old_dir(run_dir);
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "removing", e))?;
    }
    if current.exists() {
        std::fs::rename(&current, &old).map_err(|e| Error::io(&current, "renaming", e))?;
    }
    std::fs::rename(&partial, &current).map_err(|e| Error::io(&partial, "renaming", e))?;
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "removing", e))?;
    }
    Ok(())
}

/// The latest complete checkpoint directory, if any.
pub fn latest(run_dir: &Path) -> Option<PathBuf> {
    [checkpoint_dir(run_dir), old_dir(run_dir)]
        .into_iter()
        .find(|dir| dir.join("state.json").is_file())
}

/// Loads a checkpoint into a freshly built model and optimiser.
///
/// # Errors
/// If a file is missing or does not match the row's networks.
pub fn load(
    dir: &Path,
    config: &TrainConfig,
    optim: ModuleOptimizer,
    device: &Device,
) -> Result<(Model, ModuleOptimizer, TrainingState)> {
    let model_path = dir.join("model.bpk");
    let model = Model::new(config, device).try_load_file(&model_path).map_err(|e| {
        Error::invalid(
            model_path.display().to_string(),
            format!("expected a checkpoint of row {}'s networks: {e}", config.row),
        )
    })?;
    let optim_path = dir.join("optimizer.bpk");
    let optim = optim.load(&optim_path).map_err(|e| {
        Error::invalid(optim_path.display().to_string(), format!("loading the Adam state: {e}"))
    })?;
    let state_path = dir.join("state.json");
    let bytes = crate::data::io::read(&state_path)?;
    let state: TrainingState = serde_json::from_slice(&bytes)
        .map_err(|e| Error::parse(&state_path, format!("expected a run state: {e}")))?;
    if state.next_step > config.steps {
        return Err(Error::invalid(
            state_path.display().to_string(),
            format!(
                "the checkpoint is at step {} but the row trains {} steps",
                state.next_step, config.steps
            ),
        ));
    }
    Ok((model.train(), optim, state))
}
