//! What a run folder holds, judged in one place: [`RunDir::state`] against an [`Expected`]
//! configuration, for rows and warm-ups alike. A folder is current when its `config.json`,
//! parsed, is the configuration expected of it; the two are compared as parsed values (the
//! expected one written and read back, so a number's decimal form is read alike on both
//! sides), not as bytes, so that the file's layout can change without making every record
//! stale.

use crate::error::Result;
use crate::record::checksums::RunChecksums;
use crate::record::divergence::Divergence;
use crate::record::run_dir::{RunDir, RunKind};
use crate::train::choices::RunChoices;
use crate::train::config::TrainConfig;
use crate::train::rows::{all_rows, find_rows};
use crate::train::warmup_config::warmup_config;

/// What a run folder holds.
#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    /// No folder, or a folder without a `config.json`.
    Empty,
    /// A current run that has not ended: `config.json` (and perhaps checkpoints) without an
    /// outcome.
    Unfinished,
    /// A current run that trained to its last step and was evaluated: its `checksums.json`.
    Finished(Box<RunChecksums>),
    /// A current run that stopped on a non-finite loss: its `diverged.json`.
    Diverged(Divergence),
    /// A run whose `config.json` is not the expected configuration (an older configuration
    /// or code version, whose file this code may not read); a corrupt file is an error
    /// instead ([`RunDir::holds`]).
    Stale,
}

impl RunState {
    /// Whether it is [`RunState::Finished`].
    pub fn is_finished(&self) -> bool {
        matches!(self, RunState::Finished(_))
    }
}

/// The configuration a folder is judged against.
#[derive(Debug, Clone, Copy)]
pub enum Expected<'a> {
    /// Exactly this one: the run about to be trained, resumed or started from.
    Config(&'a TrainConfig),
    /// What this code resolves for the folder's own run: for a row's folder, its row under
    /// the profile, seed and command-line choices its `config.json` records; for a warm-up's
    /// ([`RunKind::WarmUp`]), the warm-up of some row of the tables under its profile, seed
    /// and device.
    Resolved,
}

impl RunDir {
    /// What the folder holds against `expected`.
    ///
    /// # Errors
    /// A `config.json` that exists but cannot be read, or the outcome file of a current run
    /// (`checksums.json`, `diverged.json`) that does not parse.
    pub fn state(&self, expected: Expected<'_>) -> Result<RunState> {
        if !self.config().is_file() {
            return Ok(RunState::Empty);
        }
        if !self.holds(expected)? {
            return Ok(RunState::Stale);
        }
        Ok(if self.checksums().is_file() {
            RunState::Finished(Box::new(self.read_checksums()?))
        } else if self.diverged().is_file() {
            RunState::Diverged(self.read_divergence()?)
        } else {
            RunState::Unfinished
        })
    }

    /// Whether `config.json` holds the `expected` configuration; `false` when there is none
    /// or it is a configuration this code does not read (another code version's).
    ///
    /// # Errors
    /// A `config.json` that cannot be read, or is corrupt: not JSON (cut short, say), or a
    /// key repeated in one object. A corrupt file is not another version's configuration.
    pub fn holds(&self, expected: Expected<'_>) -> Result<bool> {
        if !self.config().is_file() {
            return Ok(false);
        }
        let path = self.config();
        let bytes = crate::data::io::read(&path)?;
        if let Err(e) = crate::data::json_keys::check_unique_keys(&bytes) {
            return Err(crate::error::Error::parse(
                &path,
                format!("the run's configuration is corrupt (not a whole JSON document): {e}"),
            ));
        }
        let Ok(stored) = serde_json::from_slice::<TrainConfig>(&bytes) else {
            return Ok(false);
        };
        match expected {
            Expected::Config(config) => Ok(same(&stored, config)),
            Expected::Resolved => match self.kind() {
                RunKind::Row if stored.row != self.name() => Err(crate::record::verify::corrupt(
                    &path,
                    format!(
                        "row: expected the folder's row ({}), found {}",
                        self.name(),
                        stored.row
                    ),
                )),
                RunKind::Row => is_resolved_row(&stored),
                RunKind::WarmUp => is_resolved_warmup(&stored),
            },
        }
    }
}

/// Whether `stored` (read from a file) is `expected` as a file would hold it.
fn same(stored: &TrainConfig, expected: &TrainConfig) -> bool {
    serde_json::from_slice::<TrainConfig>(&RunDir::config_bytes(expected))
        .is_ok_and(|written| written == *stored)
}

/// Whether `stored` is what its row, profile and seed resolve to with the choices it records.
fn is_resolved_row(stored: &TrainConfig) -> Result<bool> {
    let Ok(mut rows) = find_rows(std::slice::from_ref(&stored.row)) else {
        return Ok(false);
    };
    let config = TrainConfig::resolve(&rows.remove(0), stored.profile, stored.seed)?;
    Ok(RunChoices::of(stored).apply(config).is_ok_and(|config| same(stored, &config)))
}

/// Whether `stored` is the warm-up of some row of the tables under its profile, seed and
/// device.
fn is_resolved_warmup(stored: &TrainConfig) -> Result<bool> {
    for row in all_rows() {
        let Ok(mut config) = TrainConfig::resolve(&row, stored.profile, stored.seed) else {
            continue;
        };
        config.device = stored.device;
        if warmup_config(&config)?.is_some_and(|warmup| same(stored, &warmup)) {
            return Ok(true);
        }
    }
    Ok(false)
}
