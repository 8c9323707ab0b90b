//! How a run is carried out, beside its configuration: where its data and folder are,
//! resume or replace, checkpoints, progress and the learning curve. None of it changes a
//! run's results.

use std::path::PathBuf;

use crate::data::split_files::SplitFiles;

/// How a run is carried out (not part of its configuration: none of this changes results).
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The data root; `None`: `data/<preset>-<W>x<H>` under the current directory.
    pub data_dir: Option<PathBuf>,
    /// The split files; `None`: the data root's `splits/{train,val,test}_files.txt`.
    pub splits: Option<SplitFiles>,
    /// Where `<profile>/<row>/` is written.
    pub runs_dir: PathBuf,
    /// Continue from the run directory's last checkpoint.
    pub resume: bool,
    /// Replace an existing run directory.
    pub force: bool,
    /// Stop (as if interrupted) after this many steps, keeping the checkpoint: tests of resume.
    pub stop_after: Option<u64>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Whether checkpoints are written.
    pub checkpoints: Checkpoints,
    /// Whether the run evaluates itself on the validation split as it trains.
    pub curve: LearningCurve,
}

/// Whether a run records its learning curve ([`crate::train::curve`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LearningCurve {
    /// No evaluation before the end.
    Off,
    /// An evaluation on the validation split at step 0 and after every this many steps
    /// (and at the end), appended to `curve.csv`.
    Every(u64),
}

/// Whether a run writes checkpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Checkpoints {
    /// Every `checkpoint_every` steps, at the end, and when stopped (the CLI).
    Periodic,
    /// Never (tests that only need checksums: a motion-map row's checkpoint is ~800 MB).
    Off,
}
