//! The loss of one training step: a short composition of one function per paper axis, each
//! a function of the networks' predictions ([`StepOutputs`]), the frames and the row's
//! [`LossPlan`] (monodepth2-style, reference-semantics.md 3.1, with the paper's variants).
//!
//! # Composition
//! ```text
//! per scale s in 0..4, every map at full resolution (see crate::train::step):
//!   warp_f     = sample(I_f, project(K, T_f, backproject(D_s)) + motion_f)   border padding
//!   warp_f     = a_f warp_f + b_f                              (brightness rows)
//!   pe_f       = 0.85 SSIM(warp_f, I_0) + 0.15 L1              (DW-SSIM rows: DW-SSIM)
//!   r          = mean_f pe_f | min_f pe_f (MR) | DC-masked mean (DC) | DC-penalised min (M+D)
//!   r          = automask(r, identity_f + noise_s)            (AM rows; identity_f = pe of the
//!                un-warped source without brightness; noise_s = 1e-5 N(0,1), LossInputs)
//!   r          = r / Sigma + ln Sigma, Sigma = 10 sigma + 0.1  (uncertainty rows)
//!   photo_s    = mean of r; DC, M+D: sum(r counted) / max(sum(counted), 1), pooled over B
//!   smooth_s   = 1e-3 / 2^s edge_aware(mean_normalise(disp_s), I_0 at scale s)
//!   bright_s   = 1e-3 / 2^s 1e-2 sum_f mean_B((p_f - 1)^2 + q_f^2)  (brightness rows; (p_f, q_f)
//!                the predicted pair in temporal order: (a_f, b_f) above is it for +1 and
//!                its inverse (1/p, -q/p) for -1)
//! total = sum_s (photo_s + smooth_s + bright_s) / 4 + 1e-6 / var(D_0 / mean D_0)
//!         (D_0: every frame's scale-0 depth the step predicted)
//!         + motion: 0.08 sparsity + 0.4 cropped smoothness of the residual fields of both
//!           sources stacked [2B, 3, H, W], normalised by T_f's translation column
//! ```
//! Every choice the paper leaves open is an entry of `docs/differences.md`; the code that
//! makes the choice cites the entry's slug.

use burn::tensor::module::avg_pool2d;
use burn::tensor::ops::AvgPoolOptions;
use burn::tensor::{Device, Tensor, TensorData};

use crate::determinism::{rng, standard_normal};
use crate::error::{Error, Result};
use crate::ops::depth_repr::depth_variance_loss;
use crate::ops::geometry::{
    Padding, backproject_depth, bilinear_sample, kitti_intrinsics, project_points,
    projection_validity, transform_points,
};
use crate::ops::illumination::{brightness_regularizer, dw_photometric_error};
use crate::ops::masks::{
    Boundary, auto_mask, depth_consistency_mask, min_reprojection, motion_smoothness,
    normalize_motion_field, sqrt_sparsity, uncertainty_loss,
};
use crate::ops::photometric::{
    PhotometricMix, brightness_affine, depth_error_weight, edge_aware_smoothness, mean_normalize,
    photometric_error,
};
use crate::ops::reduce::{mean_all, sum_all};
use crate::ops::sources::{consistency_masked_mean, penalized_min_reprojection};
use crate::train::config::TrainConfig;
use crate::train::model::Model;
use crate::train::plan::{
    AutoMasking, BrightnessTerm, LossPlan, MotionTerm, OcclusionHandling, PhotometricTerm,
    UncertaintyTerm,
};
use crate::train::step::{Oracle, ScaleOutputs, SourceOutputs, StepFrames, StepOutputs, forward};

/// The two regularisers of the motion field.
#[derive(Debug, Clone)]
pub struct MotionTerms {
    /// Weighted L1/2 sparsity of the normalised residual field.
    pub sparsity: Tensor<1>,
    /// Weighted group smoothness of the normalised residual field.
    pub smoothness: Tensor<1>,
}

/// What the loss reads besides the predictions and the frames: the camera and the
/// auto-mask's tie noise. Training builds it with [`LossInputs::for_step`]; the conformance
/// family gives both as inputs, so another implementation needs no random generator of ours.
#[derive(Debug, Clone)]
pub struct LossInputs {
    /// `K` `[B, 4, 4]` at the frames' resolution.
    pub k: Tensor<3>,
    /// `K^-1` `[B, 4, 4]`.
    pub inv_k: Tensor<3>,
    /// Per scale, finest first, the noise `[B, 2, H, W]` added to the identity errors
    /// (auto-mask rows; empty otherwise).
    pub tie_noise: Vec<Tensor<4>>,
}

impl LossInputs {
    /// Training's: monodepth2's KITTI intrinsics at the frames' resolution
    /// ([`kitti_intrinsics`]), and for auto-mask rows, per scale `s`, the tie noise
    /// `tie_noise_std * N(0, 1)` drawn from `rng(seed, "train/tie_noise", step * 4 + s)`.
    pub fn for_step(plan: &LossPlan, frames: &StepFrames, seed: u64, step: u64) -> LossInputs {
        let target = &frames.color[1];
        let [b, _, h, w] = target.dims();
        let device = target.device();
        let (k, inv_k) = kitti_camera(b, w, h, &device);
        let tie_noise = match plan.auto_mask {
            AutoMasking::On { tie_noise_std } => (0..plan.scales)
                .map(|s| tie_noise(seed, step, s, [b, 2, h, w], tie_noise_std, &device))
                .collect(),
            AutoMasking::Off => Vec::new(),
        };
        LossInputs { k, inv_k, tie_noise }
    }
}

/// monodepth2's KITTI `K` and `K^-1` at `w` x `h` ([`kitti_intrinsics`]), repeated for a
/// batch of `b`: `[b, 4, 4]` each.
pub fn kitti_camera(b: usize, w: usize, h: usize, device: &Device) -> (Tensor<3>, Tensor<3>) {
    let (k, inv_k) = kitti_intrinsics(w, h);
    let batched = |m: [f32; 16]| {
        Tensor::<3>::from_data(TensorData::new(m.to_vec(), [1, 4, 4]), device).repeat_dim(0, b)
    };
    (batched(k), batched(inv_k))
}

/// The terms of a step's loss, each a one-element tensor; their sum is the loss. The loss
/// CSV's columns are [`LossTerms::names`], the names of the fields a plan fills.
#[derive(Debug, Clone)]
pub struct LossTerms {
    /// The photometric term, averaged over the scales.
    pub photometric: Tensor<1>,
    /// The edge-aware smoothness, averaged over the scales.
    pub smoothness: Tensor<1>,
    /// The brightness regulariser, averaged over the scales (brightness rows).
    pub brightness: Option<Tensor<1>>,
    /// The depth variance loss (disparity and softplus rows).
    pub variance: Option<Tensor<1>>,
    /// The motion regularisers (motion rows; zero before the motion map starts).
    pub motion: Option<MotionTerms>,
}

impl LossTerms {
    /// `(name, value)` of every term present, in the CSV's order.
    pub fn named(&self) -> Vec<(&'static str, Tensor<1>)> {
        let mut terms = vec![("photometric", self.photometric.clone())];
        terms.push(("smoothness", self.smoothness.clone()));
        terms.extend(self.brightness.clone().map(|t| ("brightness", t)));
        terms.extend(self.variance.clone().map(|t| ("variance", t)));
        if let Some(motion) = &self.motion {
            terms.push(("motion_sparsity", motion.sparsity.clone()));
            terms.push(("motion_smoothness", motion.smoothness.clone()));
        }
        terms
    }

    /// The sum of the terms, in [`LossTerms::named`] order.
    pub fn total(&self) -> Tensor<1> {
        self.named().into_iter().map(|(_, t)| t).reduce(|a, b| a + b).expect("a loss term")
    }

    /// The names of the terms a step under `plan` has, in order (the loss CSV's columns).
    pub fn names(plan: &LossPlan) -> Vec<&'static str> {
        let mut names = vec!["photometric", "smoothness"];
        if matches!(plan.brightness, BrightnessTerm::Affine { .. }) {
            names.push("brightness");
        }
        if plan.regularisers.variance_weight.is_some() {
            names.push("variance");
        }
        if matches!(plan.motion, MotionTerm::On(_)) {
            names.extend(["motion_sparsity", "motion_smoothness"]);
        }
        names
    }
}

/// The loss of `model` on `frames` at optimiser step `step`: [`forward`], then [`loss`].
///
/// # Errors
/// If the frames' shapes are not valid network inputs or the model was built for another
/// plan.
pub fn step_loss(
    model: &Model,
    config: &TrainConfig,
    frames: &StepFrames,
    step: u64,
) -> Result<LossTerms> {
    let outputs = forward(model, &config.plan, frames, step, &Oracle::default())?;
    let inputs = LossInputs::for_step(&config.plan, frames, config.seed, step);
    loss(&config.plan, &outputs, frames, &inputs, step)
}

/// The loss of the predictions `outputs` on `frames` under `plan` at optimiser step `step`
/// (which only decides whether a missing motion field is an error: before the motion map's
/// ramp starts there is none), with the camera and tie noise of `inputs`. A pure function:
/// the conformance function `row_loss` is this with every input given.
///
/// The auto-mask acts on the error already reduced over the sources, so it combines with
/// every occlusion handling (DIFFERENCE(automask-after-reduction)).
///
/// # Errors
/// If `outputs` lack a prediction the plan needs (or hold one it does not), or `inputs` lack
/// the tie noise of a scale (auto-mask rows).
pub fn loss(
    plan: &LossPlan,
    outputs: &StepOutputs,
    frames: &StepFrames,
    inputs: &LossInputs,
    step: u64,
) -> Result<LossTerms> {
    let target = frames.color[1].clone();
    let device = target.device();
    let (k, inv_k) = (inputs.k.clone(), inputs.inv_k.clone());
    let (motion, fields) = motion_terms(plan, outputs, step, &device)?;
    let identity = identity_errors(plan, frames);
    let penalty = brightness_penalty(plan, &outputs.sources)?;
    let mut photometric = Vec::new();
    let mut smoothness = Vec::new();
    let mut brightness = Vec::new();
    for (s, scale) in outputs.scales.iter().enumerate() {
        let (errors, consistent) = source_errors(plan, outputs, frames, (&k, &inv_k), &fields, s)?;
        let (reduced, counted) = reduce_sources(plan.occlusion, errors, consistent);
        let reduced = match (plan.auto_mask, identity.as_ref()) {
            (AutoMasking::On { .. }, Some(identity)) => {
                let noise = inputs.tie_noise.get(s).cloned().ok_or_else(|| {
                    Error::invalid(
                        "training step",
                        format!(
                            "the auto-mask needs tie noise for scale {s}, the loss inputs have {} scales of it",
                            inputs.tie_noise.len()
                        ),
                    )
                })?;
                auto_masked(reduced, identity.clone(), noise).0
            }
            _ => reduced,
        };
        let reduced = match plan.uncertainty {
            UncertaintyTerm::On(form) => {
                let sigma = scale.sigma.clone().ok_or_else(|| missing("the uncertainty map"))?;
                uncertainty_loss(reduced, sigma.mul_scalar(form.scale).add_scalar(form.offset))
            }
            UncertaintyTerm::Off => reduced,
        };
        photometric.push(match counted {
            None => mean_all(reduced),
            Some(weight) => sum_all(reduced * weight.clone()) / sum_all(weight).clamp_min(1.0),
        });
        let factor = plan.regularisers.smoothness_weight / f64::powi(2.0, s as i32);
        let image = downsample(target.clone(), s);
        smoothness.push(
            edge_aware_smoothness(mean_normalize(scale.disparity.clone()), image)
                .mul_scalar(factor),
        );
        if let Some((penalty, weight)) = &penalty {
            brightness.push(penalty.clone().mul_scalar(factor * weight));
        }
    }
    let variance = plan.regularisers.variance_weight.map(|weight| {
        let depths: Vec<Tensor<4>> = outputs.scales[0].depth.iter().flatten().cloned().collect();
        depth_variance_loss(Tensor::cat(depths, 0)).mul_scalar(weight)
    });
    Ok(LossTerms {
        photometric: per_scale_mean(photometric),
        smoothness: per_scale_mean(smoothness),
        brightness: (!brightness.is_empty()).then(|| per_scale_mean(brightness)),
        variance,
        motion,
    })
}

/// The warped sources' photometric errors `[B, 2, H, W]` (source -1 first) at output scale
/// `s`, and for the depth-consistency rows each source's consistency mask `[B, 1, H, W]`
/// (empty otherwise): the part of [`loss`] before the reduction over the sources, which the
/// mask diagnostics (`crate::train::mask_truth`) read too. `camera` is `(K, K^-1)`, `fields`
/// the motion residuals of [`motion_terms`].
///
/// # Errors
/// If `outputs` lack a prediction the plan needs at this scale.
pub(crate) fn source_errors(
    plan: &LossPlan,
    outputs: &StepOutputs,
    frames: &StepFrames,
    camera: (&Tensor<3>, &Tensor<3>),
    fields: &[Option<Tensor<3>>; 2],
    s: usize,
) -> Result<(Tensor<4>, Vec<Tensor<4>>)> {
    let scale = &outputs.scales[s];
    let depth = scale.depth[1].clone().ok_or_else(|| missing("the target's depth"))?;
    let cam_points = backproject_depth(depth, camera.1.clone());
    let mut errors = Vec::new();
    let mut consistent = Vec::new();
    for (j, (source, f)) in outputs.sources.iter().zip([0usize, 2]).enumerate() {
        let points =
            transform_points(cam_points.clone(), source.transform.clone(), fields[j].clone());
        let (error, kept) = source_error(plan, frames, scale, source, f, points, camera.0)?;
        errors.push(error);
        consistent.extend(kept);
    }
    Ok((Tensor::cat(errors, 1), consistent))
}

fn missing(what: &str) -> Error {
    Error::invalid(
        "training step",
        format!("the loss plan needs {what}, the predictions have none"),
    )
}

fn per_scale_mean(terms: Vec<Tensor<1>>) -> Tensor<1> {
    let n = terms.len() as f64;
    terms.into_iter().reduce(|a, b| a + b).expect("at least one scale").div_scalar(n)
}

/// The motion regularisers (zero before the ramp starts) and each source's residual field
/// `[B, 3, H*W]` for the warp.
pub(crate) fn motion_terms(
    plan: &LossPlan,
    outputs: &StepOutputs,
    step: u64,
    device: &Device,
) -> Result<(Option<MotionTerms>, [Option<Tensor<3>>; 2])> {
    let schedule = match (plan.motion, &outputs.motion) {
        (MotionTerm::Off, None) => return Ok((None, [None, None])),
        (MotionTerm::Off, Some(_)) => {
            return Err(Error::invalid(
                "training step",
                "the loss plan has no motion map, the predictions have a motion field",
            ));
        }
        (MotionTerm::On(schedule), _) => schedule,
    };
    let Some(residual) = outputs.motion.clone() else {
        if plan.motion_ramp(step) > 0.0 {
            return Err(missing("the motion field"));
        }
        let zero = || Tensor::<1>::zeros([1], device);
        return Ok((Some(MotionTerms { sparsity: zero(), smoothness: zero() }), [None, None]));
    };
    let [n, _, h, w] = residual.dims();
    let b = n / 2;
    let background = Tensor::cat(
        outputs.sources.iter().map(|p| p.transform.clone().slice([0..b, 0..3, 3..4])).collect(),
        0,
    )
    .reshape([n, 3, 1, 1]);
    let normalised = normalize_motion_field(residual.clone(), background);
    let terms = MotionTerms {
        sparsity: sqrt_sparsity(normalised.clone()).mul_scalar(schedule.sparsity_weight),
        smoothness: motion_smoothness(normalised, Boundary::Crop)
            .mul_scalar(schedule.smoothness_weight),
    };
    let field = |j: usize| Some(residual.clone().narrow(0, j * b, b).reshape([b, 3, h * w]));
    Ok((Some(terms), [field(0), field(1)]))
}

/// The unwarped sources' errors `[B, 2, H, W]` (auto-mask rows).
pub(crate) fn identity_errors(plan: &LossPlan, frames: &StepFrames) -> Option<Tensor<4>> {
    let AutoMasking::On { .. } = plan.auto_mask else { return None };
    let mix = PhotometricMix::SsimAndL1 { alpha: plan.photometric.ssim_weight() };
    let target = frames.color[1].clone();
    Some(Tensor::cat(
        vec![
            photometric_error(frames.color[0].clone(), target.clone(), mix),
            photometric_error(frames.color[2].clone(), target, mix),
        ],
        1,
    ))
}

/// `sum_f (a_f - 1)^2 + b_f^2` of the predicted pairs with its weight (brightness rows).
fn brightness_penalty(
    plan: &LossPlan,
    sources: &[SourceOutputs; 2],
) -> Result<Option<(Tensor<1>, f64)>> {
    let BrightnessTerm::Affine { weight, .. } = plan.brightness else { return Ok(None) };
    let mut total: Option<Tensor<1>> = None;
    for source in sources {
        let pair = source.brightness.as_ref().ok_or_else(|| missing("a brightness pair"))?;
        let term = brightness_regularizer(pair.predicted.a.clone(), pair.predicted.b.clone());
        total = Some(match total {
            Some(p) => p + term,
            None => term,
        });
    }
    Ok(total.map(|t| (t, weight)))
}

/// One source's photometric error `[B, 1, H, W]` against the target at one scale, and its
/// depth-consistency mask (DC, M+D rows).
fn source_error(
    plan: &LossPlan,
    frames: &StepFrames,
    scale: &ScaleOutputs,
    source: &SourceOutputs,
    f: usize,
    points: Tensor<3>,
    k: &Tensor<3>,
) -> Result<(Tensor<4>, Option<Tensor<4>>)> {
    let target = frames.color[1].clone();
    let [_, _, h, w] = target.dims();
    let (grid, z) = project_points(points, k.clone(), h, w);
    let mut warped =
        bilinear_sample(frames.color[f].clone(), grid.clone(), plan.alignment, Padding::Border);
    if let BrightnessTerm::Affine { .. } = plan.brightness {
        let pair = source.brightness.as_ref().ok_or_else(|| missing("a brightness pair"))?;
        warped = brightness_affine(warped, pair.applied.0.clone(), pair.applied.1.clone());
    }
    let consistency = plan.occlusion.uses_depth_consistency();
    let dw_ssim = matches!(plan.photometric, PhotometricTerm::DepthWeightedSsim { .. });
    let geometry = if consistency || dw_ssim {
        let source_depth = scale.depth[f].clone().ok_or_else(|| missing("source depth"))?;
        let sampled = bilinear_sample(source_depth, grid.clone(), plan.alignment, Padding::Border);
        Some((sampled, projection_validity(grid, z.clone())))
    } else {
        None
    };
    let error = match (plan.photometric, &geometry) {
        (
            PhotometricTerm::DepthWeightedSsim { ssim_weight, c2, epsilon },
            Some((sampled, valid)),
        ) => {
            let weight = depth_error_weight(z.clone(), sampled.clone(), valid.clone().float());
            dw_photometric_error(warped, target, weight, c2, epsilon, ssim_weight)
        }
        (photometric, _) => photometric_error(
            warped,
            target,
            PhotometricMix::SsimAndL1 { alpha: photometric.ssim_weight() },
        ),
    };
    let kept = match (consistency, geometry) {
        (true, Some((sampled, valid))) => Some(depth_consistency_mask(z, sampled, valid)),
        _ => None,
    };
    Ok((error, kept))
}

/// Auto-masking of the reduced error `[B, 1, H, W]` against the identity errors
/// `[B, 2, H, W]`: the reduced error stands for both warped sources (monodepth2 compares the
/// minimum over its warped sources with each identity error), so it is given twice. Returns
/// [`auto_mask`]'s `(masked error, kept)`.
pub(crate) fn auto_masked(
    reduced: Tensor<4>,
    identity: Tensor<4>,
    noise: Tensor<4>,
) -> (Tensor<4>, Tensor<4>) {
    let doubled = Tensor::cat(vec![reduced.clone(), reduced], 1);
    auto_mask(doubled, identity, noise)
}

/// The per-pixel reduction over the sources `[B, 1, H, W]`, and the pixels counted in the
/// image mean (`None`: every pixel).
pub(crate) fn reduce_sources(
    occlusion: OcclusionHandling,
    errors: Tensor<4>,
    consistent: Vec<Tensor<4>>,
) -> (Tensor<4>, Option<Tensor<4>>) {
    match occlusion {
        OcclusionHandling::Average => (errors.mean_dim(1), None),
        OcclusionHandling::MinReprojection => (min_reprojection(errors).0, None),
        OcclusionHandling::DepthConsistency => {
            let (mean, counted) = consistency_masked_mean(errors, Tensor::cat(consistent, 1));
            (mean, Some(counted))
        }
        OcclusionHandling::Both { penalty } => {
            let mask = Tensor::cat(consistent, 1);
            let (min, counted, _) = penalized_min_reprojection(errors, mask, penalty);
            (min, Some(counted))
        }
    }
}

/// `std * N(0, 1)` of `shape` from `rng(seed, "train/tie_noise", step * 4 + scale)`.
fn tie_noise(
    seed: u64,
    step: u64,
    scale: usize,
    shape: [usize; 4],
    std: f64,
    device: &Device,
) -> Tensor<4> {
    let mut r = rng(seed, "train/tie_noise", step * 4 + scale as u64);
    let n = shape.iter().product();
    let values: Vec<f32> = (0..n).map(|_| (std * standard_normal(&mut r)) as f32).collect();
    Tensor::from_data(TensorData::new(values, shape), device)
}

/// The image at scale `s`: `2^s x 2^s` box average (DIFFERENCE(smoothness-image-box-average)).
fn downsample(x: Tensor<4>, s: usize) -> Tensor<4> {
    if s == 0 {
        return x;
    }
    let k = 1 << s;
    avg_pool2d(x, AvgPoolOptions::new([k, k]))
}
