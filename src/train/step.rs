//! Every network call of one training step: [`forward`] runs the depth, pose and motion
//! networks that the [`LossPlan`] needs and returns their predictions as [`StepOutputs`], the
//! only input of the loss ([`crate::train::loss::loss`]) besides the frames.
//!
//! ```text
//! depth net on frame 0 (and on -1, +1 when the plan needs source depth at this step)
//!   per scale s: D_s = repr(upsample(out_s)) at full resolution; disp_s at the native scale;
//!   Sigma's sigmoid upsampled (uncertainty rows)
//! pose net on (-1, 0), inverted, and on (0, +1); brightness pair (a, b) per source
//! motion net (motion rows, once its ramp has started) on (0, D_0(0)) against (f, D_0(f)),
//!   source depth detached; its residual field times the ramp factor
//! ```

use burn::tensor::Tensor;
use burn::tensor::module::interpolate;
use burn::tensor::ops::{InterpolateMode, InterpolateOptions};

use crate::error::{Error, Result};
use crate::nn::pose::Brightness;
use crate::ops::depth_repr::{disparity_to_depth, scaled_disparity_to_depth, softplus_depth};
use crate::ops::geometry::transformation_from_parameters;
use crate::ops::illumination::invert_brightness;
use crate::train::model::Model;
use crate::train::plan::{
    BrightnessTerm, DepthRepresentation, LossPlan, MotionTerm, UncertaintyTerm,
};

/// The frames of a step: index 0, 1, 2 = frames -1, 0, +1, each `[B, 3, H, W]` in [0, 1].
#[derive(Debug, Clone)]
pub struct StepFrames {
    /// Un-jittered frames (the losses).
    pub color: Vec<Tensor<4>>,
    /// Jittered frames (the networks' inputs).
    pub color_aug: Vec<Tensor<4>>,
}

/// The depth net's predictions at one output scale.
#[derive(Debug, Clone)]
pub struct ScaleOutputs {
    /// Depth `[B, 1, H, W]` (full resolution) of frames -1, 0, +1: the target's always, the
    /// sources' when the plan needs source depth at this step.
    pub depth: [Option<Tensor<4>>; 3],
    /// The target's disparity-like map at the native scale (the smoothness term):
    /// the sigmoid for (scaled) disparity, `1 / depth` for softplus.
    pub disparity: Tensor<4>,
    /// The target's uncertainty sigmoid `[B, 1, H, W]`, upsampled (uncertainty rows).
    pub sigma: Option<Tensor<4>>,
}

/// The pose net's brightness pair for one source.
#[derive(Debug, Clone)]
pub struct BrightnessPair {
    /// As predicted, in temporal order (the regulariser): `[B, 1]` each.
    pub predicted: Brightness,
    /// As applied to the warped source `I_f -> a I_f + b`, `[B, 1, 1, 1]` each: the
    /// prediction for source +1, its inverse for source -1.
    pub applied: (Tensor<4>, Tensor<4>),
}

impl BrightnessPair {
    /// The pair of the source before the target (`preceding`: frame -1) or after it, from
    /// the pose net's prediction in temporal order: for frame -1 the inverse of
    /// `I' = a I + b` is applied ([`invert_brightness`]), for +1 the prediction itself.
    pub fn for_source(predicted: Brightness, preceding: bool) -> BrightnessPair {
        let b = predicted.a.dims()[0];
        let (a, offset) = if preceding {
            invert_brightness(predicted.a.clone(), predicted.b.clone())
        } else {
            (predicted.a.clone(), predicted.b.clone())
        };
        BrightnessPair {
            predicted,
            applied: (a.reshape([b, 1, 1, 1]), offset.reshape([b, 1, 1, 1])),
        }
    }
}

/// One source frame's predictions relative to the target.
#[derive(Debug, Clone)]
pub struct SourceOutputs {
    /// Target-to-source transform `[B, 4, 4]`.
    pub transform: Tensor<3>,
    /// Brightness rows.
    pub brightness: Option<BrightnessPair>,
}

/// Every prediction of one step that the loss reads.
#[derive(Debug, Clone)]
pub struct StepOutputs {
    /// Per output scale, finest first.
    pub scales: Vec<ScaleOutputs>,
    /// Sources -1 and +1.
    pub sources: [SourceOutputs; 2],
    /// The motion net's residual translation field times the ramp factor, `[2B, 3, H, W]`
    /// (source -1's batch first); `None` before the ramp starts and without a motion map.
    pub motion: Option<Tensor<4>>,
}

/// Exact ground truth put in place of a network's prediction: a diagnostic on the synthetic
/// data (does one half of the model learn when the other half is exact?). Built by
/// [`crate::train::oracle::GroundTruth`]; never used by `reproduce`.
#[derive(Debug, Clone, Default)]
pub struct Oracle {
    /// Target-to-source transforms of sources -1 and +1, `[B, 4, 4]` each, used instead of
    /// the pose net's (whose brightness is kept; without a brightness head the pose net is not
    /// run, and a model/plan mismatch of that head is then not checked).
    pub poses: Option<[Tensor<3>; 2]>,
    /// Target depth `[B, 1, H, W]`, used for warping at every scale (and as the motion net's
    /// input) instead of the depth net's; smoothness and the other regularisers still see the
    /// network's output.
    pub depth: Option<Tensor<4>>,
}

/// The networks' predictions for `frames` at optimiser step `step`, with the parts of
/// `oracle` that are set replacing them.
///
/// # Errors
/// If the frames' shapes are not valid network inputs, or `model` lacks a head the plan needs
/// or has one it does not (a model built for another plan).
pub fn forward(
    model: &Model,
    plan: &LossPlan,
    frames: &StepFrames,
    step: u64,
    oracle: &Oracle,
) -> Result<StepOutputs> {
    let [b, _, h, w] = frames.color[1].dims();
    let predicted: Vec<usize> = if plan.needs_source_depth(step) { vec![0, 1, 2] } else { vec![1] };
    let mut scales = depth_outputs(model, plan, frames, &predicted, (h, w))?;
    if let Some(depth) = &oracle.depth {
        for scale in &mut scales {
            scale.depth[1] = Some(depth.clone());
        }
    }
    let wants_brightness = matches!(plan.brightness, BrightnessTerm::Affine { .. });
    let sources = match &oracle.poses {
        // The true motion replaces all the pose net gives, so it is not run: a forward whose
        // outputs no loss reads kept its autodiff graph alive, and the exact-pose oracle grew
        // by about 0.2 GB a step at the mini profile (docs/notes.md, session 25).
        Some(transforms) if !wants_brightness => {
            transforms.clone().map(|transform| SourceOutputs { transform, brightness: None })
        }
        Some(transforms) => {
            let mut sources = source_outputs(model, plan, frames, b)?;
            for (source, transform) in sources.iter_mut().zip(transforms) {
                source.transform = transform.clone();
            }
            sources
        }
        None => source_outputs(model, plan, frames, b)?,
    };
    let motion = motion_field(model, plan, frames, &scales[0], step)?;
    Ok(StepOutputs { scales, sources, motion })
}

fn mismatch(part: &str, plan_needs: bool) -> Error {
    let (expected, found) = if plan_needs { ("a", "none") } else { ("no", "one") };
    Error::invalid(
        "training step",
        format!("the loss plan needs {expected} {part}, the model has {found}"),
    )
}

/// The target's depth `[B, 1, H, W]` at full resolution, one map per scale, from the depth
/// net alone (the supervised oracle, [`crate::train::supervision`]).
///
/// # Errors
/// If the frames' shapes are not valid network inputs, or the model's uncertainty channel is
/// not the plan's.
pub fn target_depth(model: &Model, plan: &LossPlan, frames: &StepFrames) -> Result<Vec<Tensor<4>>> {
    let [_, _, h, w] = frames.color[1].dims();
    let scales = depth_outputs(model, plan, frames, &[1], (h, w))?;
    Ok(scales.into_iter().map(|s| s.depth[1].clone().expect("the target's depth")).collect())
}

/// The depth net's outputs per scale for the frames in `predicted`, from one pass on their
/// stacked batch (DIFFERENCE(source-depth-stacked-batch)); every scale's raw output is
/// upsampled to full resolution before it becomes depth
/// (DIFFERENCE(upsample-before-representation)).
fn depth_outputs(
    model: &Model,
    plan: &LossPlan,
    frames: &StepFrames,
    predicted: &[usize],
    (h, w): (usize, usize),
) -> Result<Vec<ScaleOutputs>> {
    let b = frames.color[1].dims()[0];
    let input = Tensor::cat(predicted.iter().map(|&f| frames.color_aug[f].clone()).collect(), 0);
    let out = model.depth(input)?;
    let wants_sigma = matches!(plan.uncertainty, UncertaintyTerm::On(_));
    if out.uncertainty.is_some() != wants_sigma {
        return Err(mismatch("uncertainty channel", wants_sigma));
    }
    let target_slot = predicted.iter().position(|&f| f == 1).expect("the target is predicted");
    let mut scales = Vec::with_capacity(plan.scales);
    for s in 0..plan.scales {
        let native = out.depth[s].clone();
        let up = upsample(native.clone(), h, w);
        let depth_all = representation_depth(&plan.representation, up);
        let mut depth: [Option<Tensor<4>>; 3] = [None, None, None];
        for (slot, &f) in predicted.iter().enumerate() {
            depth[f] = Some(depth_all.clone().narrow(0, slot * b, b));
        }
        let native_target = native.narrow(0, target_slot * b, b);
        let disparity = match plan.representation {
            DepthRepresentation::Softplus { .. } => {
                representation_depth(&plan.representation, native_target).recip()
            }
            DepthRepresentation::Disparity { .. } | DepthRepresentation::ScaledDisparity { .. } => {
                native_target
            }
        };
        let sigma = out
            .uncertainty
            .as_ref()
            .map(|u| upsample(u[s].clone().narrow(0, target_slot * b, b), h, w));
        scales.push(ScaleOutputs { depth, disparity, sigma });
    }
    Ok(scales)
}

/// Depth from the decoder's (upsampled) output under `representation`, within its clamp when
/// set (the sigmoid output of plain disparity is clamped to `[1/max, 1/min]` before `1/x`,
/// softplus depth after).
pub fn representation_depth(representation: &DepthRepresentation, output: Tensor<4>) -> Tensor<4> {
    match *representation {
        DepthRepresentation::ScaledDisparity { range } => {
            scaled_disparity_to_depth(output, range.min, range.max).1
        }
        DepthRepresentation::Disparity { clamp } => match clamp {
            Some(range) => disparity_to_depth(output.clamp(1.0 / range.max, 1.0 / range.min)),
            None => disparity_to_depth(output),
        },
        DepthRepresentation::Softplus { clamp } => match clamp {
            Some(range) => softplus_depth(output).clamp(range.min, range.max),
            None => softplus_depth(output),
        },
    }
}

/// Poses of sources -1 and +1 relative to the target, with the brightness pairs.
fn source_outputs(
    model: &Model,
    plan: &LossPlan,
    frames: &StepFrames,
    b: usize,
) -> Result<[SourceOutputs; 2]> {
    let wants_brightness = matches!(plan.brightness, BrightnessTerm::Affine { .. });
    let mut sources = Vec::with_capacity(2);
    for (first, second, invert) in [(0, 1, true), (1, 2, false)] {
        let out = model
            .pose
            .forward(frames.color_aug[first].clone(), frames.color_aug[second].clone())?;
        if out.brightness.is_some() != wants_brightness {
            return Err(mismatch("brightness head", wants_brightness));
        }
        let transform = transformation_from_parameters(
            out.axis_angle.reshape([b, 1, 3]),
            out.translation.reshape([b, 1, 3]),
            invert,
        );
        let brightness =
            out.brightness.map(|predicted| BrightnessPair::for_source(predicted, invert));
        sources.push(SourceOutputs { transform, brightness });
    }
    Ok(sources.try_into().expect("two sources"))
}

/// The motion net's residual field times the ramp factor (see [`StepOutputs::motion`]).
fn motion_field(
    model: &Model,
    plan: &LossPlan,
    frames: &StepFrames,
    finest: &ScaleOutputs,
    step: u64,
) -> Result<Option<Tensor<4>>> {
    let net = match (plan.motion, model.motion.as_ref()) {
        (MotionTerm::On(_), Some(net)) => net,
        (MotionTerm::Off, None) => return Ok(None),
        (MotionTerm::On(_), None) => return Err(mismatch("motion net", true)),
        (MotionTerm::Off, Some(_)) => return Err(mismatch("motion net", false)),
    };
    let ramp = plan.motion_ramp(step);
    if ramp <= 0.0 {
        return Ok(None);
    }
    let depth = |f: usize| finest.depth[f].clone().expect("source depth").detach();
    let out = net.forward(
        Tensor::cat(vec![frames.color_aug[1].clone(), frames.color_aug[1].clone()], 0),
        Tensor::cat(vec![depth(1), depth(1)], 0),
        Tensor::cat(vec![frames.color_aug[0].clone(), frames.color_aug[2].clone()], 0),
        Tensor::cat(vec![depth(0), depth(2)], 0),
    )?;
    Ok(Some(out.residual_translation.mul_scalar(ramp)))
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
