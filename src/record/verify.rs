//! A run folder's record files checked whole and consistent ([`RunDir::verify`]) before
//! `report` copies them into `results/` or renders them: a truncated, hand-edited or
//! mismatched file is refused naming the file and the field, and is never recorded over a
//! good record nor shown as a result.

use crate::error::{Error, Result};
use crate::record::loss::parse_loss_csv;
use crate::record::run_dir::{RunDir, RunKind};
use crate::train::config::TrainConfig;

impl RunDir {
    /// Checks the record files of this folder ([`RunDir::RECORD_FILES`]) as a record must
    /// be: each parses strictly (no unknown field at any depth, no repeated key, finite
    /// numbers); `config.json` names the folder's row (a row's folder) or its row starts the
    /// folder's name (a warm-up's); `metrics.json` and `diagnostics.json` name the same row,
    /// and the metrics the configuration's profile, seed and steps; the sha256 of
    /// `metrics.json` is the one `checksums.json` holds; `loss.csv` has one line per step
    /// trained (every step of a finished run, the steps before a divergence) with the
    /// configuration's terms; `curve.csv`, when there is one, has at least one point, all
    /// finite. Returns the configuration.
    ///
    /// # Errors
    /// The first file that breaks a rule, named with the field or line: such a folder is
    /// corrupt, not a run of another configuration.
    pub fn verify(&self) -> Result<TrainConfig> {
        let config = self.read_config()?;
        let name = self.name();
        let named = match self.kind() {
            RunKind::Row => config.row == name,
            RunKind::WarmUp => name.starts_with(&format!("{}-", config.row)),
        };
        if !named {
            return Err(corrupt(
                self.config(),
                format!("row: expected the folder's row ({name}), found {}", config.row),
            ));
        }
        let steps_trained = self.verify_outcome(&config)?;
        if let Some(steps) = steps_trained {
            self.verify_loss(&config, steps)?;
        }
        if let Some(diagnostics) = self.read_diagnostics()?
            && diagnostics.row != config.row
        {
            return Err(corrupt(
                self.diagnostics(),
                format!("row: expected {}, found {}", config.row, diagnostics.row),
            ));
        }
        self.read_timing()?;
        if self.curve().is_file() {
            self.verify_curve()?;
        }
        Ok(config)
    }

    /// The outcome files of an ended run (`checksums.json` and `metrics.json`, or
    /// `diverged.json`) checked against `config`; the number of steps its `loss.csv` must
    /// have, or `None` for a run that has not ended.
    fn verify_outcome(&self, config: &TrainConfig) -> Result<Option<u64>> {
        if self.diverged().is_file() {
            return Ok(Some(self.read_divergence()?.step));
        }
        if !self.checksums().is_file() {
            return Ok(None);
        }
        let checksums = self.read_checksums()?;
        let path = self.metrics();
        let bytes = crate::data::io::read(&path)?;
        let metrics: crate::record::RunMetrics = crate::data::io::parse_json(&path, &bytes)?;
        let sha256 = crate::determinism::checksum_bytes(&bytes);
        if sha256 != checksums.metrics {
            return Err(corrupt(
                &path,
                format!(
                    "expected the file whose sha256 checksums.json holds ({}), found a file whose sha256 is {sha256}: it was changed after the run wrote it",
                    checksums.metrics
                ),
            ));
        }
        let expected = [
            ("row", config.row.clone(), metrics.row.clone()),
            ("profile", config.profile.name().to_string(), metrics.profile.clone()),
            ("seed", config.seed.to_string(), metrics.seed.to_string()),
            ("steps", config.steps.to_string(), metrics.steps.to_string()),
        ];
        for (field, want, found) in expected {
            if want != found {
                return Err(corrupt(
                    &path,
                    format!("{field}: expected {want} (config.json's), found {found}"),
                ));
            }
        }
        Ok(Some(config.steps))
    }

    /// `loss.csv`: `steps` lines, with the configuration's terms.
    fn verify_loss(&self, config: &TrainConfig, steps: u64) -> Result<()> {
        let path = self.loss();
        let (names, rows) = parse_loss_csv(&path, &crate::data::io::read_text(&path)?)?;
        let terms = crate::train::supervision::Supervision::term_names(config);
        if names != terms {
            return Err(corrupt(
                &path,
                format!(
                    "line 1: expected the terms {} of config.json's loss, found {}",
                    terms.join(","),
                    names.join(",")
                ),
            ));
        }
        if rows.len() as u64 != steps {
            return Err(corrupt(
                &path,
                format!(
                    "expected {steps} lines of steps (the steps the run trained), found {}",
                    rows.len()
                ),
            ));
        }
        Ok(())
    }

    /// `curve.csv`: at least one point, every number finite.
    fn verify_curve(&self) -> Result<()> {
        let points = self.read_curve()?;
        if points.is_empty() {
            return Err(corrupt(self.curve(), "expected at least one point, found none".into()));
        }
        for point in &points {
            let values = [
                point.abs_rel,
                point.a1,
                point.rmse,
                point.baseline_abs_rel,
                point.ratio_median,
                point.median_depth,
            ];
            if values.iter().any(|v| !v.is_finite()) || !point.bound_share.is_finite() {
                return Err(corrupt(
                    self.curve(),
                    format!(
                        "step {}: expected finite numbers, found a NaN or infinity",
                        point.step
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// An [`Error::Invalid`] calling the record file `path` corrupt.
pub(crate) fn corrupt(path: impl AsRef<std::path::Path>, message: String) -> Error {
    Error::invalid(format!("{} (a corrupt record file)", path.as_ref().display()), message)
}
