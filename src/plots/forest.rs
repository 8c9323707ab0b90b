//! The pre-registered comparisons as a forest plot: per comparison, our mean paired
//! difference over seeds with its Holm-level interval, the paper's difference beside it, zero
//! and the equivalence margin marked, and the verdict in the row's name.

use plotters::prelude::*;

use super::{OURS, PAPER, legend, png, row_chart};
use crate::error::Result;

/// One comparison of the forest plot.
#[derive(Debug, Clone, PartialEq)]
pub struct ForestRow {
    /// The comparison, e.g. `"auto-mask: S1 -> S2"`.
    pub label: String,
    /// The paper's difference `abs_rel(with) - abs_rel(base)`.
    pub paper: f64,
    /// Seeds with both rows recorded.
    pub seeds: usize,
    /// Our mean paired difference; `None` before any seed has both rows.
    pub mean: Option<f64>,
    /// Our interval `(lower, upper)`; `None` with fewer than two seeds.
    pub interval: Option<(f64, f64)>,
    /// The verdict (`agrees`, `disagrees`, `unresolved`, `not run`).
    pub verdict: String,
}

/// The figure as PNG bytes; `None` when no comparison has an interval yet (one seed gives a
/// point without one, which the ablation figure already shows).
///
/// # Errors
/// Drawing or PNG encoding.
pub fn figure(rows: &[ForestRow], margin: f64, title: &str) -> Result<Option<Vec<u8>>> {
    if rows.iter().all(|r| r.interval.is_none()) {
        return Ok(None);
    }
    let extent = rows
        .iter()
        .flat_map(|r| {
            let (lo, hi) = r.interval.unzip();
            [Some(r.paper), r.mean, lo, hi, Some(margin)]
        })
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()))
        * 1.15;
    let n = rows.len() as i32;
    let labels: Vec<String> = rows
        .iter()
        .map(|r| {
            let seeds =
                if r.seeds == 1 { "1 seed".to_string() } else { format!("{} seeds", r.seeds) };
            format!("{} ({seeds}): {}", r.label, r.verdict)
        })
        .collect();
    let y_of = |i: usize| SegmentValue::CenterOf(n - 1 - i as i32);
    // Four rows above the data for the legend's four entries.
    let height = 150 + 22 * (rows.len() as u32 + 4);
    let bytes = png("the forest plot", (1100, height), |root| {
        root.fill(&WHITE)?;
        let x_desc = "paired change of abs_rel when the method is switched on (negative: it helps)";
        let mut chart = row_chart(root, title, (extent, x_desc), &labels, (430, 4))?;
        let grey = RGBColor(225, 225, 225);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(-margin, SegmentValue::Exact(0)), (margin, SegmentValue::Exact(n))],
                grey.filled(),
            )))?
            .label(format!("equivalence margin ±{margin}"))
            .legend(move |(x, y)| Rectangle::new([(x - 6, y - 5), (x + 6, y + 5)], grey.filled()));
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, SegmentValue::Exact(0)), (0.0, SegmentValue::Exact(n))],
            BLACK.stroke_width(1),
        )))?;
        chart
            .draw_series(rows.iter().enumerate().filter_map(|(i, r)| {
                r.interval.map(|(lo, hi)| {
                    PathElement::new(vec![(lo, y_of(i)), (hi, y_of(i))], OURS.stroke_width(2))
                })
            }))?
            .label("ours: interval at the comparison's Holm level")
            .legend(|(x, y)| PathElement::new(vec![(x - 8, y), (x + 8, y)], OURS.stroke_width(2)));
        chart
            .draw_series(
                rows.iter().enumerate().filter_map(|(i, r)| {
                    r.mean.map(|m| Circle::new((m, y_of(i)), 4, OURS.filled()))
                }),
            )?
            .label("ours: mean over seeds")
            .legend(|(x, y)| Circle::new((x, y), 4, OURS.filled()));
        chart
            .draw_series(
                rows.iter()
                    .enumerate()
                    .filter(|(_, r)| r.paper.is_finite())
                    .map(|(i, r)| Cross::new((r.paper, y_of(i)), 5, PAPER.stroke_width(2))),
            )?
            .label("paper (Tables 2 and 3)")
            .legend(|(x, y)| Cross::new((x, y), 5, PAPER.stroke_width(2)));
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    })?;
    Ok(Some(bytes))
}
