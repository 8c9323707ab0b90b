//! `checksums.json`: the sha256 of a finished run's weights, test predictions and metrics
//! file, and the CPU it computed on. Present iff the run finished.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::record::schema::RecordSchema;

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
    /// The layout of the record ([`RecordSchema`]); left out for the first.
    #[serde(default, skip_serializing_if = "RecordSchema::is_first")]
    pub schema: RecordSchema,
}

impl RunChecksums {
    /// Reads `path` and checks that each sha256 is 64 lower-case hex digits (a hand-edited or
    /// truncated record is refused with its file and field, not sliced into a panic).
    ///
    /// # Errors
    /// An unreadable or unparseable file, or a value that is not a sha256.
    pub fn read(path: &Path) -> Result<RunChecksums> {
        let checksums: RunChecksums = crate::data::io::read_json(path)?;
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
        if checksums.schema > RecordSchema::CURRENT {
            return Err(Error::invalid(
                path.display().to_string(),
                format!(
                    "field `schema`: expected a record layout this version reads (at most {}), found {} (written by a newer version)",
                    RecordSchema::CURRENT.0,
                    checksums.schema.0
                ),
            ));
        }
        Ok(checksums)
    }
}
