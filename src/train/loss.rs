//! The loss of one training step, composed from the pure functions of [`crate::ops`]
//! (monodepth2-style, reference-semantics.md 3.1, with the paper's variants per row).
//!
//! # Composition
//! ```text
//! frames (-1, 0, +1); depth net on frame 0 (and on -1, +1 when DC, DW-SSIM or the running
//! motion net need source depth); pose net on (-1, 0) inverted and (0, +1)
//! per scale s in 0..4, every map upsampled (bilinear, half-pixel) to full resolution:
//!   D_s        = repr(upsample(out_s))                       (the row's representation)
//!   warp_f     = sample(I_f, project(K, T_f, backproject(D_s)) + motion_f)   border padding
//!   warp_f     = a_f warp_f + b_f                              (brightness rows)
//!   pe_f       = 0.85 SSIM(warp_f, I_0) + 0.15 L1              (DW-SSIM rows: DW-SSIM)
//!   r          = mean_f pe_f | min_f pe_f (MR) | DC-masked mean (DC) | DC-penalised min (M+D)
//!   r          = automask(r, identity_f + 1e-5 N(0,1))        (AM rows)
//!   r          = r / Sigma + ln Sigma, Sigma = 10 sigma + 0.1  (uncertainty rows)
//!   photo_s    = mean of r over the counted pixels
//!   smooth_s   = 1e-3 / 2^s edge_aware(mean_normalise(disp_s), I_0 at scale s)
//!   bright_s   = 1e-3 / 2^s 1e-2 sum_f ((a_f - 1)^2 + b_f^2)   (brightness rows)
//! total = sum_s (photo_s + smooth_s + bright_s) / 4 + 1e-6 / var(D_0 / mean D_0)
//!         + motion: 0.08 sparsity + 0.4 smoothness of the normalised residual field
//! ```
//! Every choice the paper leaves open is listed in REPRODUCING.md (differences).

use burn::tensor::module::{avg_pool2d, interpolate};
use burn::tensor::ops::{AvgPoolOptions, InterpolateMode, InterpolateOptions};
use burn::tensor::{Bool, Device, Tensor, TensorData};

use crate::determinism::{rng, standard_normal};
use crate::error::Result;
use crate::experiment::{Occlusion, Representation};
use crate::ops::depth_repr::{
    depth_variance_loss, disparity_to_depth, scaled_disparity_to_depth, softplus_depth,
};
use crate::ops::geometry::{
    Padding, backproject_depth, bilinear_sample, kitti_intrinsics, project_points,
    transform_points, transformation_from_parameters,
};
use crate::ops::masks::{
    Boundary, auto_mask, depth_consistency_mask, min_reprojection, motion_smoothness,
    sqrt_sparsity, uncertainty_loss,
};
use crate::ops::photometric::{
    PhotometricMix, brightness_affine, depth_error_weight, edge_aware_smoothness, mean_normalize,
    photometric_error, weighted_ssim,
};
use crate::ops::reduce::{mean_all, sum_all};
use crate::train::config::TrainConfig;
use crate::train::model::Model;

/// The frames of a step: index 0, 1, 2 = frames -1, 0, +1, each `[B, 3, H, W]` in [0, 1].
#[derive(Debug, Clone)]
pub struct StepFrames {
    /// Un-jittered frames (the losses).
    pub color: Vec<Tensor<4>>,
    /// Jittered frames (the networks' inputs).
    pub color_aug: Vec<Tensor<4>>,
}

/// The named terms of a step's loss, in a fixed order per row; their sum is the loss.
#[derive(Debug, Clone)]
pub struct LossTerms {
    /// `(name, one-element value)`.
    pub terms: Vec<(&'static str, Tensor<1>)>,
}

impl LossTerms {
    /// The sum of the terms.
    pub fn total(&self) -> Tensor<1> {
        self.terms.iter().map(|(_, t)| t.clone()).reduce(|a, b| a + b).expect("a loss term")
    }

    /// The term names of `config`'s rows, in order (the loss CSV's columns).
    pub fn names(config: &TrainConfig) -> Vec<&'static str> {
        let mut names = vec!["photometric", "smoothness"];
        if config.loss.brightness_weight.is_some() {
            names.push("brightness");
        }
        if config.loss.variance_weight.is_some() {
            names.push("variance");
        }
        if config.loss.motion.is_some() {
            names.extend(["motion_sparsity", "motion_smoothness"]);
        }
        names
    }
}

/// Per-frame full-resolution depth and native-scale outputs of one scale.
struct ScaleOutputs {
    /// Depth of each predicted frame (index into the step's frames), full resolution.
    depth: [Option<Tensor<4>>; 3],
    /// The target's disparity-like map at the native scale (smoothness).
    disparity: Tensor<4>,
    /// The target's `Sigma` at full resolution (uncertainty rows).
    sigma: Option<Tensor<4>>,
}

/// One source frame's pose (and brightness) relative to the target.
struct SourcePose {
    transform: Tensor<3>,
    brightness: Option<(Tensor<4>, Tensor<4>)>,
}

/// Exact ground truth put in place of a network's prediction: a diagnostic on the synthetic
/// data (does one half of the model learn when the other half is exact?). Built by
/// [`crate::train::oracle::GroundTruth`]; never used by `reproduce`.
#[derive(Debug, Clone, Default)]
pub struct Oracle {
    /// Target-to-source transforms of sources -1 and +1, `[B, 4, 4]` each, used instead of
    /// the pose net's (whose outputs, brightness included, are otherwise kept).
    pub poses: Option<[Tensor<3>; 2]>,
    /// Target depth `[B, 1, H, W]`, used for warping at every scale instead of the depth
    /// net's (smoothness and the other regularisers still see the network's output).
    pub depth: Option<Tensor<4>>,
}

/// The loss of `model` on `frames` at optimiser step `step`.
///
/// # Errors
/// If the frames' shapes are not valid network inputs.
pub fn step_loss(
    model: &Model,
    config: &TrainConfig,
    frames: &StepFrames,
    step: u64,
) -> Result<LossTerms> {
    step_loss_with(model, config, frames, step, &Oracle::default())
}

/// [`step_loss`] with the parts of `oracle` that are set replacing the networks' predictions.
///
/// # Errors
/// If the frames' shapes are not valid network inputs.
pub fn step_loss_with(
    model: &Model,
    config: &TrainConfig,
    frames: &StepFrames,
    step: u64,
    oracle: &Oracle,
) -> Result<LossTerms> {
    let loss = &config.loss;
    let target = frames.color[1].clone();
    let [b, _, h, w] = target.dims();
    let device = target.device();
    let (k, inv_k) = intrinsics(b, w, h, &device);
    let predicted: Vec<usize> =
        if config.needs_source_depth(step) { vec![0, 1, 2] } else { vec![1] };
    let mut scales = depth_outputs(model, config, frames, &predicted, (h, w))?;
    if let Some(depth) = &oracle.depth {
        for scale in &mut scales {
            scale.depth[1] = Some(depth.clone());
        }
    }
    let (mut poses, brightness_penalty) = source_poses(model, frames, b)?;
    if let Some(transforms) = &oracle.poses {
        for (pose, transform) in poses.iter_mut().zip(transforms) {
            pose.transform = transform.clone();
        }
    }

    let mut names_terms = Vec::new();
    let mut motion_terms = None;
    let mut motion: [Option<Tensor<3>>; 2] = [None, None];
    if let (Some(schedule), Some(net)) = (loss.motion, model.motion.as_ref()) {
        let ramp = schedule.ramp(step);
        let zero = || Tensor::<1>::zeros([1], &device);
        if ramp > 0.0 {
            let depth = |f: usize| scales[0].depth[f].clone().expect("source depth").detach();
            let out = net.forward(
                Tensor::cat(vec![frames.color_aug[1].clone(), frames.color_aug[1].clone()], 0),
                Tensor::cat(vec![depth(1), depth(1)], 0),
                Tensor::cat(vec![frames.color_aug[0].clone(), frames.color_aug[2].clone()], 0),
                Tensor::cat(vec![depth(0), depth(2)], 0),
            )?;
            let residual = out.residual_translation.mul_scalar(ramp);
            let background = Tensor::cat(
                poses.iter().map(|p| p.transform.clone().slice([0..b, 0..3, 3..4])).collect(),
                0,
            )
            .reshape([2 * b, 3, 1, 1]);
            let total = residual.clone() + background;
            let rms = total.powi_scalar(2).mean_dim(1).mean_dim(2).mean_dim(3);
            let normalised = residual.clone() / rms.mul_scalar(3.0).add_scalar(1e-12).sqrt();
            motion_terms = Some((
                sqrt_sparsity(normalised.clone()).mul_scalar(schedule.sparsity_weight),
                motion_smoothness(normalised, Boundary::Crop)
                    .mul_scalar(schedule.smoothness_weight),
            ));
            for (j, slot) in motion.iter_mut().enumerate() {
                *slot = Some(residual.clone().narrow(0, j * b, b).reshape([b, 3, h * w]));
            }
        } else {
            motion_terms = Some((zero(), zero()));
        }
    }

    let identity = loss.auto_mask_noise.map(|_| {
        let mix = PhotometricMix::SsimAndL1 { alpha: loss.ssim_weight };
        Tensor::cat(
            vec![
                photometric_error(frames.color[0].clone(), target.clone(), mix),
                photometric_error(frames.color[2].clone(), target.clone(), mix),
            ],
            1,
        )
    });

    let consistency = config.uses_depth_consistency();
    let needs_geometry = loss.dw_ssim.is_some() || consistency;
    let mut photometric = Vec::new();
    let mut smoothness = Vec::new();
    let mut brightness = Vec::new();
    for (s, scale) in scales.iter().enumerate() {
        let depth = scale.depth[1].clone().expect("target depth");
        let cam_points = backproject_depth(depth, inv_k.clone());
        let mut errors = Vec::new();
        let mut consistent = Vec::new();
        for (j, (pose, f)) in poses.iter().zip([0usize, 2]).enumerate() {
            let points =
                transform_points(cam_points.clone(), pose.transform.clone(), motion[j].clone());
            let (grid, z) = project_points(points, k.clone(), h, w);
            let mut warped = bilinear_sample(
                frames.color[f].clone(),
                grid.clone(),
                loss.alignment,
                Padding::Border,
            );
            if let Some((a, b_offset)) = &pose.brightness {
                warped = brightness_affine(warped, a.clone(), b_offset.clone());
            }
            let geometry = needs_geometry.then(|| {
                let source_depth = scale.depth[f].clone().expect("source depth");
                let sampled =
                    bilinear_sample(source_depth, grid.clone(), loss.alignment, Padding::Border);
                (sampled, in_bounds(grid, z.clone()))
            });
            let error = match (loss.dw_ssim, &geometry) {
                (Some((c2, epsilon)), Some((sampled, valid))) => {
                    let weight =
                        depth_error_weight(z.clone(), sampled.clone(), valid.clone().float());
                    dw_photometric(warped, target.clone(), weight, c2, epsilon, loss.ssim_weight)
                }
                _ => photometric_error(
                    warped,
                    target.clone(),
                    PhotometricMix::SsimAndL1 { alpha: loss.ssim_weight },
                ),
            };
            errors.push(error);
            if consistency {
                let (sampled, valid) = geometry.clone().expect("geometry for depth consistency");
                consistent.push(depth_consistency_mask(z, sampled, valid));
            }
        }
        let errors = Tensor::cat(errors, 1);
        let (mut reduced, counted) = match config.settings.occlusion {
            Occlusion::None => (errors.mean_dim(1), None),
            Occlusion::MinReprojection => (min_reprojection(errors).0, None),
            Occlusion::DepthConsistency => {
                let mask = Tensor::cat(consistent, 1);
                let count = mask.clone().sum_dim(1);
                let mean = (errors * mask).sum_dim(1) / count.clone().clamp_min(1.0);
                (mean, Some(count.greater_elem(0.0).float()))
            }
            Occlusion::Both => {
                let mask = Tensor::cat(consistent, 1);
                let count = mask.clone().sum_dim(1);
                let penalised =
                    errors + mask.neg().add_scalar(1.0).mul_scalar(loss.occluded_penalty);
                (min_reprojection(penalised).0, Some(count.greater_elem(0.0).float()))
            }
        };
        if let (Some(std), Some(identity)) = (loss.auto_mask_noise, identity.as_ref()) {
            let noise = tie_noise(config.seed, step, s, identity.dims(), std, &device);
            let doubled = Tensor::cat(vec![reduced.clone(), reduced], 1);
            reduced = auto_mask(doubled, identity.clone(), noise).0;
        }
        if let (Some(form), Some(sigma)) = (loss.uncertainty, scale.sigma.clone()) {
            let sigma = sigma.mul_scalar(form.scale).add_scalar(form.offset);
            reduced = uncertainty_loss(reduced, sigma);
        }
        photometric.push(match counted {
            None => mean_all(reduced),
            Some(weight) => sum_all(reduced * weight.clone()) / sum_all(weight).clamp_min(1.0),
        });
        let factor = loss.smoothness_weight / f64::powi(2.0, s as i32);
        let image = downsample(target.clone(), s);
        smoothness.push(
            edge_aware_smoothness(mean_normalize(scale.disparity.clone()), image)
                .mul_scalar(factor),
        );
        if let (Some(weight), Some(penalty)) = (loss.brightness_weight, brightness_penalty.clone())
        {
            brightness.push(penalty.mul_scalar(factor * weight));
        }
    }
    let per_scale_mean = |terms: Vec<Tensor<1>>| {
        let n = terms.len() as f64;
        terms.into_iter().reduce(|a, b| a + b).expect("at least one scale").div_scalar(n)
    };
    names_terms.push(("photometric", per_scale_mean(photometric)));
    names_terms.push(("smoothness", per_scale_mean(smoothness)));
    if !brightness.is_empty() {
        names_terms.push(("brightness", per_scale_mean(brightness)));
    }
    if let Some(weight) = loss.variance_weight {
        let depths: Vec<Tensor<4>> = scales[0].depth.iter().flatten().cloned().collect();
        names_terms
            .push(("variance", depth_variance_loss(Tensor::cat(depths, 0)).mul_scalar(weight)));
    }
    if let Some((sparsity, smooth)) = motion_terms {
        names_terms.push(("motion_sparsity", sparsity));
        names_terms.push(("motion_smoothness", smooth));
    }
    Ok(LossTerms { terms: names_terms })
}

/// The depth net's outputs per scale for the frames in `predicted`.
fn depth_outputs(
    model: &Model,
    config: &TrainConfig,
    frames: &StepFrames,
    predicted: &[usize],
    (h, w): (usize, usize),
) -> Result<Vec<ScaleOutputs>> {
    let b = frames.color[1].dims()[0];
    let input = Tensor::cat(predicted.iter().map(|&f| frames.color_aug[f].clone()).collect(), 0);
    let out = model.depth(input)?;
    let target_slot = predicted.iter().position(|&f| f == 1).expect("the target is predicted");
    let mut scales = Vec::with_capacity(config.loss.scales);
    for s in 0..config.loss.scales {
        let native = out.depth[s].clone();
        let up = upsample(native.clone(), h, w);
        let depth_all = representation_depth(config, up);
        let mut depth: [Option<Tensor<4>>; 3] = [None, None, None];
        for (slot, &f) in predicted.iter().enumerate() {
            depth[f] = Some(depth_all.clone().narrow(0, slot * b, b));
        }
        let native_target = native.narrow(0, target_slot * b, b);
        let disparity = match config.settings.representation {
            Representation::Softplus => representation_depth(config, native_target).recip(),
            Representation::Disparity | Representation::ScaledDisparity => native_target,
        };
        let sigma = out
            .uncertainty
            .as_ref()
            .map(|u| upsample(u[s].clone().narrow(0, target_slot * b, b), h, w));
        scales.push(ScaleOutputs { depth, disparity, sigma });
    }
    Ok(scales)
}

/// Depth from the decoder's (upsampled) output under the row's representation, within
/// [`crate::train::config::LossConfig::depth_clamp`] when set (the sigmoid output of the
/// disparity form is clamped to `[1/max, 1/min]` before `1/x`, softplus depth after).
pub fn representation_depth(config: &TrainConfig, output: Tensor<4>) -> Tensor<4> {
    let clamp = config.loss.depth_clamp;
    match config.settings.representation {
        Representation::ScaledDisparity => {
            scaled_disparity_to_depth(output, config.loss.min_depth, config.loss.max_depth).1
        }
        Representation::Disparity => match clamp {
            Some((min, max)) => disparity_to_depth(output.clamp(1.0 / max, 1.0 / min)),
            None => disparity_to_depth(output),
        },
        Representation::Softplus => match clamp {
            Some((min, max)) => softplus_depth(output).clamp(min, max),
            None => softplus_depth(output),
        },
    }
}

/// Poses of sources -1 and +1 relative to the target, with the brightness pairs, and the
/// brightness regulariser `mean_B sum_f (a_f - 1)^2 + b_f^2` when the head exists.
fn source_poses(
    model: &Model,
    frames: &StepFrames,
    b: usize,
) -> Result<(Vec<SourcePose>, Option<Tensor<1>>)> {
    let mut poses = Vec::new();
    let mut penalty: Option<Tensor<1>> = None;
    for (first, second, invert) in [(0, 1, true), (1, 2, false)] {
        let out = model
            .pose
            .forward(frames.color_aug[first].clone(), frames.color_aug[second].clone())?;
        let transform = transformation_from_parameters(
            out.axis_angle.reshape([b, 1, 3]),
            out.translation.reshape([b, 1, 3]),
            invert,
        );
        let brightness = out.brightness.map(|ab| {
            let term =
                mean_all(ab.a.clone().sub_scalar(1.0).powi_scalar(2) + ab.b.clone().powi_scalar(2));
            penalty = Some(match penalty.take() {
                Some(p) => p + term,
                None => term,
            });
            // The pair is predicted in temporal order; for the -1 frame invert I' = a I + b.
            let (a, offset) =
                if invert { (ab.a.clone().recip(), ab.b.neg() / ab.a) } else { (ab.a, ab.b) };
            (a.reshape([b, 1, 1, 1]), offset.reshape([b, 1, 1, 1]))
        });
        poses.push(SourcePose { transform, brightness });
    }
    Ok((poses, penalty))
}

/// `0.85 mean_c(DW-SSIM * avg_weight) + 0.15 L1`, full size: inputs reflection-padded by one
/// pixel like monodepth2's SSIM so the 3x3 VALID pooling returns H x W.
fn dw_photometric(
    warped: Tensor<4>,
    target: Tensor<4>,
    weight: Tensor<4>,
    c2: f64,
    epsilon: f64,
    ssim_weight: f64,
) -> Tensor<4> {
    use burn::tensor::ops::PadMode;
    let pad = |t: Tensor<4>| t.pad([(1, 1), (1, 1)], PadMode::Reflect);
    let l1 = (target.clone() - warped.clone()).abs().mean_dim(1);
    let (ssim, avg_weight) = weighted_ssim(pad(warped), pad(target), pad(weight), c2, epsilon);
    (ssim * avg_weight).mean_dim(1).mul_scalar(ssim_weight) + l1.mul_scalar(1.0 - ssim_weight)
}

/// Projections inside `[0, W-1) x [0, H-1)` with positive depth (reference-semantics 3.2).
fn in_bounds(grid: Tensor<4>, z: Tensor<4>) -> Tensor<4, Bool> {
    let [b, h, w, _] = grid.dims();
    let coord = |i: usize| grid.clone().narrow(3, i, 1).reshape([b, 1, h, w]);
    let inside = |g: Tensor<4>| g.clone().greater_equal_elem(-1.0).bool_and(g.lower_elem(1.0));
    inside(coord(0)).bool_and(inside(coord(1))).bool_and(z.greater_elem(0.0))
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

/// Batched `K` and `K^-1` at the training resolution.
fn intrinsics(b: usize, w: usize, h: usize, device: &Device) -> (Tensor<3>, Tensor<3>) {
    let (k, inv_k) = kitti_intrinsics(w, h);
    let batched = |m: [f32; 16]| {
        Tensor::<3>::from_data(TensorData::new(m.to_vec(), [1, 4, 4]), device).repeat_dim(0, b)
    };
    (batched(k), batched(inv_k))
}

/// Bilinear, half-pixel centres (monodepth2's `F.interpolate(align_corners=False)`).
fn upsample(x: Tensor<4>, h: usize, w: usize) -> Tensor<4> {
    if x.dims()[2] == h && x.dims()[3] == w {
        return x;
    }
    interpolate(
        x,
        InterpolateOptions::new(InterpolateMode::Bilinear)
            .with_output_size([h, w])
            .with_align_corners(false),
    )
}

/// The image at scale `s`: `2^s x 2^s` box average.
fn downsample(x: Tensor<4>, s: usize) -> Tensor<4> {
    if s == 0 {
        return x;
    }
    let k = 1 << s;
    avg_pool2d(x, AvgPoolOptions::new([k, k]))
}
