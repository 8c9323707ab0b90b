//! What a row's run needs before its first step, planned explicitly, and [`run_row`]: the
//! prerequisites first, then the row.
//!
//! There is one kind, the shared warm-up of the pose net and the depth encoder
//! ([`crate::train::warmup`], DIFFERENCE(pose-warmup), DIFFERENCE(encoder-warmup)). [`prerequisites`] lists what a configuration needs;
//! [`prepare`] trains (or resumes, or reuses) each and returns the row's
//! [`StartingPoint`]; the trainer ([`run_row_in`]) then starts from it and never trains
//! anything but its own configuration:
//!
//! ```text
//! run_row(config) -> prepare(config) -> run_row_in(warm-up, Seeded)    once per profile and seed
//!                 -> run_row_in(config, WarmUp(finished))
//! ```

use std::path::{Path, PathBuf};

use crate::data::io::build_once;
use crate::error::{Error, Result};
use crate::record::RunDir;
use crate::train::config::TrainConfig;
use crate::train::run::{Checkpoints, LearningCurve, RunOptions, RunStatus, run_dir, run_row_in};
use crate::train::run_folder::check_run_dir;
use crate::train::warmup::{FinishedWarmup, StartingPoint};
use crate::train::warmup_config::{warmup_config, warmup_dir};

/// A run another run starts from: the shared warm-up (pose net and depth encoder), `config`
/// trained from scratch into `dir`. The warm-up is the one kind there is; a second kind would
/// make this an enum.
#[derive(Debug, Clone, PartialEq)]
pub struct Prerequisite {
    /// The warm-up's configuration ([`warmup_config`]).
    pub config: TrainConfig,
    /// Its folder ([`warmup_dir`]).
    pub dir: PathBuf,
}

impl Prerequisite {
    /// Whether it has finished ([`RunDir::finished`]; [`prepare`] checks its configuration
    /// and weights).
    pub fn finished(&self) -> bool {
        RunDir::new(&self.dir).finished()
    }

    /// One line for the progress output.
    pub fn describe(&self) -> String {
        let Prerequisite { config, dir } = self;
        format!(
            "warm-up: row {} with the {} depth encoder for {} steps from scratch, shared by every {} row of seed {} that has this encoder ({})",
            config.row,
            config.encoder.name(),
            config.steps,
            config.profile.name(),
            config.seed,
            dir.display()
        )
    }
}

/// The prerequisites of `config`, with runs under `runs_dir`, in the order they are needed.
///
/// # Errors
/// If the warm-up row is unknown.
pub fn prerequisites(config: &TrainConfig, runs_dir: &Path) -> Result<Vec<Prerequisite>> {
    Ok(warmup_config(config)?
        .map(|warmup| {
            let dir = warmup_dir(runs_dir, &warmup);
            Prerequisite { config: warmup, dir }
        })
        .into_iter()
        .collect())
}

/// Trains (or resumes) every unfinished prerequisite of `config`, checks the finished ones,
/// and returns where `config`'s networks start. A second process that needs the same
/// warm-up waits for the first one's instead of training into the same folder.
///
/// # Errors
/// If a prerequisite cannot be trained, or a finished one holds another configuration.
pub fn prepare(config: &TrainConfig, options: &RunOptions) -> Result<StartingPoint> {
    let mut start = StartingPoint::Seeded;
    for prerequisite in prerequisites(config, &options.runs_dir)? {
        let Prerequisite { config: warmup, dir } = &prerequisite;
        let wait = || {
            if options.progress {
                eprintln!(
                    "waiting for another process that is training the warm-up {}",
                    dir.display()
                );
            }
        };
        let train = || train_warmup(&prerequisite, warmup, dir, options);
        build_once(dir, || prerequisite.finished(), wait, train)?;
        start = StartingPoint::WarmUp(Box::new(FinishedWarmup::read(dir, warmup)?));
    }
    Ok(start)
}

/// Trains one row: its prerequisites ([`prepare`]), then the row into
/// `<runs>/<profile>/<row>` ([`run_dir`]) from the start they give.
///
/// # Errors
/// A second trainer of the same run (refused before anything is read or written), an
/// existing run directory without `--force`/`--resume`, a bad data directory or manifest, a
/// resumed checkpoint of other settings, a prerequisite that fails, a non-finite loss
/// ([`Error::Diverged`]), or any I/O failure.
pub fn run_row(config: &TrainConfig, options: &RunOptions) -> Result<RunStatus> {
    // Before anything is created, the lock file's folders included.
    crate::train::inputs::check_memory(config)?;
    let dir = run_dir(&options.runs_dir, config);
    let _lock = crate::data::io::lock_or_refuse(&dir, "training a run in")?;
    // The row's own folder is checked before a prerequisite trains for it.
    check_run_dir(&RunDir::new(&dir), config, options)?;
    let start = prepare(config, options)?;
    run_row_in(config, options, &dir, &start)
}

/// Trains (or resumes) the warm-up `warmup` in `dir` to its last step from a seeded start,
/// with periodic checkpoints whatever the row's own options say.
fn train_warmup(
    prerequisite: &Prerequisite,
    warmup: &TrainConfig,
    dir: &Path,
    options: &RunOptions,
) -> Result<()> {
    if options.progress {
        eprintln!("{} (runs once)", prerequisite.describe());
    }
    let warmup_options = RunOptions {
        resume: true,
        force: false,
        stop_after: None,
        checkpoints: Checkpoints::Periodic,
        curve: LearningCurve::Off,
        ..options.clone()
    };
    match run_row_in(warmup, &warmup_options, dir, &StartingPoint::Seeded)? {
        RunStatus::Finished { .. } => Ok(()),
        RunStatus::Stopped { steps } => Err(Error::invalid(
            dir.display().to_string(),
            format!("the warm-up stopped after {steps} of {} steps", warmup.steps),
        )),
    }
}
