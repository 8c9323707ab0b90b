//! What a run does to its folder before its first step: the refusals that keep a run from
//! overwriting another ([`check_run_dir`]) and the replacement or continuation of what is
//! there ([`start_run_dir`]). Whether the folder's run is the one expected is the record
//! layer's judgment ([`crate::record::state`]).

use crate::error::{Error, Result};
use crate::record::{Expected, RunDir};
use crate::train::config::TrainConfig;
use crate::train::run_options::RunOptions;

/// Refuses to overwrite a run (without `--force`) and checks that a resumed run's
/// configuration is this one; writes nothing.
///
/// # Errors
/// A run in `run` without `--force`/`--resume`, or a resumed run of another configuration.
pub(crate) fn check_run_dir(
    run: &RunDir,
    config: &TrainConfig,
    options: &RunOptions,
) -> Result<()> {
    if options.force || !run.path().exists() {
        return Ok(());
    }
    if options.resume {
        if run.config().is_file() && !run.holds(Expected::Config(config))? {
            return Err(Error::invalid(
                run.config().display().to_string(),
                "expected the configuration of the run being resumed, found a different one (other profile, steps or code version); use --force to start over",
            ));
        }
        return Ok(());
    }
    Err(Error::invalid(
        run.path().display().to_string(),
        if run.finished() {
            "a finished run exists here; use --force to train it again"
        } else {
            "an unfinished run exists here; use --resume to continue it or --force to start over"
        },
    ))
}

/// Makes `run` the run's folder once training is about to start: replaces it (`--force`),
/// drops a resumed run's earlier outcome, writes `config.json`.
///
/// # Errors
/// An I/O failure.
pub(crate) fn start_run_dir(
    run: &RunDir,
    config: &TrainConfig,
    options: &RunOptions,
) -> Result<()> {
    let dir = run.path();
    if dir.exists() {
        if options.force {
            std::fs::remove_dir_all(dir).map_err(|e| Error::io(dir, "removing", e))?;
        } else {
            // The resumed run writes its own outcome: new checksums, or a new divergence.
            std::fs::remove_file(run.checksums()).ok();
            std::fs::remove_file(run.diverged()).ok();
        }
    }
    run.write_config(config)
}
