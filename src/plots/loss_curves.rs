//! Loss curves of a table's rows: one small panel per row (the total loss at each step, on
//! the row's own y scale), in table order, so a diverging, flat or still-falling run shows
//! at a glance; and learning curves, one large panel per run, with the budget marked.

use plotters::prelude::*;

use super::{FONT, OURS, png};
use crate::error::Result;

/// One row's curve: its id and `(step, total loss)` per step; empty when it has no record.
pub type Curve = (String, Vec<(u64, f64)>);

/// The narrowest figure, so that the title fits above one or two panels.
const MIN_WIDTH: u32 = 1000;

/// How the panels are laid out: six small ones to a row for a table's rows; one or two
/// large ones, with larger type, for a learning curve of one or two runs.
struct Layout {
    columns: usize,
    cell: (u32, u32),
    caption: u32,
    label: u32,
    x_labels: usize,
}

impl Layout {
    fn for_panels(panels: usize) -> Layout {
        if panels <= 2 {
            Layout { columns: panels.max(1), cell: (520, 340), caption: 16, label: 13, x_labels: 7 }
        } else {
            Layout { columns: 6, cell: (200, 150), caption: 13, label: 10, x_labels: 3 }
        }
    }
}

/// What a figure's axes say, and an optional step marked on every panel with a dashed line
/// and its label (the registered budget on a learning curve).
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// The y axis's quantity (the x axis is the training step).
    pub y: String,
    /// A step to mark, with its label; drawn on a panel whose curve reaches it.
    pub mark: Option<(u64, String)>,
}

/// The figure as PNG bytes; `None` when no row has a curve.
///
/// # Errors
/// Drawing or PNG encoding.
pub fn figure(curves: &[Curve], title: &str, axes: &Axes) -> Result<Option<Vec<u8>>> {
    if curves.iter().all(|(_, c)| c.is_empty()) {
        return Ok(None);
    }
    let layout = Layout::for_panels(curves.len());
    let (columns, (cell_w, cell_h)) = (layout.columns, layout.cell);
    let rows = curves.len().div_ceil(columns);
    let size = ((cell_w * columns as u32).max(MIN_WIDTH), 40 + cell_h * rows as u32);
    let bytes = png("the loss-curve figure", size, |root| {
        root.fill(&WHITE)?;
        let body = root.titled(title, (FONT, 18))?;
        let panels = body.split_evenly((rows, columns));
        for ((id, curve), panel) in curves.iter().zip(panels.iter()) {
            if curve.is_empty() {
                panel.draw_text(
                    &format!("{id}: not run"),
                    &(FONT, layout.caption).into_text_style(panel),
                    (10, 10),
                )?;
                continue;
            }
            let last = curve.last().map_or(1, |(s, _)| *s).max(1);
            let (lo, hi) =
                curve.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, v)| {
                    (lo.min(*v), hi.max(*v))
                });
            let pad = ((hi - lo) * 0.08).max(hi.abs() * 1e-3).max(1e-9);
            let mut chart = ChartBuilder::on(panel)
                .caption(id, (FONT, layout.caption))
                .margin(4)
                .x_label_area_size(2 * layout.label + 10)
                .y_label_area_size(layout.label * 5 + 8)
                .build_cartesian_2d(0u64..last, (lo - pad)..(hi + pad))?;
            chart
                .configure_mesh()
                .x_labels(layout.x_labels)
                .light_line_style(TRANSPARENT)
                .y_labels(4)
                .y_label_formatter(&|v| format!("{v:.3}"))
                .x_desc("training step")
                .y_desc(axes.y.as_str())
                .label_style((FONT, layout.label))
                .axis_desc_style((FONT, layout.label))
                .draw()?;
            chart.draw_series(LineSeries::new(curve.iter().copied(), OURS.stroke_width(1)))?;
            if let Some((step, label)) = axes.mark.as_ref().filter(|(step, _)| *step <= last) {
                let marker = BLACK.mix(0.5).stroke_width(1);
                chart.draw_series(DashedLineSeries::new(
                    [(*step, lo - pad), (*step, hi + pad)],
                    4,
                    4,
                    marker,
                ))?;
                chart.draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (*step, hi + pad * 0.2),
                    (FONT, layout.label).into_font(),
                )))?;
            }
        }
        Ok::<(), DrawingAreaErrorKind<_>>(())
    })?;
    Ok(Some(bytes))
}
