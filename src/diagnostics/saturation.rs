//! Where a row's predicted depth sits against its representation's bounds: a bounded representation whose depth lies on its floor cannot express the
//! scene's depth ordering there, whatever its loss.

use serde::{Deserialize, Serialize};

/// The depth bounds a representation can reach: `None` where it is unbounded (plain
/// disparity has no ceiling, unclamped softplus neither bound).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepthBounds {
    /// The smallest depth the representation can output.
    pub floor: Option<f32>,
    /// The largest.
    pub ceiling: Option<f32>,
}

/// How much of a prediction lies near the bounds, and where its median lies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Saturation {
    /// Pixels counted.
    pub pixels: u64,
    /// Share of them with `depth <= floor * (1 + tolerance)` or
    /// `depth >= ceiling / (1 + tolerance)`; 0 when the representation is unbounded.
    pub bound_share: f64,
    /// The median of the predicted depths (raw, before median scaling), in network units.
    pub median_depth: f32,
    /// `median_depth / floor`; `None` without a floor. The harness asks that it be at least 2
    /// for every row.
    pub median_over_floor: Option<f32>,
}

/// The relative distance to a bound within which a pixel counts as saturated (5%).
pub const BOUND_TOLERANCE: f32 = 0.05;

/// The saturation of the predicted depths `depth` (any shape, flattened) against `bounds`.
///
/// # Formula
/// ```text
/// at_bound(d) = (floor present and d <= floor (1 + tol)) or (ceiling present and d >= ceiling / (1 + tol))
/// bound_share = |{d : at_bound(d)}| / n
/// median_depth = the lower median of depth (sorted, element (n - 1) / 2)
/// ```
///
/// # Panics
/// If `depth` is empty, holds a value that is not finite and positive, or `tolerance` is
/// negative.
///
/// # Reference
/// None: a diagnostic of the harness (the paper reports only the scale ratio, Fig. 4).
///
/// # Difference
/// None.
pub fn saturation(depth: &[f32], bounds: DepthBounds, tolerance: f32) -> Saturation {
    assert!(!depth.is_empty(), "saturation: expected at least one depth, found none");
    assert!(tolerance >= 0.0, "saturation: expected a tolerance >= 0, found {tolerance}");
    if let Some(bad) = depth.iter().find(|d| !(d.is_finite() && **d > 0.0)) {
        panic!("saturation: expected finite positive depths, found {bad}");
    }
    let near_floor = bounds.floor.map(|f| f * (1.0 + tolerance));
    let near_ceiling = bounds.ceiling.map(|c| c / (1.0 + tolerance));
    let at_bound = depth
        .iter()
        .filter(|&&d| near_floor.is_some_and(|f| d <= f) || near_ceiling.is_some_and(|c| d >= c))
        .count();
    let mut sorted = depth.to_vec();
    sorted.sort_by(f32::total_cmp);
    let median_depth = sorted[(sorted.len() - 1) / 2];
    Saturation {
        pixels: depth.len() as u64,
        bound_share: at_bound as f64 / depth.len() as f64,
        median_depth,
        median_over_floor: bounds.floor.map(|f| median_depth / f),
    }
}
