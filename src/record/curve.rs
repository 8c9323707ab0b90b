//! `curve.csv`: a run's learning curve, one validation evaluation per line
//! ([`crate::train::curve`] measures the points). Written and parsed here, side by side.

use std::path::Path;

use crate::error::{Error, Result};

/// One evaluation of the learning curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Optimiser steps trained before the evaluation.
    pub step: u64,
    /// abs_rel on the validation split (per-image median scaling).
    pub abs_rel: f32,
    /// a1 on the validation split.
    pub a1: f32,
    /// rmse on the validation split.
    pub rmse: f32,
    /// The constant-depth baseline's abs_rel on the same images.
    pub baseline_abs_rel: f32,
    /// Median of the per-image scale ratios.
    pub ratio_median: f32,
    /// The share of predicted pixels within 5% of the representation's bounds.
    pub bound_share: f64,
    /// The median predicted depth (network units).
    pub median_depth: f32,
}

/// The header of `curve.csv`.
pub const CURVE_HEADER: &str =
    "step,abs_rel,a1,rmse,baseline_abs_rel,ratio_median,bound_share,median_depth";

/// `curve.csv`: [`CURVE_HEADER`] and one line per point (shortest round-trip floats).
pub fn curve_csv(points: &[CurvePoint]) -> String {
    let mut out = format!("{CURVE_HEADER}\n");
    for p in points {
        out.push_str(&format!(
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p.step,
            p.abs_rel,
            p.a1,
            p.rmse,
            p.baseline_abs_rel,
            p.ratio_median,
            p.bound_share,
            p.median_depth
        ));
    }
    out
}

/// Parses `curve.csv` text read from `path`.
///
/// # Errors
/// [`Error::Parse`] naming the line when the header or a field is not what
/// [`curve_csv`] writes.
pub fn parse_curve_csv(path: &Path, text: &str) -> Result<Vec<CurvePoint>> {
    let mut lines = text.lines();
    match lines.next() {
        Some(CURVE_HEADER) => {}
        other => {
            return Err(Error::parse(
                path,
                format!("line 1: expected the header {CURVE_HEADER:?}, found {other:?}"),
            ));
        }
    }
    let mut points = Vec::new();
    for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let bad =
            |what: &str| Error::parse(path, format!("line {}: {what}, found {line:?}", i + 2));
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != 8 {
            return Err(bad("expected 8 comma-separated fields"));
        }
        let step = fields[0].parse::<u64>().map_err(|_| bad("expected a step number first"))?;
        let number =
            |k: usize| fields[k].parse::<f32>().map_err(|_| bad("expected numbers after the step"));
        let bound_share =
            fields[6].parse::<f64>().map_err(|_| bad("expected numbers after the step"))?;
        if points.last().is_some_and(|p: &CurvePoint| p.step >= step) {
            return Err(bad("expected steps in increasing order"));
        }
        points.push(CurvePoint {
            step,
            abs_rel: number(1)?,
            a1: number(2)?,
            rmse: number(3)?,
            baseline_abs_rel: number(4)?,
            ratio_median: number(5)?,
            bound_share,
            median_depth: number(7)?,
        });
    }
    Ok(points)
}
