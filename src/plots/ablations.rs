//! The paper's ablations ([`crate::results::comparisons::COMPARISONS`]) as a forest-style
//! plot: per comparison, the change of abs_rel when the method is switched on, the paper's
//! and ours side by side, with zero marked. Our values are from one seed per row, so they
//! carry no interval; the title says so.

use plotters::prelude::*;

use super::{OURS, PAPER, legend, png, row_chart};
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
    // Three rows above the data for the legend's two entries.
    let height = 130 + 18 * (differences.len() as u32 + 3);
    let bytes = png("the ablation figure", (1000, height), |root| {
        root.fill(&WHITE)?;
        let x_desc = "change of abs_rel when the method is switched on (negative: it helps)";
        let mut chart = row_chart(root, title, (extent, x_desc), &labels, (330, 3))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, SegmentValue::Exact(0)), (0.0, SegmentValue::Exact(n))],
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
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    })?;
    Ok(Some(bytes))
}
