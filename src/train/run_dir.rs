//! A run's folder on disk as a type: its file names in one place and [`RunDir::state`], what
//! the folder holds. `runs/<group>/<row>/`, `runs/<group>/warmup/<row>-<N>steps/` and their
//! committed records under `results/` share this layout.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// What a run folder holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunState {
    /// No folder, or a folder without a `config.json`.
    Empty,
    /// A run of this code that has not ended: `config.json` (and perhaps checkpoints) without
    /// an outcome.
    Unfinished,
    /// A run of this code that trained to its last step and was evaluated.
    Finished,
    /// A run of this code that stopped on a non-finite loss.
    Diverged,
    /// A run whose `config.json` is not what its row, profile, seed and steps resolve to now
    /// (an older configuration or code version), or does not parse.
    Stale,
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

    /// What the folder holds.
    ///
    /// # Errors
    /// If `config.json` exists but cannot be read.
    pub fn state(&self) -> Result<RunState> {
        if !self.config().is_file() {
            return Ok(RunState::Empty);
        }
        if !crate::train::run::run_is_current(&self.path)? {
            return Ok(RunState::Stale);
        }
        Ok(if self.checksums().is_file() {
            RunState::Finished
        } else if self.diverged().is_file() {
            RunState::Diverged
        } else {
            RunState::Unfinished
        })
    }
}

/// sha256 values of a finished run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunChecksums {
    /// The final weights (sorted per-tensor checksums of every parameter and statistic).
    pub weights: String,
    /// All test predictions (disparity at the training resolution), in split order.
    pub predictions: String,
    /// The bytes of `metrics.json`.
    pub metrics: String,
    /// The CPU the run computed on ([`crate::train::fingerprint::cpu_fingerprint`]).
    pub cpu: String,
    /// The file the depth encoder started from, when it started from ImageNet weights
    /// ([`crate::train::config::EncoderInit::Pretrained`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_encoder_weights: Option<String>,
    /// The file the pose encoder started from, when it started from ImageNet weights.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose_encoder_weights: Option<String>,
}

impl RunChecksums {
    /// Reads `path` and checks that each sha256 is 64 lower-case hex digits (a hand-edited or
    /// truncated record is refused with its file and field, not sliced into a panic).
    ///
    /// # Errors
    /// An unreadable or unparseable file, or a value that is not a sha256.
    pub fn read(path: &Path) -> Result<RunChecksums> {
        let bytes = crate::data::io::read(path)?;
        let checksums: RunChecksums =
            serde_json::from_slice(&bytes).map_err(|e| Error::parse(path, e.to_string()))?;
        let starting = [
            ("depth_encoder_weights", &checksums.depth_encoder_weights),
            ("pose_encoder_weights", &checksums.pose_encoder_weights),
        ];
        for (field, value) in [
            ("weights", &checksums.weights),
            ("predictions", &checksums.predictions),
            ("metrics", &checksums.metrics),
        ]
        .into_iter()
        .chain(starting.into_iter().filter_map(|(f, v)| v.as_ref().map(|v| (f, v))))
        {
            let hex = value.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b));
            if value.len() != 64 || !hex {
                return Err(Error::invalid(
                    path.display().to_string(),
                    format!(
                        "field `{field}`: expected a sha256 of 64 lower-case hex digits, found {value:?}"
                    ),
                ));
            }
        }
        Ok(checksums)
    }
}
