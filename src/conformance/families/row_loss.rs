//! Function `row_loss` of family `loss` (an addition to v1): a row's whole training loss given
//! the networks' maps, [`crate::train::loss::loss`] with every input given. The row's
//! switches are params; every term of the loss is an output. Another implementation can
//! verify its whole loss with it, not just the parts.
//!
//! Inputs (S scales, finest first; B batch; H x W the full resolution; sources in the order
//! -1, +1 wherever two are stacked):
//! ```text
//! frames        [3, B, 3, H, W]  frames -1, 0, +1 in [0, 1] (un-jittered)
//! depth         [S, B, H, W]     the target's depth per scale, upsampled to H x W, > 0
//! disparity_s   [B, 1, H/2^s, W/2^s]  the smoothness term's map at its native scale, > 0
//!                                (disparity_0 required; disparity_1.. for each further scale)
//! transform     [2, B, 4, 4]     target-to-source transforms T_f of sources -1 and +1
//! k             [B, 4, 4]        pinhole intrinsics (fx, 0, cx; 0, fy, cy); K^-1 analytic in f64
//! source_depth  [S, 2, B, H, W]  sources' depth per scale, > 0: required with depth
//!                                consistency or DW-SSIM, allowed with a motion map (the motion
//!                                net's input once its ramp has started); the variance term
//!                                covers every depth given at scale 0
//! sigma         [S, B, H, W]     the raw uncertainty sigmoid per scale (uncertainty on);
//!                                Sigma = sigma_scale * sigma + sigma_offset
//! tie_noise     [S, B, 2, H, W]  added as given (already scaled) to the identity errors of
//!                                sources -1, +1 (auto_mask true)
//! brightness_a, brightness_b [2, B, 1]  the pose net's predicted pair per source, in temporal
//!                                order; the warped source f becomes a'_f I_f + b'_f with
//!                                (a', b') the pair for +1 and the inverse (1/a, -b/a) for -1;
//!                                the penalty is on the predicted pair, a > 0
//! motion        [2, B, 3, H, W]  the residual translation field per source, ramp applied;
//!                                added to the transformed points of that source's warp
//! ```
//! The composition is `src/train/loss.rs`'s module doc. Details it fixes: the identity errors
//! (auto-mask) are of the un-warped sources without the brightness transform; with depth
//! consistency the scale's photometric term is `sum(r counted) / max(sum(counted), 1)` pooled
//! over the batch; the motion regularisers see both sources' fields stacked `[2B, 3, H, W]`
//! (source -1 first) in one mean, normalised by the background translation `T_f[0..3, 3]` of
//! the given transform, with cropped (not wrapped) smoothness.
//!
//! Outputs (scalars): `photometric`, `smoothness`, `total`, and, when switched on,
//! `brightness`, `variance`, `motion_sparsity`, `motion_smoothness`. An input the params do
//! not use is an error, as is a missing one they need.

use burn::tensor::{Tensor, TensorData};

use super::photometric::finite;
use super::{count, random_case};
use crate::conformance::args::CaseArgs;
use crate::conformance::format::Tolerance;
use crate::conformance::registry::{CaseSpec, FunctionSpec, Outputs, ParamDefault};
use crate::determinism::{SeedRng, standard_normal, uniform_vec};
use crate::error::{Error, Result};
use crate::host::HostTensor;
use crate::nn::pose::Brightness;
use crate::ops::photometric::{DEFAULT_ALPHA, WEIGHT_EPSILON, WEIGHTED_SSIM_C2};
use crate::train::axes::{self, ParamSource, plan_from_params};
use crate::train::loss::{LossInputs, kitti_camera, loss};
use crate::train::loss_constants::{
    MOTION_SMOOTHNESS_WEIGHT, MOTION_SPARSITY_WEIGHT, OCCLUDED_PENALTY,
};
use crate::train::plan::{
    AutoMasking, BrightnessTerm, LossConstants, LossPlan, MotionTerm, PhotometricTerm,
    UncertaintyTerm,
};
use crate::train::rows::find_rows;
use crate::train::step::{BrightnessPair, ScaleOutputs, SourceOutputs, StepFrames, StepOutputs};

/// The rows whose loss the golden cases pin: every switch of Tables 2 and 3 at least once.
pub const CASE_ROWS: [&str; 9] = ["S0", "S1", "S2", "R4", "L5", "M2", "M3", "D1", "C4"];

/// The std of the cases' tie noise: about a tenth of a typical photometric error, so that
/// adding it at another scale, to the other source or not at all changes the loss.
const CASE_TIE_NOISE_STD: f64 = 0.05;

/// The most scales a case may give (inputs `disparity_0` .. `disparity_3`).
const MAX_SCALES: usize = 4;
const DISPARITY: [&str; MAX_SCALES] = ["disparity_0", "disparity_1", "disparity_2", "disparity_3"];

/// The tolerance of every case: relative, since the terms span seven orders of magnitude
/// (the brightness penalty about 1e-7, the photometric term about 0.4) and an absolute part
/// would leave the small ones unchecked. A mean over thousands of warped pixels moves by
/// about 1e-6 relative with the reduction order (an independent float32 numpy implementation:
/// 3.9e-7); a pixel on the edge of a discrete choice (a minimum, the auto-mask, the
/// depth-consistency mask) would move it by more, which random inputs make unlikely.
pub const ROW_LOSS_TOLERANCE: Tolerance = Tolerance { abs: 1e-12, rel: 1e-4 };

/// The registration of `row_loss`.
pub fn function() -> FunctionSpec {
    FunctionSpec {
        id: "row_loss",
        family: "loss",
        inputs: &["frames", "depth", "disparity_0", "transform", "k"],
        optional_inputs: &[
            "disparity_1",
            "disparity_2",
            "disparity_3",
            "source_depth",
            "sigma",
            "tie_noise",
            "brightness_a",
            "brightness_b",
            "motion",
        ],
        params: &[
            ("photometric", ParamDefault::Choice(&["ssim_l1", "dw_ssim"])),
            ("ssim_weight", ParamDefault::Number(DEFAULT_ALPHA)),
            ("c2", ParamDefault::Number(WEIGHTED_SSIM_C2)),
            ("weight_epsilon", ParamDefault::Number(WEIGHT_EPSILON)),
            (
                "occlusion",
                ParamDefault::Choice(&["min_reprojection", "average", "depth_consistency", "both"]),
            ),
            ("penalty", ParamDefault::Number(OCCLUDED_PENALTY)),
            ("auto_mask", ParamDefault::Bool(true)),
            ("brightness", ParamDefault::Choice(&["off", "affine"])),
            ("brightness_weight", ParamDefault::Number(1e-2)),
            ("uncertainty", ParamDefault::Choice(&["off", "on"])),
            ("sigma_scale", ParamDefault::Number(10.0)),
            ("sigma_offset", ParamDefault::Number(0.1)),
            ("motion", ParamDefault::Choice(&["off", "on"])),
            ("motion_sparsity_weight", ParamDefault::Number(MOTION_SPARSITY_WEIGHT)),
            ("motion_smoothness_weight", ParamDefault::Number(MOTION_SMOOTHNESS_WEIGHT)),
            ("smoothness_weight", ParamDefault::Number(1e-3)),
            ("variance", ParamDefault::Choice(&["off", "on"])),
            ("variance_weight", ParamDefault::Number(1e-6)),
            ("align_corners", ParamDefault::Bool(true)),
        ],
        outputs: &["photometric", "smoothness", "total"],
        tolerance: ROW_LOSS_TOLERANCE,
        run: run_row_loss,
        cases: cases_row_loss,
    }
}

/// The plan the params describe. The representation and the motion window are not the
/// loss's (the depth is given; the motion field is given with its ramp applied).
fn plan(args: &CaseArgs<'_>, scales: usize) -> Result<LossPlan> {
    plan_from_params(args, scales)
}

impl ParamSource for CaseArgs<'_> {
    fn choice(&self, name: &str) -> Result<&str> {
        CaseArgs::choice(self, name)
    }

    fn number(&self, name: &str) -> Result<f64> {
        CaseArgs::number(self, name)
    }

    fn flag(&self, name: &str) -> Result<bool> {
        CaseArgs::flag(self, name)
    }

    fn refuse(&self, message: String) -> Error {
        self.error(message)
    }
}

/// Fails unless input `name` is given exactly when `needed` (`why` names the switch).
fn given_iff(args: &CaseArgs<'_>, name: &str, needed: bool, why: &str) -> Result<()> {
    match (args.optional(name).is_some(), needed) {
        (false, true) => Err(args.error(format!("missing field `inputs.{name}` ({why})"))),
        (true, false) => Err(args.error(format!(
            "unexpected field `inputs.{name}`: these params do not use it ({why} is off)"
        ))),
        _ => Ok(()),
    }
}

/// Fails unless every element of `values` (of input `name`) is `> 0` (NaN fails too).
fn positive(args: &CaseArgs<'_>, name: &str, values: &[f32]) -> Result<()> {
    match values.iter().enumerate().find(|(_, v)| v.is_nan() || **v <= 0.0) {
        Some((index, value)) => Err(args.error(format!(
            "field `inputs.{name}.data[{index}]`: the contract requires {name} > 0, found {value}"
        ))),
        None => Ok(()),
    }
}

/// Slice `i` of a host tensor along its first axis, as a tensor of `shape`.
fn part<const D: usize>(
    args: &CaseArgs<'_>,
    name: &str,
    i: usize,
    shape: [usize; D],
) -> Result<Tensor<D>> {
    let host = args.host(name)?;
    let n = count(&shape);
    let data = host.data[i * n..(i + 1) * n].to_vec();
    Ok(Tensor::from_data(TensorData::new(data, shape), args.device()))
}

/// `K` and the analytic `K^-1` (in f64, cast once, as [`crate::ops::geometry::kitti_intrinsics`]) of each batch
/// element, checked to be a pinhole matrix with positive focal lengths.
fn camera(args: &CaseArgs<'_>, b: usize) -> Result<(Tensor<3>, Tensor<3>)> {
    let k = args.host("k")?;
    let mut inv = Vec::with_capacity(16 * b);
    for (i, m) in k.data.chunks(16).enumerate() {
        let zero = [1, 3, 4, 7, 8, 9, 11, 12, 13, 14];
        let pinhole = zero.iter().all(|&j| m[j] == 0.0) && m[10] == 1.0 && m[15] == 1.0;
        if !(pinhole && m[0] > 0.0 && m[5] > 0.0 && m.iter().all(|v| v.is_finite())) {
            return Err(args.error(format!(
                "field `inputs.k`: expected batch element {i} to be a pinhole matrix \
                 [[fx, 0, cx, 0], [0, fy, cy, 0], [0, 0, 1, 0], [0, 0, 0, 1]] with fx, fy > 0, \
                 found {m:?}"
            )));
        }
        let (fx, fy, cx, cy) = (m[0] as f64, m[5] as f64, m[2] as f64, m[6] as f64);
        let row = [1.0 / fx, 0.0, -cx / fx, 0.0, 0.0, 1.0 / fy, -cy / fy, 0.0];
        inv.extend(row.iter().map(|v| *v as f32));
        inv.extend([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    }
    let device = args.device();
    let tensor = |data: Vec<f32>| Tensor::<3>::from_data(TensorData::new(data, [b, 4, 4]), device);
    Ok((tensor(k.data.clone()), tensor(inv)))
}

fn run_row_loss(args: &CaseArgs<'_>) -> Result<Outputs> {
    let frames_shape = args.shaped("frames", &[Some(3), None, Some(3), None, None])?;
    let (b, h, w) = (frames_shape[1], frames_shape[3], frames_shape[4]);
    if h < 2 || w < 2 {
        return Err(args.error(format!(
            "field `inputs.frames.shape`: expected H, W >= 2 (reflection padding of 1), found {frames_shape:?}"
        )));
    }
    let scales = args.shaped("depth", &[None, Some(b), Some(h), Some(w)])?[0];
    if scales > MAX_SCALES {
        return Err(args.error(format!(
            "field `inputs.depth.shape`: expected at most {MAX_SCALES} scales, found {scales}"
        )));
    }
    positive(args, "depth", &args.host("depth")?.data)?;
    for (s, name) in DISPARITY.iter().enumerate() {
        given_iff(args, name, s < scales, "a scale of `depth`")?;
        if s < scales {
            let (hs, ws) = (h >> s, w >> s);
            if hs < 2 || ws < 2 {
                return Err(args.error(format!(
                    "inputs: scale {s} of a {h}x{w} image is {hs}x{ws}; the smoothness term needs at least 2x2"
                )));
            }
            args.shaped(name, &[Some(b), Some(1), Some(hs), Some(ws)])?;
            positive(args, name, &args.host(name)?.data)?;
        }
    }
    args.shaped("transform", &[Some(2), Some(b), Some(4), Some(4)])?;
    args.shaped("k", &[Some(b), Some(4), Some(4)])?;
    let plan = plan(args, scales)?;

    let source_depth = plan.occlusion.uses_depth_consistency()
        || matches!(plan.photometric, PhotometricTerm::DepthWeightedSsim { .. });
    let motion = matches!(plan.motion, MotionTerm::On(_));
    // With a motion map the step has the sources' depth (the motion net's input) once the
    // ramp has started, and the variance term then covers it: allowed, not required.
    let source_depth = source_depth || (motion && args.optional("source_depth").is_some());
    given_iff(args, "source_depth", source_depth, "depth consistency, dw_ssim or motion")?;
    let sigma = matches!(plan.uncertainty, UncertaintyTerm::On(_));
    given_iff(args, "sigma", sigma, "uncertainty")?;
    let auto_mask = matches!(plan.auto_mask, AutoMasking::On { .. });
    given_iff(args, "tie_noise", auto_mask, "auto_mask")?;
    let brightness = matches!(plan.brightness, BrightnessTerm::Affine { .. });
    given_iff(args, "brightness_a", brightness, "brightness")?;
    given_iff(args, "brightness_b", brightness, "brightness")?;
    given_iff(args, "motion", motion, "motion")?;
    if source_depth {
        args.shaped("source_depth", &[Some(scales), Some(2), Some(b), Some(h), Some(w)])?;
        positive(args, "source_depth", &args.host("source_depth")?.data)?;
    }
    if let UncertaintyTerm::On(form) = plan.uncertainty {
        args.shaped("sigma", &[Some(scales), Some(b), Some(h), Some(w)])?;
        let applied: Vec<f32> = args
            .host("sigma")?
            .data
            .iter()
            .map(|s| (form.scale * *s as f64 + form.offset) as f32)
            .collect();
        positive(args, "sigma_scale * sigma + sigma_offset (of sigma)", &applied)?;
    }
    if auto_mask {
        args.shaped("tie_noise", &[Some(scales), Some(b), Some(2), Some(h), Some(w)])?;
    }
    if brightness {
        args.shaped("brightness_a", &[Some(2), Some(b), Some(1)])?;
        args.same_shape("brightness_a", "brightness_b")?;
        positive(args, "brightness_a", &args.host("brightness_a")?.data)?;
    }
    if motion {
        args.shaped("motion", &[Some(2), Some(b), Some(3), Some(h), Some(w)])?;
    }

    let frame = |f: usize| part::<4>(args, "frames", f, [b, 3, h, w]);
    let color = vec![frame(0)?, frame(1)?, frame(2)?];
    let frames = StepFrames { color: color.clone(), color_aug: color };
    let map = |name: &str, i: usize| part::<4>(args, name, i, [b, 1, h, w]);
    let mut outputs_scales = Vec::with_capacity(scales);
    for (s, disparity) in DISPARITY.iter().enumerate().take(scales) {
        let source = |j: usize| -> Result<Option<Tensor<4>>> {
            Ok(if source_depth { Some(map("source_depth", s * 2 + j)?) } else { None })
        };
        outputs_scales.push(ScaleOutputs {
            depth: [source(0)?, Some(map("depth", s)?), source(1)?],
            disparity: args.tensor::<4>(disparity)?,
            sigma: if sigma { Some(map("sigma", s)?) } else { None },
        });
    }
    let source = |j: usize| -> Result<SourceOutputs> {
        let transform = part::<3>(args, "transform", j, [b, 4, 4])?;
        let brightness = if brightness {
            let a = part::<2>(args, "brightness_a", j, [b, 1])?;
            let offset = part::<2>(args, "brightness_b", j, [b, 1])?;
            Some(BrightnessPair::for_source(Brightness { a, b: offset }, j == 0))
        } else {
            None
        };
        Ok(SourceOutputs { transform, brightness })
    };
    let outputs = StepOutputs {
        scales: outputs_scales,
        sources: [source(0)?, source(1)?],
        motion: if motion {
            Some(args.tensor::<5>("motion")?.reshape([2 * b, 3, h, w]))
        } else {
            None
        },
    };
    let (k, inv_k) = camera(args, b)?;
    let tie_noise = if auto_mask {
        (0..scales).map(|s| part::<4>(args, "tie_noise", s, [b, 2, h, w])).collect::<Result<_>>()?
    } else {
        Vec::new()
    };
    let inputs = LossInputs { k, inv_k, tie_noise };
    // Step 1: the motion field is given with its ramp applied, so no step decides its use.
    let terms = loss(&plan, &outputs, &frames, &inputs, 1)?;
    let total = terms.total();
    let mut out = Outputs::new();
    for (name, value) in terms.named() {
        out.insert(name.to_string(), finite(args, name, HostTensor::scalar_from_tensor(value))?);
    }
    out.insert("total".into(), finite(args, "total", HostTensor::scalar_from_tensor(total))?);
    Ok(out)
}

/// The params of `plan` as the cases write them (every param, defaults included, so a case
/// file states the row's whole loss).
fn plan_params(case: CaseSpec, plan: &LossPlan) -> CaseSpec {
    axes::plan_params(plan).into_iter().fold(case, |case, (name, value)| match value {
        axes::ParamValue::Choice(choice) => case.choice(name, choice),
        axes::ParamValue::Number(number) => case.number(name, number),
        axes::ParamValue::Flag(flag) => case.flag(name, flag),
    })
}

/// The case of the maps of one training step: `outputs` and `frames` as the loss reads
/// them, the camera and tie noise of `inputs`, and `plan`'s switches as params. With it, a
/// test checks that `row_loss` on the case gives what [`loss`] gives on the maps.
pub fn case_of(
    name: &str,
    plan: &LossPlan,
    outputs: &StepOutputs,
    frames: &StepFrames,
    inputs: &LossInputs,
) -> CaseSpec {
    let host = |t: &Tensor<4>| HostTensor::from_tensor(t.clone());
    let stack = |parts: Vec<HostTensor>| {
        let mut shape = vec![parts.len()];
        shape.extend(&parts[0].shape);
        HostTensor::new(shape, parts.into_iter().flat_map(|p| p.data).collect())
    };
    // [B, 1, H, W] maps stacked as [.., B, H, W].
    let squeeze = |t: HostTensor| {
        let s = &t.shape;
        HostTensor::new(vec![s[0], s[2], s[3]], t.data)
    };
    let mut case = CaseSpec::new(name);
    let put = |mut case: CaseSpec, input: &str, tensor: HostTensor| {
        case.inputs.insert(input.to_string(), tensor);
        case
    };
    case = put(case, "frames", stack(frames.color.iter().map(host).collect()));
    let target = |s: &ScaleOutputs| squeeze(host(s.depth[1].as_ref().expect("target depth")));
    case = put(case, "depth", stack(outputs.scales.iter().map(target).collect()));
    for (s, scale) in outputs.scales.iter().enumerate() {
        case = put(case, DISPARITY[s], host(&scale.disparity));
    }
    let transforms = outputs.sources.iter().map(|p| HostTensor::from_tensor(p.transform.clone()));
    case = put(case, "transform", stack(transforms.collect()));
    case = put(case, "k", HostTensor::from_tensor(inputs.k.clone()));
    if outputs.scales[0].depth[0].is_some() {
        let sources = |s: &ScaleOutputs| {
            stack(
                [0, 2].iter().map(|&f| squeeze(host(s.depth[f].as_ref().expect("both")))).collect(),
            )
        };
        case = put(case, "source_depth", stack(outputs.scales.iter().map(sources).collect()));
    }
    if outputs.scales[0].sigma.is_some() {
        let sigma = |s: &ScaleOutputs| squeeze(host(s.sigma.as_ref().expect("every scale")));
        case = put(case, "sigma", stack(outputs.scales.iter().map(sigma).collect()));
    }
    if !inputs.tie_noise.is_empty() {
        case = put(case, "tie_noise", stack(inputs.tie_noise.iter().map(host).collect()));
    }
    if outputs.sources[0].brightness.is_some() {
        let pair = |j: usize| outputs.sources[j].brightness.as_ref().expect("both sources");
        let a = (0..2).map(|j| HostTensor::from_tensor(pair(j).predicted.a.clone())).collect();
        let b = (0..2).map(|j| HostTensor::from_tensor(pair(j).predicted.b.clone())).collect();
        case = put(case, "brightness_a", stack(a));
        case = put(case, "brightness_b", stack(b));
    }
    if let Some(motion) = &outputs.motion {
        let [n, c, h, w] = motion.dims();
        let data = HostTensor::from_tensor(motion.clone()).data;
        case = put(case, "motion", HostTensor::new(vec![2, n / 2, c, h, w], data));
    }
    plan_params(case, plan)
}

/// A target-to-source transform: a rotation of `angle` about the camera's y axis and a
/// translation, row-major 4x4.
fn transform(angle: f32, t: [f32; 3]) -> [f32; 16] {
    let (s, c) = angle.sin_cos();
    [c, 0.0, s, t[0], 0.0, 1.0, 0.0, t[1], -s, 0.0, c, t[2], 0.0, 0.0, 0.0, 1.0]
}

/// One case of `row`: random maps in the ranges training produces, at B = 2, 16 x 16, four
/// scales (the smallest 2 x 2), as at a step after the motion map's ramp (motion rows get
/// their sources' depth, as the motion net needs it).
fn row_case(row: &str) -> CaseSpec {
    let (b, h, w) = (2usize, 16usize, 16usize);
    let settings = &find_rows(&[row.to_string()]).expect("a row of the tables")[0].settings;
    let plan = axes::resolve_plan(settings, LossConstants::paper((0, 1)));
    let (name, mut rng) = random_case("row_loss", &format!("{row}-b{b}h{h}w{w}"));
    let rng = &mut rng;
    let device = crate::backend::default_device();
    let tensor = |data: Vec<f32>, shape: [usize; 4]| {
        Tensor::<4>::from_data(TensorData::new(data, shape), &device)
    };
    let n = b * h * w;
    let color: Vec<Tensor<4>> =
        (0..3).map(|_| tensor(uniform_vec(rng, 3 * n, 0.0, 1.0), [b, 3, h, w])).collect();
    let frames = StepFrames { color: color.clone(), color_aug: color };
    let mut scales: Vec<ScaleOutputs> = (0..plan.scales)
        .map(|s| ScaleOutputs {
            depth: [None, Some(tensor(uniform_vec(rng, n, 2.0, 20.0), [b, 1, h, w])), None],
            disparity: tensor(
                uniform_vec(rng, b * (h >> s) * (w >> s), 0.05, 1.0),
                [b, 1, h >> s, w >> s],
            ),
            sigma: None,
        })
        .collect();
    let mut transforms = Vec::new();
    for direction in [-1.0f32, 1.0] {
        let mut data = Vec::new();
        for _ in 0..b {
            let jitter = uniform_vec(rng, 4, -1.0, 1.0);
            let angle = 0.02 * jitter[0] * direction;
            let forward = -(0.3 + 0.05 * jitter[1]) * direction;
            data.extend(transform(angle, [0.03 * jitter[2], 0.01 * jitter[3], forward]));
        }
        transforms.push(Tensor::<3>::from_data(TensorData::new(data, [b, 4, 4]), &device));
    }
    if plan.needs_source_depth(1) {
        for scale in &mut scales {
            for f in [0, 2] {
                scale.depth[f] = Some(tensor(uniform_vec(rng, n, 2.0, 20.0), [b, 1, h, w]));
            }
        }
    }
    if let UncertaintyTerm::On(_) = plan.uncertainty {
        for scale in &mut scales {
            scale.sigma = Some(tensor(uniform_vec(rng, n, 0.01, 0.99), [b, 1, h, w]));
        }
    }
    // Noise of std CASE_TIE_NOISE_STD, not training's 1e-5: at 1e-5 it decides only exact
    // ties, which random images do not have, so the case would not pin how it is added.
    let tie_noise = match plan.auto_mask {
        AutoMasking::On { .. } => (0..plan.scales)
            .map(|_| tensor(normal_vec(rng, 2 * n, CASE_TIE_NOISE_STD), [b, 2, h, w]))
            .collect(),
        AutoMasking::Off => Vec::new(),
    };
    let mut brightness = [None, None];
    if let BrightnessTerm::Affine { .. } = plan.brightness {
        // Wider than the pose net's first steps give (a = exp(0.01 x), b = 0.01 tanh x), so
        // that the penalty on the predicted pair differs clearly from one on the applied pair.
        let a = uniform_vec(rng, 2 * b, 0.5, 1.5);
        let offset = uniform_vec(rng, 2 * b, -0.3, 0.3);
        for (j, pair) in brightness.iter_mut().enumerate() {
            let part = |v: &[f32]| {
                Tensor::<2>::from_data(
                    TensorData::new(v[j * b..(j + 1) * b].to_vec(), [b, 1]),
                    &device,
                )
            };
            let predicted = Brightness { a: part(&a), b: part(&offset) };
            *pair = Some(BrightnessPair::for_source(predicted, j == 0));
        }
    }
    let motion = match plan.motion {
        MotionTerm::On(_) => Some(tensor(uniform_vec(rng, 6 * n, -0.05, 0.05), [2 * b, 3, h, w])),
        MotionTerm::Off => None,
    };
    let [first, second] = transforms.try_into().expect("two sources");
    let [bright_first, bright_second] = brightness;
    let outputs = StepOutputs {
        scales,
        sources: [
            SourceOutputs { transform: first, brightness: bright_first },
            SourceOutputs { transform: second, brightness: bright_second },
        ],
        motion,
    };
    let (k, inv_k) = kitti_camera(b, w, h, &device);
    let inputs = LossInputs { k, inv_k, tie_noise };
    case_of(&name, &plan, &outputs, &frames, &inputs)
}

/// `count` draws of `std * N(0, 1)`.
fn normal_vec(rng: &mut SeedRng, count: usize, std: f64) -> Vec<f32> {
    (0..count).map(|_| (std * standard_normal(rng)) as f32).collect()
}

fn cases_row_loss() -> Vec<CaseSpec> {
    CASE_ROWS.iter().map(|row| row_case(row)).collect()
}
