//! The run record: a run folder's files, each with its type and with its writer and parser
//! side by side, and [`RunState`], what a folder holds, judged in one place for rows and
//! warm-ups alike. The training side writes records through [`RunDir`], the results side
//! reads them through it; neither probes a run folder's files itself.
//!
//! # Map
//! | module | what |
//! |---|---|
//! | [`run_dir`] | [`RunDir`]: the folder's file names, a typed read and write of each file, its [`RunKind`] |
//! | [`state`] | [`RunState`] and [`Expected`]: whether a folder is current, and its outcome |
//! | [`group`] | [`RunGroup`]: the folder of a group of runs, written and read |
//! | [`schema`] | [`RecordSchema`]: the version of the record's layout |
//! | [`checksums`] | `checksums.json`: [`RunChecksums`] |
//! | [`metrics`] | `metrics.json`: [`RunMetrics`] |
//! | [`timing`] | `timing.json`: [`Timing`] |
//! | [`divergence`] | `diverged.json`: [`Divergence`] |
//! | [`diagnostics`] | `diagnostics.json`: [`RunDiagnostics`] (its parts' types are in [`crate::diagnostics`]) |
//! | [`loss`] | `loss.csv`: [`LossRow`], its writer and reader |
//! | [`curve`] | `curve.csv`: [`CurvePoint`], its writer and reader |
//! | [`verify`] | [`RunDir::verify`]: a folder's record files whole and consistent, before they are recorded or shown |

pub mod checksums;
pub mod curve;
pub mod diagnostics;
pub mod divergence;
pub mod group;
pub mod loss;
pub mod metrics;
pub mod run_dir;
pub mod schema;
pub mod state;
pub mod timing;
pub mod verify;

pub use checksums::RunChecksums;
pub use curve::CurvePoint;
pub use diagnostics::RunDiagnostics;
pub use divergence::Divergence;
pub use group::{GroupStart, RunGroup};
pub use loss::LossRow;
pub use metrics::RunMetrics;
pub use run_dir::{RunDir, RunKind};
pub use schema::RecordSchema;
pub use state::{Expected, RunState};
pub use timing::Timing;
