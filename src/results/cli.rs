//! The arguments of `monodepth-repro report`.

use std::path::PathBuf;

use crate::train::config::{DEFAULT_RUN_SEED, TrainProfile};

/// Arguments of `report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Which runs to report.
    #[arg(long, value_enum, default_value = "mini")]
    pub profile: TrainProfile,
    /// Where the runs are (their small files are recorded into `--results` first); default
    /// `runs` when it exists, else the report is made from the records alone. A folder
    /// given here must exist.
    #[arg(long)]
    pub runs: Option<PathBuf>,
    /// Where the committed records of the runs are kept and read from.
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Report the runs made with `reproduce --steps N` (runs/<profile>-<N>steps/).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
    /// Report the runs of this seed (another seed than the default's are in
    /// runs/<profile>-seed<N>/).
    #[arg(long, default_value_t = DEFAULT_RUN_SEED)]
    pub seed: u64,
    /// The markdown file whose results section is replaced.
    #[arg(long, default_value = "REPRODUCING.md")]
    pub out: PathBuf,
    /// Where the scale-ratio plot is written.
    #[arg(long, default_value = "docs")]
    pub figures: PathBuf,
    /// Write `--out` and the plot even when they hold something `report` did not write (a
    /// file without a results section is given one; a file that is not text is replaced).
    #[arg(long)]
    pub force: bool,
}
