//! The training loop: resolved configurations, the smoke profile of all 43 rows
//! with pinned checksums, thread-count and resume determinism, divergence, bad input.

mod bad_input;
mod components;
mod concurrent;
mod config;
mod curve;
mod determinism;
mod device;
pub(crate) mod kitti_recipe;
mod loss_axes;
mod oracle;
mod plan;
mod reference;
mod smoke;
mod warmup;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use monodepth_repro::data::generate::generate;
use monodepth_repro::experiment::TableRow;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::rows::find_rows;
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::{RunOptions, RunStatus, TrainConfig, TrainProfile, run_row};

/// The smoke dataset at 64x64, generated once per test process.
pub fn smoke_data() -> &'static Path {
    static DATA: OnceLock<tempfile::TempDir> = OnceLock::new();
    DATA.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let row = row("R0");
        let config = TrainConfig::resolve(&row, TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
        let spec = config
            .data
            .synthetic
            .unwrap()
            .spec(config.data.dataset_seed, Some(config.data.stored_resolution))
            .unwrap();
        generate(&spec, &dir.path().join("smoke"), &|| {}).unwrap();
        dir
    })
    .path()
}

/// The smoke data root.
pub fn smoke_root() -> PathBuf {
    smoke_data().join("smoke")
}

/// One paper row by id.
pub fn row(id: &str) -> TableRow {
    find_rows(&[id.to_string()]).unwrap().remove(0)
}

/// Options for a test run into `runs`.
pub fn options(runs: &Path, checkpoints: Checkpoints) -> RunOptions {
    RunOptions {
        data_dir: Some(smoke_root()),
        splits: None,
        runs_dir: runs.to_path_buf(),
        resume: false,
        force: false,
        stop_after: None,
        progress: false,
        checkpoints,
        curve: monodepth_repro::train::LearningCurve::Off,
    }
}

/// Trains `config` to the end and returns its checksums.
pub fn finished(
    config: &TrainConfig,
    options: &RunOptions,
) -> monodepth_repro::record::RunChecksums {
    match run_row(config, options).unwrap() {
        RunStatus::Finished { checksums, .. } => checksums,
        RunStatus::Stopped { steps } => panic!("{}: stopped after {steps} steps", config.row),
    }
}
