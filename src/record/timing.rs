//! `timing.json`: the wall and CPU time of a run (not deterministic: kept out of the
//! checksums, and the one record file that may differ when a run is trained again).

use serde::{Deserialize, Serialize};

use crate::train::spent::Spent;

/// Wall and CPU times of a run, seconds (not deterministic; kept out of the checksums).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Training steps run by this invocation.
    pub steps_run: u64,
    /// Their wall time.
    pub train_seconds: f64,
    /// Mean wall time per step.
    pub seconds_per_step: f64,
    /// Prediction and metrics.
    pub eval_seconds: f64,
    /// Everything the run spent on its kept steps and its evaluation, over all invocations
    /// (learning-curve evaluations included). `None` in a record written before it was kept
    /// (2026-12-22), or for a run resumed from a checkpoint written before.
    #[serde(default)]
    pub spent: Option<Spent>,
}
