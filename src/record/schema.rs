//! [`RecordSchema`]: the version of a record's layout, kept in `checksums.json`. A change to
//! what a record file holds bumps [`RecordSchema::CURRENT`] and says here what the version
//! adds, instead of adding one more optional field that older records lack; readers branch on
//! the version. Schema 1 is the layout of every record made before the version was written,
//! so it is left out of the file (a schema-1 record reads and writes the same bytes as
//! before). The bit lineage of a record (which arithmetic made its numbers) is a separate
//! marker that belongs beside it.
//!
//! | schema | what it holds |
//! |---|---|
//! | 1 | `config.json`, `metrics.json`, `checksums.json`, `timing.json`, `loss.csv`, optionally `diverged.json`, `diagnostics.json`, `curve.csv`, as documented in docs/training.md |

use serde::{Deserialize, Serialize};

/// The version of a record's layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RecordSchema(pub u32);

impl RecordSchema {
    /// The first layout: every record written before the version was.
    pub const FIRST: RecordSchema = RecordSchema(1);
    /// The layout this code writes.
    pub const CURRENT: RecordSchema = RecordSchema::FIRST;

    /// Whether it is [`RecordSchema::FIRST`] (then the file leaves it out).
    pub fn is_first(&self) -> bool {
        *self == RecordSchema::FIRST
    }
}

impl Default for RecordSchema {
    /// A file that names no schema is of the first.
    fn default() -> Self {
        RecordSchema::FIRST
    }
}
