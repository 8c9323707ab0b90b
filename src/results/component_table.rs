//! The report's table of what the brightness transform, the uncertainty map and the motion
//! map did in each row that has one ([`crate::train::components`]).

use crate::diagnostics::ComponentActivity;
use crate::record::RunDiagnostics;

fn opt(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"))
}

/// The markdown table (empty when no row has these components).
pub fn render_components(diagnostics: &[RunDiagnostics]) -> String {
    let with: Vec<(&String, &ComponentActivity)> =
        diagnostics.iter().filter_map(|d| Some((&d.row, d.components.as_ref()?))).collect();
    if with.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "Components that act (`train::components`, on the test drives after training): the \
         brightness head's mean |b| and |ln a| against the true transform between the two \
         renderings (from the rendered exposure), the share of pairs with |b| at its bound and \
         the correlation of b with the truth; the share of pixels with Sigma within 5% of its \
         floor and the median Sigma; the motion map's mean length on moving-object and on \
         static pixels against the camera translation, the share of steps it was on, and the \
         map as a mask (length above a tenth of the mean camera translation) against the true \
         moving mask, as precision / recall / IoU:\n\n\
         | row | \\|b\\| ours / true | \\|ln a\\| ours / true | b at bound | corr(b, b*) | Sigma at floor | median Sigma | motion moving / static | camera | motion on | motion vs moving mask P / R / IoU |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (row, c) in with {
        let (bias, gain, bound, corr) = match &c.brightness {
            Some(b) => (
                format!("{:.4} / {}", b.predicted_bias_mean_abs, opt(b.true_bias_mean_abs, 4)),
                format!(
                    "{:.4} / {}",
                    b.predicted_gain_mean_abs_log,
                    opt(b.true_gain_mean_abs_log, 4)
                ),
                format!("{:.0}%", 100.0 * b.bias_bound_share),
                opt(b.bias_correlation, 2),
            ),
            None => ("-".into(), "-".into(), "-".into(), "-".into()),
        };
        let (floor, median) = match &c.uncertainty {
            Some(u) => (format!("{:.0}%", 100.0 * u.floor_share), format!("{:.3}", u.median_sigma)),
            None => ("-".into(), "-".into()),
        };
        let (motion, camera, on, agreement) = match &c.motion {
            Some(m) => (
                format!("{} / {:.4}", opt(m.moving_mean, 4), m.static_mean),
                format!("{:.4}", m.camera_translation_mean),
                format!("{:.0}%", 100.0 * m.active_step_share),
                m.agreement.map_or_else(
                    || "-".to_string(),
                    |a| {
                        format!(
                            "{} / {} / {}",
                            opt(a.precision(), 2),
                            opt(a.recall(), 2),
                            opt(a.iou(), 2)
                        )
                    },
                ),
            ),
            None => ("-".into(), "-".into(), "-".into(), "-".into()),
        };
        out.push_str(&format!(
            "| {row} | {bias} | {gain} | {bound} | {corr} | {floor} | {median} | {motion} | {camera} | {on} | {agreement} |\n"
        ));
    }
    out
}
