//! Every row's result as its record holds it ([`collect`]): the input of the report's tables,
//! figures, comparisons and verdicts.

use std::path::Path;

use crate::error::Result;
use crate::experiment::TableRow;
use crate::record::{Divergence, Expected, RunChecksums, RunDir, RunMetrics, RunState, Timing};
use crate::train::rows::all_rows;

/// One row's results, if its run finished.
#[derive(Debug, Clone)]
pub struct RowResult {
    /// The paper row.
    pub row: TableRow,
    /// Metrics, checksums and timing of a finished run.
    pub run: Option<(RunMetrics, RunChecksums, Option<Timing>)>,
    /// Where an unfinished run stopped on a non-finite loss.
    pub diverged: Option<Divergence>,
    /// The row's folder holds a run of another configuration than this code resolves (an
    /// older version): neither its metrics nor its divergence are shown.
    pub stale: bool,
}

impl RowResult {
    /// Whether the finished run's seven metrics equal the constant-depth baseline's: its
    /// test predictions are constant per image (median scaling turns any constant into each
    /// image's median ground truth), so the row learnt nothing the metrics can see.
    pub fn constant_depth(&self) -> bool {
        self.run.as_ref().is_some_and(|(m, _, _)| m.metrics == m.constant_depth_baseline)
    }
}

/// Reads every row's record in `results/<group>/` (a profile name, or
/// `<profile>-<N>steps`; the same layout as `runs/`): the record of its run's row
/// ([`TableRow::run_id`]; Table 3's ResNet-18 is M3's record).
///
/// # Errors
/// A finished run whose files do not parse.
pub fn collect(results: &Path, group: &str) -> Result<Vec<RowResult>> {
    all_rows()
        .into_iter()
        .map(|row| {
            let dir = RunDir::new(results.join(group).join(row.run_id()));
            let (mut run, mut diverged) = (None, None);
            match dir.state(Expected::Resolved)? {
                RunState::Stale => {
                    return Ok(RowResult { row, run, diverged, stale: true });
                }
                RunState::Finished(checksums) => {
                    dir.verify()?;
                    run = Some((dir.read_metrics()?, *checksums, dir.read_timing()?));
                }
                RunState::Diverged(divergence) => {
                    dir.verify()?;
                    diverged = Some(divergence);
                }
                RunState::Empty | RunState::Unfinished => {}
            }
            Ok(RowResult { row, run, diverged, stale: false })
        })
        .collect()
}
