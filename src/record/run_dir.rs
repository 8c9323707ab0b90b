//! A run's folder on disk as a type: its file names in one place, a typed read and write of
//! every record file, and [`RunDir::state`], what the folder holds
//! ([`crate::record::state`]). `runs/<group>/<row>/`, `runs/<group>/warmup/<name>/` and their
//! committed records under `results/` share this layout.

use std::path::{Path, PathBuf};

use crate::data::io::{read_json, read_text, write_atomic};
use crate::error::{Error, Result};
use crate::record::checksums::RunChecksums;
use crate::record::curve::{CurvePoint, curve_csv, parse_curve_csv};
use crate::record::diagnostics::RunDiagnostics;
use crate::record::divergence::Divergence;
use crate::record::loss::{LossRow, loss_csv, loss_totals};
use crate::record::metrics::RunMetrics;
use crate::record::timing::Timing;
use crate::train::config::TrainConfig;

/// Which kind of run a folder holds, by where it lies: a warm-up's folder is in a group's
/// [`RunDir::WARMUPS`] folder, every other one is a row's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunKind {
    /// A row of the tables (`<group>/<row>/`).
    Row,
    /// A shared warm-up (`<group>/warmup/<name>/`, [`crate::train::warmup`]).
    WarmUp,
}

/// One run's folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    path: PathBuf,
}

impl RunDir {
    /// The resolved configuration ([`crate::train::TrainConfig`], `config_file` layout).
    pub const CONFIG: &'static str = "config.json";
    /// Step, learning rate, total and every term.
    pub const LOSS: &'static str = "loss.csv";
    /// The seven metrics, scale ratios and the baseline.
    pub const METRICS: &'static str = "metrics.json";
    /// sha256 of weights, predictions and metrics: present iff the run finished.
    pub const CHECKSUMS: &'static str = "checksums.json";
    /// Wall times (not deterministic; not checksummed).
    pub const TIMING: &'static str = "timing.json";
    /// Present iff the run stopped on a non-finite loss.
    pub const DIVERGED: &'static str = "diverged.json";
    /// The test predictions against the representation's bounds (not checksummed).
    pub const DIAGNOSTICS: &'static str = "diagnostics.json";
    /// The learning curve (present only for runs trained with `--curve-every`).
    pub const CURVE: &'static str = "curve.csv";
    /// The folder of a group that holds its warm-ups' folders.
    pub const WARMUPS: &'static str = "warmup";
    /// The small files a committed record keeps, in this order.
    pub const RECORD_FILES: [&'static str; 8] = [
        Self::CONFIG,
        Self::METRICS,
        Self::CHECKSUMS,
        Self::TIMING,
        Self::LOSS,
        Self::DIVERGED,
        Self::DIAGNOSTICS,
        Self::CURVE,
    ];

    /// The run folder at `path`.
    pub fn new(path: impl Into<PathBuf>) -> RunDir {
        RunDir { path: path.into() }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `config.json`.
    pub fn config(&self) -> PathBuf {
        self.path.join(Self::CONFIG)
    }

    /// `loss.csv`.
    pub fn loss(&self) -> PathBuf {
        self.path.join(Self::LOSS)
    }

    /// `metrics.json`.
    pub fn metrics(&self) -> PathBuf {
        self.path.join(Self::METRICS)
    }

    /// `checksums.json`.
    pub fn checksums(&self) -> PathBuf {
        self.path.join(Self::CHECKSUMS)
    }

    /// `timing.json`.
    pub fn timing(&self) -> PathBuf {
        self.path.join(Self::TIMING)
    }

    /// `diverged.json`.
    pub fn diverged(&self) -> PathBuf {
        self.path.join(Self::DIVERGED)
    }

    /// `diagnostics.json`.
    pub fn diagnostics(&self) -> PathBuf {
        self.path.join(Self::DIAGNOSTICS)
    }

    /// `curve.csv`.
    pub fn curve(&self) -> PathBuf {
        self.path.join(Self::CURVE)
    }

    /// `depth_<i>.png`, the i-th colour-mapped test prediction.
    pub fn depth_png(&self, i: usize) -> PathBuf {
        self.path.join(format!("depth_{i}.png"))
    }

    /// Whether the run ended: finished or diverged (whatever its configuration).
    pub fn ended(&self) -> bool {
        self.checksums().is_file() || self.diverged().is_file()
    }

    /// Whether the run finished: `checksums.json` exists (whatever its configuration).
    pub fn finished(&self) -> bool {
        self.checksums().is_file()
    }

    /// Whether `other` holds the same record files with the same bytes, `timing.json` aside
    /// (a file missing from both is the same).
    pub fn same_results_as(&self, other: &RunDir) -> bool {
        Self::RECORD_FILES.iter().filter(|f| **f != Self::TIMING).all(|f| {
            let (a, b) = (self.path.join(f), other.path.join(f));
            match (a.is_file(), b.is_file()) {
                (true, true) => crate::data::io::read(&a).ok() == crate::data::io::read(&b).ok(),
                (false, false) => true,
                _ => false,
            }
        })
    }

    /// Copies the record files ([`RunDir::RECORD_FILES`]) of this run into `record`,
    /// removing those the run does not have (such as a divergence a later run cleared).
    ///
    /// # Errors
    /// An unreadable run file or an unwritable record.
    pub fn copy_record_to(&self, record: &RunDir) -> Result<()> {
        crate::data::io::create_dir_all(&record.path)?;
        for file in Self::RECORD_FILES {
            let (from, to) = (self.path.join(file), record.path.join(file));
            if from.is_file() {
                write_atomic(&to, &crate::data::io::read(&from)?)?;
            } else if to.is_file() {
                std::fs::remove_file(&to).map_err(|e| Error::io(&to, "removing", e))?;
            }
        }
        Ok(())
    }

    /// A row's run or a warm-up's, by the folder's place ([`RunKind`]).
    pub fn kind(&self) -> RunKind {
        match self.path.parent().and_then(Path::file_name) {
            Some(parent) if parent == Self::WARMUPS => RunKind::WarmUp,
            _ => RunKind::Row,
        }
    }

    /// The folder's name (the row id, or the warm-up's name).
    pub fn name(&self) -> String {
        self.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
    }

    /// `config.json` as written: the configuration's bytes (what [`RunDir::write_config`]
    /// writes for it).
    pub fn config_bytes(config: &TrainConfig) -> Vec<u8> {
        serde_json::to_vec_pretty(config).expect("a configuration serialises")
    }

    /// Writes `config.json`.
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_config(&self, config: &TrainConfig) -> Result<()> {
        write_atomic(&self.config(), &Self::config_bytes(config))
    }

    /// Reads `config.json`.
    ///
    /// # Errors
    /// A missing or unreadable file, or one that is not a configuration of this code.
    pub fn read_config(&self) -> Result<TrainConfig> {
        read_json(&self.config())
    }

    /// Writes `metrics.json` and returns its bytes (whose sha256 `checksums.json` holds).
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_metrics(&self, metrics: &RunMetrics) -> Result<Vec<u8>> {
        let bytes = serde_json::to_vec_pretty(metrics).expect("metrics serialise");
        write_atomic(&self.metrics(), &bytes)?;
        Ok(bytes)
    }

    /// Reads `metrics.json`.
    ///
    /// # Errors
    /// A missing, unreadable or unparseable file.
    pub fn read_metrics(&self) -> Result<RunMetrics> {
        read_json(&self.metrics())
    }

    /// Writes `checksums.json`.
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_checksums(&self, checksums: &RunChecksums) -> Result<()> {
        write_atomic(&self.checksums(), &pretty(checksums))
    }

    /// Reads `checksums.json` ([`RunChecksums::read`]: every sha256 checked).
    ///
    /// # Errors
    /// A missing, unreadable or unparseable file, or a value that is not a sha256.
    pub fn read_checksums(&self) -> Result<RunChecksums> {
        RunChecksums::read(&self.checksums())
    }

    /// Writes `timing.json`.
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_timing(&self, timing: &Timing) -> Result<()> {
        write_atomic(&self.timing(), &pretty(timing))
    }

    /// Reads `timing.json`; `None` when there is none.
    ///
    /// # Errors
    /// An unreadable or unparseable file.
    pub fn read_timing(&self) -> Result<Option<Timing>> {
        let path = self.timing();
        if !path.is_file() {
            return Ok(None);
        }
        read_json(&path).map(Some).map_err(|e| match e {
            Error::Parse { path, message } => {
                Error::Parse { path, message: format!("expected a run's timing: {message}") }
            }
            other => other,
        })
    }

    /// Writes `diverged.json`.
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_divergence(&self, divergence: &Divergence) -> Result<()> {
        write_atomic(&self.diverged(), &pretty(divergence))
    }

    /// Reads `diverged.json`.
    ///
    /// # Errors
    /// A missing, unreadable or unparseable file.
    pub fn read_divergence(&self) -> Result<Divergence> {
        read_json(&self.diverged())
    }

    /// Writes `diagnostics.json`.
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_diagnostics(&self, diagnostics: &RunDiagnostics) -> Result<()> {
        write_atomic(&self.diagnostics(), &pretty(diagnostics))
    }

    /// Reads `diagnostics.json`; `None` when there is none (a run recorded before it).
    ///
    /// # Errors
    /// An unreadable or unparseable file.
    pub fn read_diagnostics(&self) -> Result<Option<RunDiagnostics>> {
        let path = self.diagnostics();
        path.is_file().then(|| read_json(&path)).transpose()
    }

    /// Writes `loss.csv` with the terms `names` ([`loss_csv`]).
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_loss(&self, names: &[&str], rows: &[LossRow]) -> Result<()> {
        write_atomic(&self.loss(), loss_csv(names, rows).as_bytes())
    }

    /// `(step, total)` of every line of `loss.csv` ([`loss_totals`]).
    ///
    /// # Errors
    /// A missing or unreadable file, or a line that does not parse.
    pub fn read_loss_totals(&self) -> Result<Vec<(u64, f64)>> {
        loss_totals(&self.loss())
    }

    /// Writes `curve.csv` ([`curve_csv`]).
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_curve(&self, points: &[CurvePoint]) -> Result<()> {
        write_atomic(&self.curve(), curve_csv(points).as_bytes())
    }

    /// Reads `curve.csv` ([`parse_curve_csv`]).
    ///
    /// # Errors
    /// A missing, unreadable or malformed file.
    pub fn read_curve(&self) -> Result<Vec<CurvePoint>> {
        let path = self.curve();
        parse_curve_csv(&path, &read_text(&path)?)
    }
}

/// A record file's JSON, as every run writes it.
fn pretty(value: &impl serde::Serialize) -> Vec<u8> {
    serde_json::to_vec_pretty(value).expect("a record serialises")
}
