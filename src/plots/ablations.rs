//! The paper's ablations ([`crate::results::comparisons::COMPARISONS`]) as a forest-style
//! plot: per comparison, the change of abs_rel when the method is switched on, the paper's
//! and ours side by side, with zero marked. Our values are from one seed per row, so they
//! carry no interval; the title says so.

use plotters::prelude::*;

use super::{FONT, OURS, PAPER, png};
use crate::error::Result;

/// One comparison: its label, the paper's difference and ours (`None`: a row not run or
/// with constant depth).
pub type Difference = (String, f64, Option<f64>);

/// The figure as PNG bytes; `None` when no comparison has ours.
///
/// # Errors
/// Drawing or PNG encoding.
pub fn figure(differences: &[Difference], title: &str) -> Result<Option<Vec<u8>>> {
    if differences.iter().all(|(_, _, ours)| ours.is_none()) {
        return Ok(None);
    }
    let extent = differences
        .iter()
        .flat_map(|(_, p, o)| [Some(*p), *o])
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        * 1.15;
    let n = differences.len() as i32;
    let labels: Vec<String> = differences.iter().map(|(l, _, _)| l.clone()).collect();
    let y_of = |i: usize| SegmentValue::CenterOf(n - 1 - i as i32);
    let height = 130 + 18 * differences.len() as u32;
    let bytes = png("the ablation figure", (1000, height), |root| {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 18))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(330)
            .build_cartesian_2d(-extent..extent, (0..n).into_segmented())?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(differences.len())
            .y_label_formatter(&|v| match v {
                SegmentValue::CenterOf(y) | SegmentValue::Exact(y) => {
                    labels.get((n - 1 - y) as usize).cloned().unwrap_or_default()
                }
                SegmentValue::Last => String::new(),
            })
            .light_line_style(TRANSPARENT)
            .x_desc("change of abs_rel when the method is switched on (negative: it helps)")
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 14))
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, SegmentValue::Exact(0)), (0.0, SegmentValue::Last)],
            BLACK.stroke_width(1),
        )))?;
        chart
            .draw_series(
                differences
                    .iter()
                    .enumerate()
                    .map(|(i, (_, p, _))| Cross::new((*p, y_of(i)), 5, PAPER.stroke_width(2))),
            )?
            .label("paper (Tables 2 and 3)")
            .legend(|(x, y)| Cross::new((x, y), 5, PAPER.stroke_width(2)));
        chart
            .draw_series(differences.iter().enumerate().filter_map(|(i, (_, _, o))| {
                o.map(|o| Circle::new((o, y_of(i)), 4, OURS.filled()))
            }))?
            .label("ours (one seed per row: no interval)")
            .legend(|(x, y)| Circle::new((x, y), 4, OURS.filled()));
        chart
            .configure_series_labels()
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()?;
        Ok::<(), DrawingAreaErrorKind<_>>(())
    })?;
    Ok(Some(bytes))
}
