//! The row types and their reader.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// How the network output becomes depth (paper section 3.1, eqs. 1-3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Representation {
    /// R rows: depth = 1/x.
    Disparity,
    /// S rows: monodepth2's sigmoid scaled to disparity in [1/100, 1/0.1].
    ScaledDisparity,
    /// L, M, D, C rows ("log"): depth = softplus(x).
    Softplus,
}

/// Occlusion handling (paper Table 2, column Occ).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Occlusion {
    /// No occlusion handling: the photometric error is averaged over the sources.
    None,
    /// MR: per-pixel minimum reprojection over the sources.
    MinReprojection,
    /// DC: the depth-consistency mask.
    DepthConsistency,
    /// M+D: both.
    Both,
}

/// The depth encoder (paper Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DepthEncoder {
    /// ResNet-18.
    Resnet18,
    /// ResNet-50.
    Resnet50,
    /// ResNet-101.
    Resnet101,
    /// Deformable ResNet-18.
    Deresnet18,
    /// Deformable ResNet-50.
    Deresnet50,
    /// Deformable ResNet-101.
    Deresnet101,
    /// EfficientNet-B0.
    EfficientnetB0,
    /// EfficientNet-B1.
    EfficientnetB1,
    /// EfficientNet-B2.
    EfficientnetB2,
    /// EfficientNet-B4.
    EfficientnetB4,
}

/// The paper's seven metrics for a row, as printed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperMetrics {
    /// ARD.
    pub abs_rel: f64,
    /// SRD.
    pub sq_rel: f64,
    /// RMSE.
    pub rmse: f64,
    /// RMSE log.
    pub rmse_log: f64,
    /// delta < 1.25.
    pub a1: f64,
    /// delta < 1.25^2.
    pub a2: f64,
    /// delta < 1.25^3.
    pub a3: f64,
}

/// The settings of one experiment in the paper's vocabulary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExperimentRow {
    /// Repr.
    pub representation: Representation,
    /// Illumination: aI + b.
    pub brightness_transform: bool,
    /// Illumination: depth-error weighted SSIM.
    pub dw_ssim: bool,
    /// Occ.
    pub occlusion: Occlusion,
    /// Dynamic object: auto-masking.
    pub auto_mask: bool,
    /// Dynamic object: uncertainty.
    pub uncertainty: bool,
    /// Dynamic object: motion map.
    pub motion_map: bool,
    /// The depth encoder (the pose network is always ResNet-18).
    pub depth_encoder: DepthEncoder,
}

/// One row of a paper table: its id, settings and the paper's numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableRow {
    /// The paper's id (`M3`, `ResNet-50`, ...).
    pub id: String,
    /// The resolved settings (Table 3 rows: their base row with another encoder).
    pub settings: ExperimentRow,
    /// The paper's metrics.
    pub paper: PaperMetrics,
    /// Table 3 only: the base row.
    pub base: Option<String>,
    /// The first row in paper order (Table 2, then Table 3) with the same settings, when this
    /// row is not that first row: M0 and M1 repeat L1 and L2, Table 3's ResNet-18 repeats M3,
    /// and the paper prints the same numbers for each pair. Such a row is that row's run,
    /// trained and recorded once under that row's id ([`TableRow::run_id`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub same_run_as: Option<String>,
    /// Table 3 only: the paper's epochs column, as printed.
    pub paper_epochs: Option<String>,
    /// Table 3 only: the paper's FPS.
    pub paper_fps: Option<f64>,
    /// A remark on the row (typos in the paper, duplicates).
    pub note: Option<String>,
}

/// A paper table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// 2 or 3.
    pub table: u32,
    /// What the table studies.
    pub title: String,
    /// Rows in paper order.
    pub rows: Vec<TableRow>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable {
    table: u32,
    title: String,
    rows: Vec<serde_json::Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable2Row {
    id: String,
    paper: PaperMetrics,
    note: Option<String>,
    representation: Representation,
    brightness_transform: bool,
    dw_ssim: bool,
    occlusion: Occlusion,
    auto_mask: bool,
    uncertainty: bool,
    motion_map: bool,
    depth_encoder: DepthEncoder,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTable3Row {
    id: String,
    base: String,
    depth_encoder: DepthEncoder,
    paper_epochs: String,
    paper_fps: f64,
    paper: PaperMetrics,
    note: Option<String>,
}

/// Reads a table file. Table 3 rows name a `base` row of `table2` (M3 in the paper).
///
/// # Errors
/// I/O, JSON syntax, an unknown or missing field (named with the row id), a duplicate id,
/// an unknown base row, or an impossible combination of settings (see
/// [`ExperimentRow::validate`]).
pub fn load_table(path: &Path, table2: Option<&Table>) -> Result<Table> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
    parse_table(&text, path, table2)
}

/// Parses a table file's text; `path` is used in messages.
pub fn parse_table(text: &str, path: &Path, table2: Option<&Table>) -> Result<Table> {
    let file = path.display().to_string();
    let raw: RawTable =
        serde_path_to_error::deserialize(&mut serde_json::Deserializer::from_str(text))
            .map_err(|e| Error::parse(path, format!("field `{}`: {}", e.path(), e.inner())))?;
    let mut rows = Vec::new();
    for (index, value) in raw.rows.iter().enumerate() {
        let label = match value.get("id").and_then(|id| id.as_str()) {
            Some(id) => format!("{file}: row {id}"),
            None => format!("{file}: row #{index} (no id)"),
        };
        let field_error = |e: serde_path_to_error::Error<serde_json::Error>| {
            Error::invalid(&label, format!("field `{}`: {}", e.path(), e.inner()))
        };
        let row = if raw.table == 3 {
            let r: RawTable3Row = serde_path_to_error::deserialize(value).map_err(field_error)?;
            let base =
                table2.and_then(|t| t.rows.iter().find(|b| b.id == r.base)).ok_or_else(|| {
                    Error::invalid(&label, format!("field `base`: no row `{}` in Table 2", r.base))
                })?;
            let settings = ExperimentRow { depth_encoder: r.depth_encoder, ..base.settings };
            TableRow {
                id: r.id,
                settings,
                paper: r.paper,
                same_run_as: first_with(settings, table2, &rows),
                base: Some(r.base),
                paper_epochs: Some(r.paper_epochs),
                paper_fps: Some(r.paper_fps),
                note: r.note,
            }
        } else {
            let r: RawTable2Row = serde_path_to_error::deserialize(value).map_err(field_error)?;
            let settings = ExperimentRow {
                representation: r.representation,
                brightness_transform: r.brightness_transform,
                dw_ssim: r.dw_ssim,
                occlusion: r.occlusion,
                auto_mask: r.auto_mask,
                uncertainty: r.uncertainty,
                motion_map: r.motion_map,
                depth_encoder: r.depth_encoder,
            };
            TableRow {
                id: r.id,
                settings,
                paper: r.paper,
                base: None,
                same_run_as: first_with(settings, None, &rows),
                paper_epochs: None,
                paper_fps: None,
                note: r.note,
            }
        };
        row.settings.validate().map_err(|message| Error::invalid(&label, message))?;
        if rows.iter().any(|existing: &TableRow| existing.id == row.id) {
            return Err(Error::invalid(&label, "the row id appears twice"));
        }
        rows.push(row);
    }
    Ok(Table { table: raw.table, title: raw.title, rows })
}

/// The id of the first row of `table2` and then `earlier` whose settings are `settings`.
fn first_with(
    settings: ExperimentRow,
    table2: Option<&Table>,
    earlier: &[TableRow],
) -> Option<String> {
    let table2 = table2.map(|t| t.rows.as_slice()).unwrap_or_default();
    table2.iter().chain(earlier).find(|row| row.settings == settings).map(|row| row.id.clone())
}

impl TableRow {
    /// The id under which this row's run is trained and recorded: the row whose settings it
    /// shares ([`TableRow::same_run_as`]), or its own.
    pub fn run_id(&self) -> &str {
        self.same_run_as.as_deref().unwrap_or(&self.id)
    }
}

impl ExperimentRow {
    /// Rejects combinations the paper rules out.
    ///
    /// # Errors
    /// Auto-masking together with the brightness transform or with uncertainty: the paper
    /// (section 4.2, "Technical Issues") reports that these weightings make the network learn
    /// a mask that excludes every pixel, and never combines them.
    pub fn validate(&self) -> std::result::Result<(), String> {
        if self.auto_mask && self.brightness_transform {
            return Err("fields `auto_mask` and `brightness_transform`: the paper never combines auto-masking with the brightness transform (the network learns to mask out every pixel)".into());
        }
        if self.auto_mask && self.uncertainty {
            return Err("fields `auto_mask` and `uncertainty`: the paper never combines auto-masking with uncertainty (the network learns to mask out every pixel)".into());
        }
        Ok(())
    }
}
