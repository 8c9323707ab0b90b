//! Whether the brightness transform, the uncertainty map and the motion map act, measured after training on the test drives' triplets, with the synthetic truth
//! where it decides: the rendered exposure of every frame (`exposure_02.txt`) and the moving
//! objects' masks.
//!
//! - **Brightness** (rows with `aI + b`): the pose net's `(a, b)` for the pair (target,
//!   next frame), which maps the next frame onto the target, beside the true transform
//!   between the two renderings (`a* = g_t / g_{t+1}`, `b* = b_t - a* b_{t+1}` from each
//!   frame's `pixel = gain x + bias`); the share of pairs whose `|b|` is within 5% of its
//!   bound (the plan's brightness scale, [`crate::nn::pose::BRIGHTNESS_SCALE`] on the paper's profiles), and the correlation of `b` with
//!   `b*`.
//! - **Uncertainty** (rows with `Sigma`): the share of the target's pixels whose `Sigma` at
//!   the finest scale is within 5% of its floor (the form's offset), and its median.
//! - **Motion map** (rows with it): the mean length of the residual translation on the target's
//!   moving-object pixels and on the static ones, beside the mean camera translation (all in
//!   the network's units), and the share of the run's steps in which the map was on.
//!
//! Not checksummed (`diagnostics.json`): every number is a function of the final weights and
//! the data, whose checksums are in `checksums.json`.

use std::path::Path;

use burn::tensor::{Device, Tensor};

use crate::data::drive_files::read_exposure;
use crate::data::layout::moving_mask_path;
use crate::data::loader::AugmentMode;
use crate::data::split_files::SplitFiles;
use crate::diagnostics::BOUND_TOLERANCE;
use crate::diagnostics::components::{
    BrightnessActivity, ComponentActivity, MOTION_MASK_SHARE, MotionActivity, UncertaintyActivity,
};
use crate::diagnostics::masks::motion_agreement;
use crate::error::Result;
use crate::host::HostTensor;
use crate::train::config::TrainConfig;
use crate::train::model::Model;
use crate::train::plan::{BrightnessTerm, MotionTerm, UncertaintyTerm};
use crate::train::step::{Oracle, StepFrames, forward};

fn mean(values: &[f64]) -> f64 {
    if values.is_empty() { 0.0 } else { values.iter().sum::<f64>() / values.len() as f64 }
}

/// Pearson correlation; `None` when either side has no spread.
pub fn correlation(x: &[f64], y: &[f64]) -> Option<f64> {
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// The values of a tensor, widened to f64.
fn host(t: Tensor<2>) -> Vec<f64> {
    HostTensor::from_tensor(t).data.into_iter().map(f64::from).collect()
}

/// Measures the components of `config`'s row with `model` (in validation mode) on the test
/// split's targets and their neighbours; `None` when the row has none of them.
///
/// # Errors
/// A test frame or neighbour that cannot be read, a damaged exposure file or moving mask.
pub fn component_activity(
    model: &Model,
    config: &TrainConfig,
    root: &Path,
    splits: &SplitFiles,
    device: &Device,
) -> Result<Option<ComponentActivity>> {
    let plan = &config.plan;
    let (brightness, uncertainty, motion) = (
        matches!(plan.brightness, BrightnessTerm::Affine { .. }),
        matches!(plan.uncertainty, UncertaintyTerm::On(_)),
        matches!(plan.motion, MotionTerm::On(_)),
    );
    if !brightness && !uncertainty && !motion {
        return Ok(None);
    }
    let triplets = crate::train::batches::triplets(config, root, &splits.test)?;
    let (mut bias, mut gain, mut true_bias, mut true_gain) = (vec![], vec![], vec![], vec![]);
    let mut sigma = Vec::new();
    let (mut moving, mut still, mut camera) = (vec![], vec![], vec![]);
    // Static pixels of the images that have a moving mask (the agreement's negatives).
    let mut still_masked = Vec::new();
    let indices: Vec<usize> = (0..triplets.len()).collect();
    for chunk in indices.chunks(config.eval_batch_size.max(1)) {
        let batch = triplets.batch(chunk, config.seed, 0, AugmentMode::Off, device)?;
        let frames = StepFrames { color: batch.color, color_aug: batch.color_aug };
        let out = forward(model, plan, &frames, config.steps, &Oracle::default())?;
        if brightness {
            let pair = out.sources[1].brightness.as_ref().expect("a brightness row's pair");
            let (a, b) = (host(pair.predicted.a.clone()), host(pair.predicted.b.clone()));
            for (k, &index) in chunk.iter().enumerate() {
                bias.push(b[k]);
                gain.push(a[k].ln().abs());
                let entry = &triplets.entries()[index];
                if let Some(exposure) = read_exposure(root, &entry.folder)? {
                    let (t, next) = (entry.frame as usize, entry.frame as usize + 1);
                    if let (Some(&(g0, b0)), Some(&(g1, b1))) =
                        (exposure.get(t), exposure.get(next))
                    {
                        let ratio = g0 / g1;
                        true_gain.push(ratio.ln().abs());
                        true_bias.push(b0 - ratio * b1);
                    }
                }
            }
        }
        if let (true, Some(s), UncertaintyTerm::On(form)) =
            (uncertainty, out.scales[0].sigma.clone(), plan.uncertainty)
        {
            sigma.extend(
                HostTensor::from_tensor(s)
                    .data
                    .into_iter()
                    .map(|v| v as f64 * form.scale + form.offset),
            );
        }
        if let (true, Some(field)) = (motion, out.motion.clone()) {
            let [n, _, h, w] = field.dims();
            let length = HostTensor::from_tensor(field.powf_scalar(2.0).sum_dim(1).sqrt()).data;
            let b = n / 2;
            for (k, &index) in chunk.iter().enumerate() {
                // Real KITTI has no masks; a mask that exists but does not read is an error.
                let entry = &triplets.entries()[index];
                let path = moving_mask_path(root, &entry.folder, entry.frame, entry.side);
                let mask = if path.is_file() { Some(triplets.moving_mask(index)?) } else { None };
                let mask = mask.filter(|(_, size)| *size == (w as u32, h as u32));
                for source in 0..2 {
                    let map = &length[(source * b + k) * h * w..(source * b + k + 1) * h * w];
                    for (p, &v) in map.iter().enumerate() {
                        match &mask {
                            Some((m, _)) if m[p] => moving.push(v as f64),
                            Some(_) => {
                                still.push(v as f64);
                                still_masked.push(v as f64);
                            }
                            None => still.push(v as f64),
                        }
                    }
                }
            }
            for source in &out.sources {
                let t = source
                    .transform
                    .clone()
                    .narrow(1, 0, 3)
                    .narrow(2, 3, 1)
                    .reshape([chunk.len(), 3]);
                camera.extend(host(t.powf_scalar(2.0).sum_dim(1).sqrt()));
            }
        }
    }
    let activity = ComponentActivity {
        brightness: brightness.then(|| BrightnessActivity {
            pairs: bias.len(),
            bias_bound: plan.brightness_scale(),
            bias_bound_share: bias
                .iter()
                .filter(|b| b.abs() >= (1.0 - f64::from(BOUND_TOLERANCE)) * plan.brightness_scale())
                .count() as f64
                / bias.len().max(1) as f64,
            predicted_bias_mean_abs: mean(&bias.iter().map(|b| b.abs()).collect::<Vec<_>>()),
            predicted_gain_mean_abs_log: mean(&gain),
            true_bias_mean_abs: (true_bias.len() == bias.len() && !bias.is_empty())
                .then(|| mean(&true_bias.iter().map(|b| b.abs()).collect::<Vec<_>>())),
            true_gain_mean_abs_log: (true_gain.len() == bias.len() && !bias.is_empty())
                .then(|| mean(&true_gain)),
            bias_correlation: (true_bias.len() == bias.len())
                .then(|| correlation(&bias, &true_bias))
                .flatten(),
        }),
        uncertainty: match plan.uncertainty {
            UncertaintyTerm::On(form) => {
                sigma.sort_by(f64::total_cmp);
                let floor_share = sigma
                    .iter()
                    .filter(|&&s| s <= form.offset * (1.0 + f64::from(BOUND_TOLERANCE)))
                    .count() as f64
                    / sigma.len().max(1) as f64;
                Some(UncertaintyActivity {
                    floor: form.offset,
                    floor_share,
                    median_sigma: sigma.get(sigma.len() / 2).copied().unwrap_or(f64::NAN),
                })
            }
            UncertaintyTerm::Off => None,
        },
        motion: match plan.motion {
            MotionTerm::On(_) => Some(MotionActivity {
                active_step_share: (0..config.steps).filter(|&s| plan.motion_ramp(s) > 0.0).count()
                    as f64
                    / config.steps.max(1) as f64,
                moving_mean: (!moving.is_empty()).then(|| mean(&moving)),
                static_mean: mean(&still),
                camera_translation_mean: mean(&camera),
                agreement: (!moving.is_empty()).then(|| {
                    motion_agreement(&moving, &still_masked, MOTION_MASK_SHARE * mean(&camera))
                }),
            }),
            MotionTerm::Off => None,
        },
    };
    Ok(Some(activity))
}
