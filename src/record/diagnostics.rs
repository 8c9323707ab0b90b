//! `diagnostics.json`: what a run's test predictions say beyond the metrics. Each part's type
//! lives beside its pure functions in [`crate::diagnostics`]; this is the file that holds them.

use serde::{Deserialize, Serialize};

use crate::diagnostics::{ComponentActivity, DepthBounds, MaskTruth, Saturation, TruthRegions};
use crate::ops::metrics::DepthErrors;

/// The content of `diagnostics.json` ([`crate::record::RunDir::diagnostics`]): what the test predictions
/// say about the run beyond the metrics. Not checksummed: it is a function of the
/// predictions, whose checksum is in `checksums.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunDiagnostics {
    /// The row id.
    pub row: String,
    /// The depths the row's representation can output.
    pub bounds: DepthBounds,
    /// Where the test predictions lie against those bounds.
    pub saturation: Saturation,
    /// The layout prior's metrics on the same test images: the per-pixel mean of the
    /// training ground truth, median-scaled per image ([`crate::train::reference`]).
    pub layout_prior: DepthErrors,
    /// The test predictions' errors on moving objects and near depth edges against the rest
    /// (synthetic data only; `None` on real KITTI).
    pub regions: Option<TruthRegions>,
    /// What the brightness transform, the uncertainty map and the motion map did
    /// ([`crate::train::components`]); absent for rows with none of them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<ComponentActivity>,
    /// Auto-masking, min reprojection and depth consistency against the truth
    /// ([`crate::train::mask_truth`]); absent for rows with none of them, on real KITTI, and
    /// in runs recorded before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masks: Option<MaskTruth>,
}
