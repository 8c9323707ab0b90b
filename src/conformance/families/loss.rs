//! Family `loss`: the pieces the training loss composes (an addition to v1): the inverted
//! brightness pair and its regulariser, the photometric error with the depth-error weighted
//! SSIM, the per-pixel reductions over sources under the depth-consistency mask, the motion
//! field's normalisation and the projection validity mask; and the whole loss of a row given
//! its maps (`row_loss`, in its own file).
//!
//! Edge cases use values that are exact in float32 (0.25, 0.5, 10.25, ...) wherever the
//! known answer would otherwise hinge on rounding.

use super::masks::{EXACT, ROUNDED};
use super::photometric::{ELEMENTWISE_TOLERANCE, SSIM_TOLERANCE, finite, min_spatial};
use super::{case_rng, count, outputs, random_case};
use crate::conformance::args::CaseArgs;
use crate::conformance::registry::{CaseSpec, FunctionSpec, Outputs, ParamDefault};
use crate::determinism::{SeedRng, uniform_f32, uniform_vec};
use crate::error::Result;
use crate::host::HostTensor;
use crate::ops::geometry::projection_validity;
use crate::ops::illumination::{brightness_regularizer, dw_photometric_error, invert_brightness};
use crate::ops::masks::normalize_motion_field;
use crate::ops::photometric::{DEFAULT_ALPHA, WEIGHT_EPSILON, WEIGHTED_SSIM_C2};
use crate::ops::sources::{consistency_masked_mean, penalized_min_reprojection};

const FAMILY: &str = "loss";
const ANY4: [Option<usize>; 4] = [None, None, None, None];
const PAIR: [Option<usize>; 2] = [None, Some(1)];
/// The default penalty of `penalized_min_reprojection`: the training's (`OCCLUDED_PENALTY`
/// in `src/train/config.rs`, checked equal by a test), larger than any photometric error of
/// images in [0, 1].
pub const DEFAULT_PENALTY: f64 = 10.0;

/// The functions of this family.
pub fn functions() -> Vec<FunctionSpec> {
    vec![
        FunctionSpec {
            id: "invert_brightness",
            family: FAMILY,
            inputs: &["a", "b"],
            optional_inputs: &[],
            params: &[],
            outputs: &["inv_a", "inv_b"],
            tolerance: ELEMENTWISE_TOLERANCE,
            run: run_invert_brightness,
            cases: cases_invert_brightness,
        },
        FunctionSpec {
            id: "brightness_regularizer",
            family: FAMILY,
            inputs: &["a", "b"],
            optional_inputs: &[],
            params: &[],
            outputs: &["loss"],
            tolerance: ROUNDED,
            run: run_brightness_regularizer,
            cases: cases_brightness_regularizer,
        },
        FunctionSpec {
            id: "dw_photometric_error",
            family: FAMILY,
            inputs: &["warped", "target", "weight"],
            optional_inputs: &[],
            params: &[
                ("c2", ParamDefault::Number(WEIGHTED_SSIM_C2)),
                ("weight_epsilon", ParamDefault::Number(WEIGHT_EPSILON)),
                ("ssim_weight", ParamDefault::Number(DEFAULT_ALPHA)),
            ],
            outputs: &["out"],
            tolerance: SSIM_TOLERANCE,
            run: run_dw_photometric_error,
            cases: cases_dw_photometric_error,
        },
        FunctionSpec {
            id: "consistency_masked_mean",
            family: FAMILY,
            inputs: &["errors", "mask"],
            optional_inputs: &[],
            params: &[],
            outputs: &["mean", "counted"],
            tolerance: ROUNDED,
            run: run_consistency_masked_mean,
            cases: cases_consistency_masked_mean,
        },
        FunctionSpec {
            id: "penalized_min_reprojection",
            family: FAMILY,
            inputs: &["errors", "mask"],
            optional_inputs: &[],
            params: &[("penalty", ParamDefault::Number(DEFAULT_PENALTY))],
            outputs: &["min", "counted"],
            // A selection after one f32 addition of 0 or the penalty, as `auto_mask`.
            tolerance: EXACT,
            run: run_penalized_min,
            cases: cases_penalized_min,
        },
        FunctionSpec {
            id: "normalize_motion_field",
            family: FAMILY,
            inputs: &["residual", "background"],
            optional_inputs: &[],
            params: &[],
            outputs: &["out"],
            tolerance: ROUNDED,
            run: run_normalize_motion_field,
            cases: cases_normalize_motion_field,
        },
        FunctionSpec {
            id: "projection_validity",
            family: FAMILY,
            inputs: &["grid", "z"],
            optional_inputs: &[],
            params: &[],
            outputs: &["valid"],
            tolerance: EXACT,
            run: run_projection_validity,
            cases: cases_projection_validity,
        },
        super::row_loss::function(),
    ]
}

/// Fails unless every element of input `name` is `> 0` (NaN fails too).
fn positive(args: &CaseArgs<'_>, name: &str) -> Result<()> {
    match args.host(name)?.data.iter().enumerate().find(|(_, v)| v.is_nan() || **v <= 0.0) {
        Some((index, value)) => Err(args.error(format!(
            "field `inputs.{name}.data[{index}]`: the contract requires {name} > 0, found {value}"
        ))),
        None => Ok(()),
    }
}

/// The `[B,1]` brightness pair, checked.
fn brightness_pair(args: &CaseArgs<'_>) -> Result<()> {
    args.shaped("a", &PAIR)?;
    args.same_shape("a", "b")
}

/// The `[B,S,H,W]` errors and their 0/1 mask, checked.
fn errors_and_mask(args: &CaseArgs<'_>) -> Result<()> {
    args.shaped("errors", &ANY4)?;
    args.same_shape("errors", "mask")?;
    args.binary_mask("mask")
}

fn run_invert_brightness(args: &CaseArgs<'_>) -> Result<Outputs> {
    brightness_pair(args)?;
    positive(args, "a")?;
    let (inv_a, inv_b) = invert_brightness::<2>(args.tensor("a")?, args.tensor("b")?);
    Ok(outputs([
        ("inv_a", finite(args, "inv_a", HostTensor::from_tensor(inv_a))?),
        ("inv_b", finite(args, "inv_b", HostTensor::from_tensor(inv_b))?),
    ]))
}

fn run_brightness_regularizer(args: &CaseArgs<'_>) -> Result<Outputs> {
    brightness_pair(args)?;
    let loss = brightness_regularizer(args.tensor("a")?, args.tensor("b")?);
    Ok(outputs([("loss", finite(args, "loss", HostTensor::scalar_from_tensor(loss))?)]))
}

fn run_dw_photometric_error(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("warped", &ANY4)?;
    args.same_shape("warped", "target")?;
    args.shaped("weight", &[Some(shape[0]), Some(1), Some(shape[2]), Some(shape[3])])?;
    min_spatial(args, "warped", &shape, 2, "reflection padding of 1")?;
    let (c2, weight_epsilon) = (args.number("c2")?, args.number("weight_epsilon")?);
    if !(c2 > 0.0 && weight_epsilon > 0.0) {
        return Err(args.error(format!(
            "params: expected c2 > 0 and weight_epsilon > 0, found {c2} and {weight_epsilon}"
        )));
    }
    let ssim_weight = args.number("ssim_weight")?;
    if !(0.0..=1.0).contains(&ssim_weight) {
        return Err(args.error(format!(
            "field `params.ssim_weight`: expected 0 <= ssim_weight <= 1, found {ssim_weight}"
        )));
    }
    if let Some((index, value)) =
        args.host("weight")?.data.iter().enumerate().find(|(_, v)| **v < 0.0)
    {
        return Err(args.error(format!(
            "field `inputs.weight.data[{index}]`: the contract requires weight >= 0, found {value}"
        )));
    }
    let out = dw_photometric_error(
        args.tensor("warped")?,
        args.tensor("target")?,
        args.tensor("weight")?,
        c2,
        weight_epsilon,
        ssim_weight,
    );
    Ok(outputs([("out", finite(args, "out", HostTensor::from_tensor(out))?)]))
}

fn run_consistency_masked_mean(args: &CaseArgs<'_>) -> Result<Outputs> {
    errors_and_mask(args)?;
    let (mean, counted) = consistency_masked_mean(args.tensor("errors")?, args.tensor("mask")?);
    Ok(outputs([
        ("mean", finite(args, "mean", HostTensor::from_tensor(mean))?),
        ("counted", HostTensor::from_tensor(counted)),
    ]))
}

fn run_penalized_min(args: &CaseArgs<'_>) -> Result<Outputs> {
    errors_and_mask(args)?;
    let penalty = args.number("penalty")?;
    if penalty < 0.0 {
        return Err(
            args.error(format!("field `params.penalty`: expected penalty >= 0, found {penalty}"))
        );
    }
    let (min, counted, _) =
        penalized_min_reprojection(args.tensor("errors")?, args.tensor("mask")?, penalty);
    Ok(outputs([
        ("min", finite(args, "min", HostTensor::from_tensor(min))?),
        ("counted", HostTensor::from_tensor(counted)),
    ]))
}

fn run_normalize_motion_field(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("residual", &[None, Some(3), None, None])?;
    args.shaped("background", &[Some(shape[0]), Some(3), Some(1), Some(1)])?;
    let out = normalize_motion_field(args.tensor("residual")?, args.tensor("background")?);
    Ok(outputs([("out", finite(args, "out", HostTensor::from_tensor(out))?)]))
}

fn run_projection_validity(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("grid", &[None, None, None, Some(2)])?;
    args.shaped("z", &[Some(shape[0]), Some(1), Some(shape[1]), Some(shape[2])])?;
    let valid = projection_validity(args.tensor("grid")?, args.tensor("z")?);
    Ok(outputs([("valid", HostTensor::from_tensor(valid.float()))]))
}

/// `n` draws of a 0/1 mask, 1 with probability `keep`.
fn random_mask(rng: &mut SeedRng, n: usize, keep: f32) -> Vec<f32> {
    (0..n).map(|_| if uniform_f32(rng) < keep { 1.0 } else { 0.0 }).collect()
}

fn cases_invert_brightness() -> Vec<CaseSpec> {
    let (name, mut rng) = random_case("invert_brightness", "b4");
    // The pose net's ranges: a = exp(0.01 x) near 1, b = 0.01 tanh(x) near 0, widened.
    let a = uniform_vec(&mut rng, 4, 0.5, 1.5);
    let b = uniform_vec(&mut rng, 4, -0.2, 0.2);
    vec![
        CaseSpec::new(name).input("a", vec![4, 1], a).input("b", vec![4, 1], b),
        // The identity transform inverts to itself: (1, 0) -> (1, -0).
        CaseSpec::new("edge-identity").input("a", vec![2, 1], vec![1.0; 2]).input(
            "b",
            vec![2, 1],
            vec![0.0; 2],
        ),
        // Inverses exact in float32: (2, 1) -> (0.5, -0.5), (0.25, -0.5) -> (4, 2),
        // (0.5, 0.25) -> (2, -0.5).
        CaseSpec::new("edge-exact-inverses").input("a", vec![3, 1], vec![2.0, 0.25, 0.5]).input(
            "b",
            vec![3, 1],
            vec![1.0, -0.5, 0.25],
        ),
        // A gain far from 1 in both directions: (1e-3, 1e-3) -> (1000, -1),
        // (100, -2) -> (0.01, 0.02).
        CaseSpec::new("edge-extreme-gains").input("a", vec![2, 1], vec![1e-3, 100.0]).input(
            "b",
            vec![2, 1],
            vec![1e-3, -2.0],
        ),
    ]
}

fn cases_brightness_regularizer() -> Vec<CaseSpec> {
    let (name, mut rng) = random_case("brightness_regularizer", "b4");
    let a = uniform_vec(&mut rng, 4, 0.5, 1.5);
    let b = uniform_vec(&mut rng, 4, -0.2, 0.2);
    vec![
        CaseSpec::new(name).input("a", vec![4, 1], a).input("b", vec![4, 1], b),
        // The identity transform costs nothing: 0.
        CaseSpec::new("edge-identity").input("a", vec![2, 1], vec![1.0; 2]).input(
            "b",
            vec![2, 1],
            vec![0.0; 2],
        ),
        // ((2 - 1)^2 + 0^2 + (0.5 - 1)^2 + 0.5^2) / 2 = 0.75.
        CaseSpec::new("edge-known-value").input("a", vec![2, 1], vec![2.0, 0.5]).input(
            "b",
            vec![2, 1],
            vec![0.0, 0.5],
        ),
    ]
}

fn cases_dw_photometric_error() -> Vec<CaseSpec> {
    let id = "dw_photometric_error";
    let shape = [2, 3, 4, 5];
    let weight_shape = [2, 1, 4, 5];
    let mut cases = Vec::new();
    for (tag, c2, ssim_weight) in
        [("b2c3h4w5", None, None), ("b2c3h4w5-c2-9e-4-ssimweight0.5", Some(9e-4), Some(0.5))]
    {
        let (name, mut rng) = random_case(id, tag);
        let warped = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
        let target = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
        let weight = uniform_vec(&mut rng, count(&weight_shape), 0.0, 1.0);
        let mut case = CaseSpec::new(name)
            .input("warped", shape.to_vec(), warped)
            .input("target", shape.to_vec(), target)
            .input("weight", weight_shape.to_vec(), weight);
        if let Some(c2) = c2 {
            case = case.number("c2", c2);
        }
        if let Some(ssim_weight) = ssim_weight {
            case = case.number("ssim_weight", ssim_weight);
        }
        cases.push(case);
    }
    let small = [1, 3, 3, 4];
    let small_weight = [1, 1, 3, 4];
    // Identical images: SSIM is exactly 1 (s_xy = s_x = s_y), L1 is 0, so out = 0.
    let (name_identical, mut rng) = random_case(id, "b1c3h3w4-identical");
    let same = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    let weight_identical = uniform_vec(&mut rng, count(&small_weight), 0.0, 1.0);
    cases.push(
        CaseSpec::new(name_identical)
            .input("warped", small.to_vec(), same.clone())
            .input("target", small.to_vec(), same)
            .input("weight", small_weight.to_vec(), weight_identical),
    );
    // ssim_weight 0: out = mean over channels of |target - warped|, whatever the weight.
    let (name_l1, mut rng) = random_case(id, "b1c3h3w4-ssimweight0");
    let l1_warped = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    let l1_target = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    let l1_weight = uniform_vec(&mut rng, count(&small_weight), 0.0, 1.0);
    cases.push(
        CaseSpec::new(name_l1)
            .input("warped", small.to_vec(), l1_warped)
            .input("target", small.to_vec(), l1_target)
            .input("weight", small_weight.to_vec(), l1_weight)
            .number("ssim_weight", 0.0),
    );
    // Zero weight: the pooled weight is exactly 0, so only (1 - ssim_weight) L1 remains.
    let (name_zero, mut rng) = random_case(id, "b1c3h3w4-zero-weight");
    let zero_warped = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    let zero_target = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    cases.push(
        CaseSpec::new(name_zero)
            .input("warped", small.to_vec(), zero_warped)
            .input("target", small.to_vec(), zero_target)
            .input("weight", small_weight.to_vec(), vec![0.0; count(&small_weight)]),
    );
    // Flat, different images with weight 1 and weight_epsilon 1: every moment is exact, the
    // variances are 0 and SSIM is c2 / c2 = 1 (no luminance term), so
    // out = 0.15 |0.75 - 0.25| = 0.075 everywhere.
    cases.push(
        CaseSpec::new("edge-constant-images-exact-moments")
            .input("warped", vec![1, 1, 3, 4], vec![0.25; 12])
            .input("target", vec![1, 1, 3, 4], vec![0.75; 12])
            .input("weight", vec![1, 1, 3, 4], vec![1.0; 12])
            .number("weight_epsilon", 1.0),
    );
    // The smallest image reflection padding accepts.
    cases.push(
        CaseSpec::new("edge-min-size-h2w2")
            .input("warped", vec![1, 1, 2, 2], vec![0.0, 0.25, 0.5, 1.0])
            .input("target", vec![1, 1, 2, 2], vec![0.5, 0.5, 0.75, 0.0])
            .input("weight", vec![1, 1, 2, 2], vec![1.0, 0.5, 0.0, 0.25]),
    );
    cases
}

fn cases_consistency_masked_mean() -> Vec<CaseSpec> {
    let id = "consistency_masked_mean";
    let mut cases = Vec::new();
    for (tag, shape) in [("b2s2h3w4", [2, 2, 3, 4]), ("b1s3h2w3", [1, 3, 2, 3])] {
        let (name, mut rng) = random_case(id, tag);
        let errors = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
        let mask = random_mask(&mut rng, count(&shape), 0.7);
        cases.push(CaseSpec::new(name).input("errors", shape.to_vec(), errors).input(
            "mask",
            shape.to_vec(),
            mask,
        ));
    }
    let s = vec![1, 2, 1, 4];
    let errors = vec![
        0.25, 0.5, 0.75, 0.125, // source 0
        0.5, 0.0, 0.25, 0.375, // source 1
    ];
    // One source masked at each pixel: the mean is the other source's error,
    // [0.25, 0.0, 0.75, 0.375], counted 1.
    cases.push(
        CaseSpec::new("edge-one-source-masked").input("errors", s.clone(), errors.clone()).input(
            "mask",
            s.clone(),
            vec![1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0],
        ),
    );
    // No source kept: mean 0 and counted 0 (the caller leaves these pixels out).
    cases.push(
        CaseSpec::new("edge-no-source-kept").input("errors", s.clone(), errors.clone()).input(
            "mask",
            s.clone(),
            vec![0.0; 8],
        ),
    );
    // Both kept: the plain mean, [0.375, 0.25, 0.5, 0.25], exact in float32.
    cases.push(CaseSpec::new("edge-all-kept").input("errors", s.clone(), errors).input(
        "mask",
        s,
        vec![1.0; 8],
    ));
    cases
}

fn cases_penalized_min() -> Vec<CaseSpec> {
    let id = "penalized_min_reprojection";
    let shape = [2, 2, 3, 4];
    let (name, mut rng) = random_case(id, "b2s2h3w4");
    let errors = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
    let mask = random_mask(&mut rng, count(&shape), 0.7);
    let mut cases = vec![CaseSpec::new(name).input("errors", shape.to_vec(), errors).input(
        "mask",
        shape.to_vec(),
        mask,
    )];
    let s = vec![1, 2, 1, 4];
    let errors = vec![
        0.125, 0.5, 0.5, 0.75, // source 0
        0.875, 0.25, 0.5, 0.0, // source 1
    ];
    // Every source kept: the plain first minimum, [0.125, 0.25, 0.5, 0.0], counted 1.
    cases.push(
        CaseSpec::new("edge-all-kept-is-plain-min")
            .input("errors", s.clone(), errors.clone())
            .input("mask", s.clone(), vec![1.0; 8]),
    );
    // No source kept: the plain minimum plus the penalty, [10.125, 10.25, 10.5, 10],
    // counted 0.
    cases.push(CaseSpec::new("edge-none-kept").input("errors", s.clone(), errors.clone()).input(
        "mask",
        s.clone(),
        vec![0.0; 8],
    ));
    // A kept source beats a lower rejected one: pixel 0 keeps source 1 (0.875), pixel 1
    // source 0 (0.5), pixel 2 (a tie) source 1 (0.5); pixel 3 keeps both (0.0).
    let kept_wins = vec![0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0];
    cases.push(
        CaseSpec::new("edge-kept-beats-lower-rejected")
            .input("errors", s.clone(), errors.clone())
            .input("mask", s.clone(), kept_wins.clone()),
    );
    // A penalty smaller than the gap: the rejected source still wins at pixel 0
    // (0.125 + 0.25 = 0.375 < 0.875) and at pixel 1 (0.25 + 0.25 = 0.5, tied with the
    // kept 0.5; either way 0.5).
    cases.push(
        CaseSpec::new("edge-small-penalty")
            .input("errors", s.clone(), errors.clone())
            .input("mask", s.clone(), kept_wins.clone())
            .number("penalty", 0.25),
    );
    // Penalty 0: the plain minimum whatever the mask; counted still follows the mask.
    cases.push(
        CaseSpec::new("edge-zero-penalty")
            .input("errors", s.clone(), errors)
            .input("mask", s, vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
            .number("penalty", 0.0),
    );
    cases
}

fn cases_normalize_motion_field() -> Vec<CaseSpec> {
    let id = "normalize_motion_field";
    let shape = [2, 3, 3, 4];
    let (name, mut rng) = random_case(id, "n2h3w4");
    let residual = uniform_vec(&mut rng, count(&shape), -0.1, 0.1);
    let background = uniform_vec(&mut rng, 6, -1.0, 1.0);
    let s = vec![1, 3, 2, 3];
    let mut rng = case_rng(id, "edge-zero-residual");
    let background_edge = uniform_vec(&mut rng, 3, -1.0, 1.0);
    // A residual constant per channel that cancels the background: the total field is 0,
    // so out = residual / sqrt(1e-12) = residual 1e6 = (0.1, -0.2, 0.3).
    let cancelling: Vec<f32> = [1e-7f32, -2e-7, 3e-7].iter().flat_map(|v| vec![*v; 6]).collect();
    vec![
        CaseSpec::new(name).input("residual", shape.to_vec(), residual).input(
            "background",
            vec![2, 3, 1, 1],
            background,
        ),
        // A zero residual stays zero whatever the background.
        CaseSpec::new("edge-zero-residual").input("residual", s.clone(), vec![0.0; 18]).input(
            "background",
            vec![1, 3, 1, 1],
            background_edge,
        ),
        // A zero field: the epsilon keeps the division finite, out = 0.
        CaseSpec::new("edge-zero-field").input("residual", s.clone(), vec![0.0; 18]).input(
            "background",
            vec![1, 3, 1, 1],
            vec![0.0; 3],
        ),
        // A unit residual and no background: out = 1 / sqrt(3) everywhere.
        CaseSpec::new("edge-unit-residual").input("residual", s.clone(), vec![1.0; 18]).input(
            "background",
            vec![1, 3, 1, 1],
            vec![0.0; 3],
        ),
        CaseSpec::new("edge-residual-cancels-background").input("residual", s, cancelling).input(
            "background",
            vec![1, 3, 1, 1],
            vec![-1e-7, 2e-7, -3e-7],
        ),
    ]
}

fn cases_projection_validity() -> Vec<CaseSpec> {
    let id = "projection_validity";
    let (name, mut rng) = random_case(id, "b2h3w4");
    let grid = uniform_vec(&mut rng, 2 * 3 * 4 * 2, -1.3, 1.3);
    let z = uniform_vec(&mut rng, 2 * 3 * 4, -1.0, 5.0);
    // The aligned-corners pixel grid of a 3x5 image, gx = 2x / (W - 1) - 1 and
    // gy = 2y / (H - 1) - 1, all exact: the last column (gx = 1) and the last row (gy = 1)
    // are invalid, every other pixel is valid.
    let (h, w) = (3, 5);
    let mut pixels = Vec::with_capacity(h * w * 2);
    for y in 0..h {
        for x in 0..w {
            pixels.push(2.0 * x as f32 / (w - 1) as f32 - 1.0);
            pixels.push(2.0 * y as f32 / (h - 1) as f32 - 1.0);
        }
    }
    // One pixel per bound, (gx, gy, z) -> valid: (-1, -1, 1) -> 1; (-1 - ulp, 0, 1) -> 0;
    // (1 - ulp, 1 - ulp, 1) -> 1; (1, 0, 1) -> 0; (0, 1, 1) -> 0; (0, 0, 0) -> 0;
    // (0, 0, smallest normal) -> 1; (0, 0, -1) -> 0.
    let below_minus_one = f32::from_bits((-1.0f32).to_bits() + 1);
    let below_one = f32::from_bits(1.0f32.to_bits() - 1);
    let bounds = [
        (-1.0, -1.0, 1.0),
        (below_minus_one, 0.0, 1.0),
        (below_one, below_one, 1.0),
        (1.0, 0.0, 1.0),
        (0.0, 1.0, 1.0),
        (0.0, 0.0, 0.0),
        (0.0, 0.0, f32::MIN_POSITIVE),
        (0.0, 0.0, -1.0),
    ];
    vec![
        CaseSpec::new(name).input("grid", vec![2, 3, 4, 2], grid).input("z", vec![2, 1, 3, 4], z),
        CaseSpec::new("edge-aligned-pixel-grid").input("grid", vec![1, h, w, 2], pixels).input(
            "z",
            vec![1, 1, h, w],
            vec![1.0; h * w],
        ),
        CaseSpec::new("edge-bounds-and-depth")
            .input("grid", vec![1, 1, 8, 2], bounds.iter().flat_map(|(x, y, _)| [*x, *y]).collect())
            .input("z", vec![1, 1, 1, 8], bounds.iter().map(|(_, _, z)| *z).collect()),
    ]
}
