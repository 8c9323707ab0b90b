//! `diverged.json`: where a run stopped on a non-finite loss. Present iff it did.

use serde::{Deserialize, Serialize};

/// The content of `diverged.json` ([`crate::record::RunDir::diverged`]), written when a run stops on a
/// non-finite loss.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Divergence {
    /// The first step whose loss was not finite.
    pub step: u64,
    /// The first non-finite term.
    pub term: String,
    /// Its value as text (`NaN`, `inf`).
    pub value: String,
}
