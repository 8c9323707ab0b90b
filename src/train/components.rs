//! Whether the brightness transform, the uncertainty map and the motion map act, measured
//! after training on the test drives' triplets ([`crate::train::test_pass`]), with the
//! synthetic truth where it decides: the rendered exposure of every frame (`exposure_02.txt`) and the moving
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
use crate::data::loader::KittiDataset;
use crate::diagnostics::BOUND_TOLERANCE;
use crate::diagnostics::components::{
    BrightnessActivity, ComponentActivity, MOTION_MASK_SHARE, MotionActivity, UncertaintyActivity,
};
use crate::diagnostics::masks::motion_agreement;
use crate::error::Result;
use crate::host::HostTensor;
use crate::train::config::TrainConfig;
use crate::train::plan::{BrightnessTerm, MotionTerm, UncertaintyTerm};
use crate::train::step::{StepFrames, StepOutputs};
use crate::train::test_pass::TestMeasure;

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

/// What a row's components did, gathered batch by batch over the test pass
/// ([`crate::train::test_pass`]) and summed up by [`ComponentMeasure::finish`].
pub struct ComponentMeasure<'a> {
    config: &'a TrainConfig,
    root: &'a Path,
    brightness: bool,
    uncertainty: bool,
    motion: bool,
    /// Predicted `b` and `|ln a|`, and the true ones where the data has them.
    bias: Vec<f64>,
    gain: Vec<f64>,
    true_bias: Vec<f64>,
    true_gain: Vec<f64>,
    /// `Sigma` of every target pixel at the finest scale.
    sigma: Vec<f64>,
    /// Residual translation lengths on moving and static pixels; the static pixels of the
    /// images that have a moving mask (the agreement's negatives); camera translations.
    moving: Vec<f64>,
    still: Vec<f64>,
    still_masked: Vec<f64>,
    camera: Vec<f64>,
}

impl<'a> ComponentMeasure<'a> {
    /// The measure of `config`'s row on the data in `root`; `None` when the row has none of
    /// the three components.
    pub fn new(config: &'a TrainConfig, root: &'a Path) -> Option<ComponentMeasure<'a>> {
        let plan = &config.plan;
        let (brightness, uncertainty, motion) = (
            matches!(plan.brightness, BrightnessTerm::Affine { .. }),
            matches!(plan.uncertainty, UncertaintyTerm::On(_)),
            matches!(plan.motion, MotionTerm::On(_)),
        );
        (brightness || uncertainty || motion).then(|| ComponentMeasure {
            config,
            root,
            brightness,
            uncertainty,
            motion,
            bias: Vec::new(),
            gain: Vec::new(),
            true_bias: Vec::new(),
            true_gain: Vec::new(),
            sigma: Vec::new(),
            moving: Vec::new(),
            still: Vec::new(),
            still_masked: Vec::new(),
            camera: Vec::new(),
        })
    }

    /// The pair (target, next)'s predicted transform and, from the rendered exposure, the
    /// true one.
    fn add_brightness(
        &mut self,
        triplets: &KittiDataset,
        chunk: &[usize],
        out: &StepOutputs,
    ) -> Result<()> {
        let pair = out.sources[1].brightness.as_ref().expect("a brightness row's pair");
        let (a, b) = (host(pair.predicted.a.clone()), host(pair.predicted.b.clone()));
        for (k, &index) in chunk.iter().enumerate() {
            self.bias.push(b[k]);
            self.gain.push(a[k].ln().abs());
            let entry = &triplets.entries()[index];
            if let Some(exposure) = read_exposure(self.root, &entry.folder)? {
                let (t, next) = (entry.frame as usize, entry.frame as usize + 1);
                if let (Some(&(g0, b0)), Some(&(g1, b1))) = (exposure.get(t), exposure.get(next)) {
                    let ratio = g0 / g1;
                    self.true_gain.push(ratio.ln().abs());
                    self.true_bias.push(b0 - ratio * b1);
                }
            }
        }
        Ok(())
    }

    /// The residual translation's length per pixel, split by the moving mask, and the
    /// camera's translation.
    fn add_motion(
        &mut self,
        triplets: &KittiDataset,
        chunk: &[usize],
        out: &StepOutputs,
    ) -> Result<()> {
        let Some(field) = out.motion.clone() else { return Ok(()) };
        let [n, _, h, w] = field.dims();
        let length = HostTensor::from_tensor(field.powf_scalar(2.0).sum_dim(1).sqrt()).data;
        let b = n / 2;
        for (k, &index) in chunk.iter().enumerate() {
            // Real KITTI has no masks; a mask that exists but does not read is an error.
            let entry = &triplets.entries()[index];
            let path = moving_mask_path(self.root, &entry.folder, entry.frame, entry.side);
            let mask = if path.is_file() { Some(triplets.moving_mask(index)?) } else { None };
            let mask = mask.filter(|(_, size)| *size == (w as u32, h as u32));
            for source in 0..2 {
                let map = &length[(source * b + k) * h * w..(source * b + k + 1) * h * w];
                for (p, &v) in map.iter().enumerate() {
                    match &mask {
                        Some((m, _)) if m[p] => self.moving.push(v as f64),
                        Some(_) => {
                            self.still.push(v as f64);
                            self.still_masked.push(v as f64);
                        }
                        None => self.still.push(v as f64),
                    }
                }
            }
        }
        for source in &out.sources {
            let t =
                source.transform.clone().narrow(1, 0, 3).narrow(2, 3, 1).reshape([chunk.len(), 3]);
            self.camera.extend(host(t.powf_scalar(2.0).sum_dim(1).sqrt()));
        }
        Ok(())
    }

    /// The record of what the components did.
    pub fn finish(mut self) -> ComponentActivity {
        ComponentActivity {
            brightness: self.brightness.then(|| self.brightness_activity()),
            uncertainty: self.uncertainty_activity(),
            motion: self.motion_activity(),
        }
    }

    fn brightness_activity(&self) -> BrightnessActivity {
        let (bias, true_bias) = (&self.bias, &self.true_bias);
        let scale = self.config.plan.brightness_scale();
        let with_truth = true_bias.len() == bias.len() && !bias.is_empty();
        BrightnessActivity {
            pairs: bias.len(),
            bias_bound: scale,
            bias_bound_share: bias
                .iter()
                .filter(|b| b.abs() >= (1.0 - f64::from(BOUND_TOLERANCE)) * scale)
                .count() as f64
                / bias.len().max(1) as f64,
            predicted_bias_mean_abs: mean(&bias.iter().map(|b| b.abs()).collect::<Vec<_>>()),
            predicted_gain_mean_abs_log: mean(&self.gain),
            true_bias_mean_abs: with_truth
                .then(|| mean(&true_bias.iter().map(|b| b.abs()).collect::<Vec<_>>())),
            true_gain_mean_abs_log: (self.true_gain.len() == bias.len() && !bias.is_empty())
                .then(|| mean(&self.true_gain)),
            bias_correlation: (true_bias.len() == bias.len())
                .then(|| correlation(bias, true_bias))
                .flatten(),
        }
    }

    fn uncertainty_activity(&mut self) -> Option<UncertaintyActivity> {
        let UncertaintyTerm::On(form) = self.config.plan.uncertainty else { return None };
        let sigma = &mut self.sigma;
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

    fn motion_activity(&self) -> Option<MotionActivity> {
        let MotionTerm::On(_) = self.config.plan.motion else { return None };
        let (plan, steps) = (&self.config.plan, self.config.steps);
        let camera = mean(&self.camera);
        Some(MotionActivity {
            active_step_share: (0..steps).filter(|&s| plan.motion_ramp(s) > 0.0).count() as f64
                / steps.max(1) as f64,
            moving_mean: (!self.moving.is_empty()).then(|| mean(&self.moving)),
            static_mean: mean(&self.still),
            camera_translation_mean: camera,
            agreement: (!self.moving.is_empty()).then(|| {
                motion_agreement(&self.moving, &self.still_masked, MOTION_MASK_SHARE * camera)
            }),
        })
    }
}

impl TestMeasure for ComponentMeasure<'_> {
    fn add(
        &mut self,
        triplets: &KittiDataset,
        chunk: &[usize],
        _frames: &StepFrames,
        out: &StepOutputs,
        _device: &Device,
    ) -> Result<()> {
        if self.brightness {
            self.add_brightness(triplets, chunk, out)?;
        }
        if let (true, Some(s), UncertaintyTerm::On(form)) =
            (self.uncertainty, out.scales[0].sigma.clone(), self.config.plan.uncertainty)
        {
            let values = HostTensor::from_tensor(s).data.into_iter();
            self.sigma.extend(values.map(|v| v as f64 * form.scale + form.offset));
        }
        if self.motion {
            self.add_motion(triplets, chunk, out)?;
        }
        Ok(())
    }
}
