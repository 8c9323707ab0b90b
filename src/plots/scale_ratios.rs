//! The paper's Fig. 4: per row, the median of the per-image scale ratios (median ground
//! truth over median prediction) and their spread (std of ratio / median), on a log axis.
//!
//! The paper prints no per-row numbers for its Fig. 4; its text gives one value per depth
//! representation for the first-stage rows (§5: disparity SR ≈ 3.6, scaled disparity ≈ 31,
//! softplus ≈ 12), drawn as red marks beside the R, S and L rows.

use plotters::prelude::*;

use super::{FONT, OURS, PAPER, png};
use crate::error::Result;
use crate::results::rows::RowResult;

/// The paper's approximate scale ratio for a first-stage row (R, S, L), from its §5 text.
pub fn paper_scale_ratio(row: &str) -> Option<f64> {
    let first_stage = row.len() == 2 && row.as_bytes()[1].is_ascii_digit();
    match row.as_bytes().first() {
        Some(b'R') if first_stage => Some(3.6),
        Some(b'S') if first_stage => Some(31.0),
        Some(b'L') if first_stage => Some(12.0),
        _ => None,
    }
}

/// The figure as PNG bytes; `None` when no row has finished.
///
/// # Errors
/// Drawing or PNG encoding.
pub fn figure(results: &[RowResult], title: &str) -> Result<Option<Vec<u8>>> {
    let points: Vec<Option<(f64, f64)>> = results
        .iter()
        .map(|r| r.run.as_ref().map(|(m, _, _)| (m.ratio_median as f64, m.ratio_std as f64)))
        .collect();
    let finished: Vec<(f64, f64)> = points.iter().flatten().copied().collect();
    if finished.is_empty() {
        return Ok(None);
    }
    let spread = |(m, s): (f64, f64)| (m * (1.0 - s.min(0.9)), m * (1.0 + s));
    let papers = results.iter().filter_map(|r| paper_scale_ratio(&r.row.id));
    let lo =
        finished.iter().map(|&p| spread(p).0).chain(papers.clone()).fold(f64::INFINITY, f64::min);
    let hi = finished.iter().map(|&p| spread(p).1).chain(papers).fold(0.0, f64::max);
    let (lo, hi) = (lo.max(1e-3) / 1.3, hi * 1.3);
    let n = results.len() as i32;
    let ids: Vec<String> = results.iter().map(|r| r.row.id.clone()).collect();
    // Row i is drawn at y = n - 1 - i, so the table reads from the top.
    let y_of = |i: usize| SegmentValue::CenterOf(n - 1 - i as i32);
    let height = 120 + 18 * results.len() as u32;
    let bytes = png("the scale-ratio figure", (900, height), |root| {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 20))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(120)
            .build_cartesian_2d((lo..hi).log_scale(), (0..n).into_segmented())?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(results.len())
            .y_label_formatter(&|v| match v {
                SegmentValue::CenterOf(y) | SegmentValue::Exact(y) => {
                    ids.get((n - 1 - y) as usize).cloned().unwrap_or_default()
                }
                SegmentValue::Last => String::new(),
            })
            .x_labels(12)
            .x_label_formatter(&|v| if *v < 10.0 { format!("{v:.1}") } else { format!("{v:.0}") })
            .light_line_style(TRANSPARENT)
            .x_desc(
                "scale ratio: median ground truth / median prediction per test image (log scale)",
            )
            .y_desc("row (table order)")
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .draw()?;
        let ours: Vec<(usize, (f64, f64))> =
            points.iter().enumerate().filter_map(|(i, p)| p.map(|p| (i, p))).collect();
        chart.draw_series(ours.iter().map(|&(i, p)| {
            let (a, b) = spread(p);
            PathElement::new(vec![(a, y_of(i)), (b, y_of(i))], OURS.stroke_width(2))
        }))?;
        chart
            .draw_series(
                ours.iter().map(|&(i, (m, _))| Circle::new((m, y_of(i)), 4, OURS.filled())),
            )?
            .label("ours: median; bar: median × (1 ± std of ratio / median)")
            .legend(|(x, y)| Circle::new((x, y), 4, OURS.filled()));
        let paper: Vec<(usize, f64)> = results
            .iter()
            .enumerate()
            .filter_map(|(i, r)| paper_scale_ratio(&r.row.id).map(|p| (i, p)))
            .collect();
        if !paper.is_empty() {
            chart
                .draw_series(
                    paper.iter().map(|&(i, p)| Cross::new((p, y_of(i)), 5, PAPER.stroke_width(2))),
                )?
                .label("paper, §5 text, per representation: R ≈ 3.6, S ≈ 31, L ≈ 12")
                .legend(|(x, y)| Cross::new((x, y), 5, PAPER.stroke_width(2)));
        }
        super::legend(&mut chart, SeriesLabelPosition::UpperRight)
    })?;
    Ok(Some(bytes))
}
