//! The figures of a report section, each a [`FigureKind`] with its file name, its
//! alternative text and its drawing from the section's data ([`crate::plots`]).

use crate::error::Result;
use crate::results::section::Section;

/// One figure of a section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureKind {
    /// Scale ratios per row (the paper's Fig. 4).
    ScaleRatios,
    /// The total loss per step of the Table 2 rows.
    LossCurvesTable2,
    /// The total loss per step of the Table 3 rows.
    LossCurvesTable3,
    /// The paper's ablations, paper vs ours.
    Ablations,
    /// Validation abs_rel per step.
    LearningCurves,
    /// The pre-registered comparisons with their intervals.
    Forest,
}

impl FigureKind {
    /// Every figure, in the order the section links them.
    pub const ALL: [FigureKind; 6] = [
        FigureKind::ScaleRatios,
        FigureKind::LossCurvesTable2,
        FigureKind::LossCurvesTable3,
        FigureKind::Ablations,
        FigureKind::LearningCurves,
        FigureKind::Forest,
    ];

    /// The file name (without `.png`) of this figure of `group`.
    pub fn name(self, group: &str) -> String {
        match self {
            FigureKind::ScaleRatios => format!("scale_ratios_{group}"),
            FigureKind::LossCurvesTable2 => format!("loss_curves_{group}_table2"),
            FigureKind::LossCurvesTable3 => format!("loss_curves_{group}_table3"),
            FigureKind::Ablations => format!("ablations_{group}"),
            FigureKind::LearningCurves => format!("learning_curves_{group}"),
            FigureKind::Forest => format!("forest_{group}"),
        }
    }

    /// The alternative text the section links it with.
    pub fn alt(self) -> &'static str {
        match self {
            FigureKind::ScaleRatios => {
                "Scale ratios per row (the paper's Fig. 4): median and spread of the per-image ratio, ours beside the paper's per-representation values"
            }
            FigureKind::LossCurvesTable2 => "Loss curves of the Table 2 rows",
            FigureKind::LossCurvesTable3 => "Loss curves of the Table 3 rows",
            FigureKind::Ablations => "The paper's ablations: change of abs_rel, paper vs ours",
            FigureKind::LearningCurves => "Learning curves: validation abs_rel per training step",
            FigureKind::Forest => {
                "The pre-registered comparisons: our paired differences with intervals beside the paper's"
            }
        }
    }

    /// The PNG of this figure of `section`; `None` when it has nothing to show.
    ///
    /// # Errors
    /// A drawing failure.
    pub fn draw(self, section: &Section) -> Result<Option<Vec<u8>>> {
        let group = &section.group;
        match self {
            FigureKind::ScaleRatios => crate::plots::scale_ratios::figure(
                &section.results,
                &format!("Scale ratios per row, runs `{group}` (the paper's Fig. 4)"),
            ),
            FigureKind::LossCurvesTable2 | FigureKind::LossCurvesTable3 => {
                let table = if self == FigureKind::LossCurvesTable2 { 2 } else { 3 };
                crate::plots::loss_curves::figure(
                    &section.loss_curves[table - 2],
                    &format!(
                        "Table {table} rows, records results/{group}/: total loss per training step, each panel on its own y scale"
                    ),
                    &crate::plots::loss_curves::Axes { y: "total loss".to_string(), mark: None },
                )
            }
            FigureKind::Ablations => crate::plots::ablations::figure(
                &crate::results::comparisons::differences(&section.results),
                &format!("The paper's ablations, runs `{group}`: paper vs ours"),
            ),
            FigureKind::LearningCurves => {
                let curves: Vec<crate::plots::loss_curves::Curve> = section
                    .curves
                    .iter()
                    .map(|(row, points)| {
                        (row.clone(), points.iter().map(|p| (p.step, p.abs_rel as f64)).collect())
                    })
                    .collect();
                let budget = crate::results::preregistration::Preregistration::committed().steps;
                crate::plots::loss_curves::figure(
                    &curves,
                    &format!(
                        "Learning curves, records results/{group}/: validation abs_rel per training step, each panel on its own y scale"
                    ),
                    &crate::plots::loss_curves::Axes {
                        y: "validation abs_rel".to_string(),
                        mark: budget
                            .map(|steps| (steps, format!("registered budget, {steps} steps"))),
                    },
                )
            }
            FigureKind::Forest => {
                let (rows, margin) = match &section.registered {
                    Some(r) => (
                        crate::results::preregistration::forest_rows(&r.outcomes),
                        r.registration.margin,
                    ),
                    None => (
                        Vec::new(),
                        crate::results::preregistration::Preregistration::committed().margin,
                    ),
                };
                crate::plots::forest::figure(
                    &rows,
                    margin,
                    &format!(
                        "Pre-registered comparisons, runs `{group}` and its other seeds: paired differences over seeds"
                    ),
                )
            }
        }
    }
}
