//! Loss curves of a table's rows: one small panel per row (the total loss at each step, on
//! the row's own y scale), in table order, so a diverging, flat or still-falling run shows
//! at a glance.

use plotters::prelude::*;

use super::{FONT, OURS, png};
use crate::error::Result;

/// One row's curve: its id and `(step, total loss)` per step; empty when it has no record.
pub type Curve = (String, Vec<(u64, f64)>);

/// The figure as PNG bytes; `None` when no row has a curve.
///
/// # Errors
/// Drawing or PNG encoding.
pub fn figure(curves: &[Curve], title: &str) -> Result<Option<Vec<u8>>> {
    if curves.iter().all(|(_, c)| c.is_empty()) {
        return Ok(None);
    }
    let columns = 6usize;
    let rows = curves.len().div_ceil(columns);
    let (cell_w, cell_h) = (200u32, 150u32);
    let size = (cell_w * columns as u32, 40 + cell_h * rows as u32);
    let bytes = png("the loss-curve figure", size, |root| {
        root.fill(&WHITE)?;
        let body = root.titled(title, (FONT, 18))?;
        let panels = body.split_evenly((rows, columns));
        for ((id, curve), panel) in curves.iter().zip(panels.iter()) {
            if curve.is_empty() {
                panel.draw_text(
                    &format!("{id}: not run"),
                    &(FONT, 13).into_text_style(panel),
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
                .caption(id, (FONT, 13))
                .margin(4)
                .x_label_area_size(18)
                .y_label_area_size(44)
                .build_cartesian_2d(0u64..last, (lo - pad)..(hi + pad))?;
            chart
                .configure_mesh()
                .x_labels(3)
                .light_line_style(TRANSPARENT)
                .y_labels(4)
                .y_label_formatter(&|v| format!("{v:.3}"))
                .label_style((FONT, 10))
                .draw()?;
            chart.draw_series(LineSeries::new(curve.iter().copied(), OURS.stroke_width(1)))?;
        }
        Ok::<(), DrawingAreaErrorKind<_>>(())
    })?;
    Ok(Some(bytes))
}
