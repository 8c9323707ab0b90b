//! The report's table of the loss's masks against the truth in each row that has one
//! ([`crate::train::mask_truth`]).

use crate::diagnostics::MaskTruth;
use crate::record::RunDiagnostics;

fn percent(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{:.0}%", 100.0 * v))
}

fn two(value: Option<f64>) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.2}"))
}

/// The markdown table (empty when no row's record has the measurement).
pub fn render_masks(diagnostics: &[RunDiagnostics]) -> String {
    let with: Vec<(&String, &MaskTruth)> =
        diagnostics.iter().filter_map(|d| Some((&d.row, d.masks.as_ref()?))).collect();
    if with.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "The masks against the truth (`train::mask_truth`, on the test drives after training, \
         finest scale, no tie noise): the share of pixels auto-masking removes on moving \
         objects, in frames where the camera stands still (which it exists to remove) and on \
         the static scene seen from a moving camera (which it should keep); where exactly one \
         source sees a pixel (the other has it occluded or out of view, from the true depth \
         and poses; sky and moving objects left out), the share where the per-pixel minimum \
         picks that source (0.5: a coin); the sources the depth-consistency mask rejects \
         against those that do not see the point, as precision / recall / IoU:\n\n\
         | row | auto-mask removes: moving | still camera | static scene | min picks the visible source (pixels) | depth consistency vs hidden P / R / IoU |\n\
         |---|---|---|---|---|---|\n",
    );
    for (row, m) in with {
        let (moving, still, other) = match &m.auto_mask {
            Some(a) => (
                percent(a.moving_removed),
                percent(a.still_frame_removed),
                percent(a.other_removed),
            ),
            None => ("-".into(), "-".into(), "-".into()),
        };
        let choice = m.min_reprojection.map_or_else(
            || "-".to_string(),
            |c| format!("{} ({})", two(c.picks_visible), c.pixels),
        );
        let agreement = m.depth_consistency.map_or_else(
            || "-".to_string(),
            |a| format!("{} / {} / {}", two(a.precision()), two(a.recall()), two(a.iou())),
        );
        out.push_str(&format!(
            "| {row} | {moving} | {still} | {other} | {choice} | {agreement} |\n"
        ));
    }
    out
}
