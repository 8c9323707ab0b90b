//! Which test frames the renderer made hard in a known way: an exposure change among the
//! frames the photometric loss compares, and a camera that stands still (where nothing but
//! auto-masking keeps a static scene from being taken for infinitely far).

use serde::{Deserialize, Serialize};

/// The camera moves less than this (metres) between frames `t - 1` and `t + 1`: it stands
/// still. The generator's static stretches move exactly 0; its slowest ramp frames move
/// centimetres.
pub const STILL_TRANSLATION: f64 = 1e-3;

/// The classes of one target frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameClass {
    /// Frame `t - 1`, `t` or `t + 1` has an exposure other than `gain 1, bias 0`.
    pub exposure_change: bool,
    /// The camera moves less than [`STILL_TRANSLATION`] from `t - 1` to `t + 1`.
    pub camera_still: bool,
}

/// The classes of target frame `frame` of a drive, from its per-frame camera positions and
/// exposures.
///
/// # Formula
/// ```text
/// exposure_change = any f in {t-1, t, t+1}: (gain_f, bias_f) != (1, 0)
/// camera_still    = |position_{t+1} - position_{t-1}| < STILL_TRANSLATION
/// ```
/// `None` when `frame` lacks a neighbour in either list.
///
/// # Reference
/// None: a diagnostic of the harness, from the generator's own files
/// ([`crate::data::drive_files`]); the exposure rule is
/// [`crate::data::truth::FrameTruth::has_exposure_change`]'s.
pub fn frame_class(
    positions: &[[f64; 3]],
    exposures: &[(f64, f64)],
    frame: usize,
) -> Option<FrameClass> {
    if frame == 0 || frame + 1 >= positions.len() || frame + 1 >= exposures.len() {
        return None;
    }
    let changed = |&(gain, bias): &(f64, f64)| gain != 1.0 || bias != 0.0;
    let (a, b) = (positions[frame - 1], positions[frame + 1]);
    let moved = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
    Some(FrameClass {
        exposure_change: exposures[frame - 1..=frame + 1].iter().any(changed),
        camera_still: moved < STILL_TRANSLATION,
    })
}
