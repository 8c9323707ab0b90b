//! Family `photometric`: SSIM, the photometric error, affine brightness, the weighted SSIM
//! with its depth-error weight, mean normalisation and edge-aware smoothness.
//!
//! Edge cases use constants that are exact in float32 (0.25, 0.75, ...) where the result
//! would otherwise hinge on the rounding of `avg(x^2) - mu^2` on a flat patch, so another
//! implementation summing in a different order still agrees within the tolerance.

use super::{count, outputs, random_case};
use crate::conformance::args::CaseArgs;
use crate::conformance::format::Tolerance;
use crate::conformance::registry::{CaseSpec, FunctionSpec, Outputs, ParamDefault};
use crate::determinism::uniform_vec;
use crate::error::Result;
use crate::host::HostTensor;
use crate::ops::photometric::{self as ops, PhotometricMix};

const FAMILY: &str = "photometric";
const ANY4: [Option<usize>; 4] = [None, None, None, None];
const ONE_CHANNEL: [Option<usize>; 4] = [None, Some(1), None, None];
/// SSIM-based outputs amplify float32 rounding of the variances; 1e-5 absolute leaves room
/// for another implementation's summation order (DIFFERENCE(ssim-tolerances)).
pub(super) const SSIM_TOLERANCE: Tolerance = Tolerance { abs: 1e-5, rel: 1e-4 };
pub(super) const ELEMENTWISE_TOLERANCE: Tolerance = Tolerance { abs: 1e-6, rel: 1e-6 };

/// The functions of this family.
pub fn functions() -> Vec<FunctionSpec> {
    vec![
        FunctionSpec {
            id: "ssim_loss",
            family: FAMILY,
            inputs: &["x", "y"],
            optional_inputs: &[],
            params: &[],
            outputs: &["out"],
            tolerance: SSIM_TOLERANCE,
            run: run_ssim,
            cases: cases_ssim,
        },
        FunctionSpec {
            id: "photometric_error",
            family: FAMILY,
            inputs: &["pred", "target"],
            optional_inputs: &[],
            params: &[
                ("alpha", ParamDefault::Number(ops::DEFAULT_ALPHA)),
                ("use_ssim", ParamDefault::Bool(true)),
            ],
            outputs: &["out"],
            tolerance: SSIM_TOLERANCE,
            run: run_photometric_error,
            cases: cases_photometric_error,
        },
        FunctionSpec {
            id: "brightness_affine",
            family: FAMILY,
            inputs: &["image", "a", "b"],
            optional_inputs: &[],
            params: &[],
            outputs: &["out"],
            tolerance: ELEMENTWISE_TOLERANCE,
            run: run_brightness,
            cases: cases_brightness,
        },
        FunctionSpec {
            id: "weighted_ssim",
            family: FAMILY,
            inputs: &["x", "y", "weight"],
            optional_inputs: &[],
            params: &[
                ("c2", ParamDefault::Number(ops::WEIGHTED_SSIM_C2)),
                ("weight_epsilon", ParamDefault::Number(ops::WEIGHT_EPSILON)),
            ],
            outputs: &["out", "avg_weight"],
            tolerance: SSIM_TOLERANCE,
            run: run_weighted_ssim,
            cases: cases_weighted_ssim,
        },
        FunctionSpec {
            id: "depth_error_weight",
            family: FAMILY,
            inputs: &["warped_depth", "sampled_depth", "valid"],
            optional_inputs: &[],
            params: &[],
            outputs: &["weight"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-5 },
            run: run_depth_error_weight,
            cases: cases_depth_error_weight,
        },
        FunctionSpec {
            id: "mean_normalize",
            family: FAMILY,
            inputs: &["disp"],
            optional_inputs: &[],
            params: &[],
            outputs: &["out"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-5 },
            run: run_mean_normalize,
            cases: cases_mean_normalize,
        },
        FunctionSpec {
            id: "edge_aware_smoothness",
            family: FAMILY,
            inputs: &["disp", "image"],
            optional_inputs: &[],
            params: &[],
            outputs: &["loss"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-5 },
            run: run_smoothness,
            cases: cases_smoothness,
        },
    ]
}

/// Fails unless H and W (the last two dims) of input `name` are at least `min`.
pub(super) fn min_spatial(
    args: &CaseArgs<'_>,
    name: &str,
    shape: &[usize],
    min: usize,
    why: &str,
) -> Result<()> {
    let (h, w) = (shape[shape.len() - 2], shape[shape.len() - 1]);
    if h >= min && w >= min {
        Ok(())
    } else {
        Err(args.error(format!(
            "field `inputs.{name}.shape`: expected H and W >= {min} ({why}), found {shape:?}"
        )))
    }
}

/// Fails unless every output value is finite (goldens hold no NaN or infinity).
pub(super) fn finite(args: &CaseArgs<'_>, name: &str, tensor: HostTensor) -> Result<HostTensor> {
    match tensor.data.iter().position(|v| !v.is_finite()) {
        None => Ok(tensor),
        Some(index) => Err(args.error(format!(
            "output `{name}` element {index} is {} for these inputs; the contract has no \
             non-finite values",
            tensor.data[index]
        ))),
    }
}

fn run_ssim(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("x", &ANY4)?;
    args.same_shape("x", "y")?;
    min_spatial(args, "x", &shape, 2, "reflection padding of 1")?;
    let out = ops::ssim_loss(args.tensor("x")?, args.tensor("y")?);
    Ok(outputs([("out", finite(args, "out", HostTensor::from_tensor(out))?)]))
}

fn run_photometric_error(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("pred", &[None, Some(3), None, None])?;
    args.same_shape("pred", "target")?;
    let alpha = args.number("alpha")?;
    if !(0.0..=1.0).contains(&alpha) {
        return Err(
            args.error(format!("field `params.alpha`: expected 0 <= alpha <= 1, found {alpha}"))
        );
    }
    let mix = if args.flag("use_ssim")? {
        min_spatial(args, "pred", &shape, 2, "reflection padding of the SSIM")?;
        PhotometricMix::SsimAndL1 { alpha }
    } else {
        PhotometricMix::L1Only
    };
    let out = ops::photometric_error(args.tensor("pred")?, args.tensor("target")?, mix);
    Ok(outputs([("out", finite(args, "out", HostTensor::from_tensor(out))?)]))
}

fn run_brightness(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("image", &ANY4)?;
    let scalar_shape = [Some(shape[0]), Some(1), Some(1), Some(1)];
    args.shaped("a", &scalar_shape)?;
    args.shaped("b", &scalar_shape)?;
    let out = ops::brightness_affine(args.tensor("image")?, args.tensor("a")?, args.tensor("b")?);
    Ok(outputs([("out", finite(args, "out", HostTensor::from_tensor(out))?)]))
}

fn run_weighted_ssim(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("x", &ANY4)?;
    args.same_shape("x", "y")?;
    args.shaped("weight", &[Some(shape[0]), Some(1), Some(shape[2]), Some(shape[3])])?;
    min_spatial(args, "x", &shape, 3, "VALID 3x3 pooling")?;
    let (c2, weight_epsilon) = (args.number("c2")?, args.number("weight_epsilon")?);
    if !(c2 > 0.0 && weight_epsilon > 0.0) {
        return Err(args.error(format!(
            "params: expected c2 > 0 and weight_epsilon > 0, found {c2} and {weight_epsilon}"
        )));
    }
    if let Some((index, value)) =
        args.host("weight")?.data.iter().enumerate().find(|(_, v)| **v < 0.0)
    {
        return Err(args.error(format!(
            "field `inputs.weight.data[{index}]`: the contract requires weight >= 0, found {value}"
        )));
    }
    let (out, avg_weight) = ops::weighted_ssim(
        args.tensor("x")?,
        args.tensor("y")?,
        args.tensor("weight")?,
        c2,
        weight_epsilon,
    );
    Ok(outputs([
        ("out", finite(args, "out", HostTensor::from_tensor(out))?),
        ("avg_weight", finite(args, "avg_weight", HostTensor::from_tensor(avg_weight))?),
    ]))
}

fn run_depth_error_weight(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("warped_depth", &ONE_CHANNEL)?;
    args.same_shape("warped_depth", "sampled_depth")?;
    args.same_shape("warped_depth", "valid")?;
    args.binary_mask("valid")?;
    let weight = ops::depth_error_weight(
        args.tensor("warped_depth")?,
        args.tensor("sampled_depth")?,
        args.tensor("valid")?,
    );
    Ok(outputs([("weight", finite(args, "weight", HostTensor::from_tensor(weight))?)]))
}

fn run_mean_normalize(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("disp", &ONE_CHANNEL)?;
    let out = ops::mean_normalize(args.tensor("disp")?);
    Ok(outputs([("out", finite(args, "out", HostTensor::from_tensor(out))?)]))
}

fn run_smoothness(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("disp", &ONE_CHANNEL)?;
    args.shaped("image", &[Some(shape[0]), None, Some(shape[2]), Some(shape[3])])?;
    min_spatial(args, "disp", &shape, 2, "forward differences in both directions")?;
    let loss = ops::edge_aware_smoothness(args.tensor("disp")?, args.tensor("image")?);
    Ok(outputs([("loss", finite(args, "loss", HostTensor::scalar_from_tensor(loss))?)]))
}

/// A 0/1 checkerboard of `shape` (NCHW), 1 where `h + w` is even.
fn checkerboard(shape: [usize; 4]) -> Vec<f32> {
    let [b, c, h, w] = shape;
    let mut data = Vec::with_capacity(b * c * h * w);
    for _ in 0..b * c {
        for row in 0..h {
            for col in 0..w {
                data.push(if (row + col) % 2 == 0 { 1.0 } else { 0.0 });
            }
        }
    }
    data
}

fn cases_ssim() -> Vec<CaseSpec> {
    let id = "ssim_loss";
    let shape = [2, 3, 6, 7];
    let (name, mut rng) = random_case(id, "b2c3h6w7");
    let x = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
    let y = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
    let small = [1, 3, 4, 5];
    let (name_identical, mut rng) = random_case(id, "b1c3h4w5-identical");
    let same = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    let (name_near, mut rng) = random_case(id, "b1c3h4w5-offset-2pow-22");
    let near_x = uniform_vec(&mut rng, count(&small), 0.25, 0.75);
    // A shift far below the C constants: (1 - SSIM)/2 lands within rounding of 0, where the
    // lower clamp acts.
    let near_y: Vec<f32> = near_x.iter().map(|v| v + 2f32.powi(-22)).collect();
    let board = [1, 1, 4, 4];
    let board_x = checkerboard(board);
    let board_y: Vec<f32> = board_x.iter().map(|v| 1.0 - v).collect();
    vec![
        CaseSpec::new(name).input("x", shape.to_vec(), x).input("y", shape.to_vec(), y),
        CaseSpec::new(name_identical).input("x", small.to_vec(), same.clone()).input(
            "y",
            small.to_vec(),
            same,
        ),
        // Flat images: every mean and second moment is exact, the variances are exactly 0.
        CaseSpec::new("edge-constant-images").input("x", vec![1, 1, 3, 4], vec![0.25; 12]).input(
            "y",
            vec![1, 1, 3, 4],
            vec![0.75; 12],
        ),
        CaseSpec::new(name_near).input("x", small.to_vec(), near_x).input(
            "y",
            small.to_vec(),
            near_y,
        ),
        // Anti-correlated 0/1 checkerboards: the largest losses SSIM gives, near the upper
        // clamp; the reflection pad keeps the pattern at the border.
        CaseSpec::new("edge-anticorrelated-checkerboards")
            .input("x", board.to_vec(), board_x)
            .input("y", board.to_vec(), board_y),
        // The smallest image reflection padding accepts.
        CaseSpec::new("edge-min-size-h2w2")
            .input("x", vec![1, 1, 2, 2], vec![0.0, 0.25, 0.5, 1.0])
            .input("y", vec![1, 1, 2, 2], vec![0.5, 0.5, 0.75, 0.0]),
    ]
}

fn cases_photometric_error() -> Vec<CaseSpec> {
    let id = "photometric_error";
    let shape = [2, 3, 5, 6];
    let mut cases = Vec::new();
    for (tag, alpha, use_ssim) in [
        ("b2c3h5w6", None, None),
        ("b2c3h5w6-alpha0.5", Some(0.5), None),
        ("b2c3h5w6-l1", None, Some(false)),
    ] {
        let (name, mut rng) = random_case(id, tag);
        let pred = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
        let target = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
        let mut case = CaseSpec::new(name).input("pred", shape.to_vec(), pred).input(
            "target",
            shape.to_vec(),
            target,
        );
        if let Some(alpha) = alpha {
            case = case.number("alpha", alpha);
        }
        if let Some(flag) = use_ssim {
            case = case.flag("use_ssim", flag);
        }
        cases.push(case);
    }
    let small = [1, 3, 3, 4];
    let (name_identical, mut rng) = random_case(id, "b1c3h3w4-identical");
    let same = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    cases.push(CaseSpec::new(name_identical).input("pred", small.to_vec(), same.clone()).input(
        "target",
        small.to_vec(),
        same,
    ));
    cases.push(
        CaseSpec::new("edge-constant-images").input("pred", small.to_vec(), vec![0.25; 36]).input(
            "target",
            small.to_vec(),
            vec![0.75; 36],
        ),
    );
    cases
}

fn cases_brightness() -> Vec<CaseSpec> {
    let id = "brightness_affine";
    let shape = [2, 3, 3, 4];
    let (name, mut rng) = random_case(id, "b2c3h3w4");
    let image = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
    let a = uniform_vec(&mut rng, 2, 0.5, 1.5);
    let b = uniform_vec(&mut rng, 2, -0.2, 0.2);
    let (name_identity, mut rng) = random_case(id, "b2c3h3w4-identity");
    let image_identity = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
    vec![
        CaseSpec::new(name)
            .input("image", shape.to_vec(), image)
            .input("a", vec![2, 1, 1, 1], a)
            .input("b", vec![2, 1, 1, 1], b),
        // a = 1, b = 0 returns the image bit for bit.
        CaseSpec::new(name_identity)
            .input("image", shape.to_vec(), image_identity)
            .input("a", vec![2, 1, 1, 1], vec![1.0, 1.0])
            .input("b", vec![2, 1, 1, 1], vec![0.0, 0.0]),
        // Zero gain gives a constant image; a negative offset leaves [0, 1] (no clamp).
        CaseSpec::new("edge-zero-gain-and-negative-offset")
            .input("image", vec![2, 1, 1, 3], vec![0.0, 0.5, 1.0, 0.0, 0.5, 1.0])
            .input("a", vec![2, 1, 1, 1], vec![0.0, 2.0])
            .input("b", vec![2, 1, 1, 1], vec![0.25, -0.5]),
    ]
}

fn cases_weighted_ssim() -> Vec<CaseSpec> {
    let id = "weighted_ssim";
    let shape = [2, 3, 5, 6];
    let weight_shape = [2, 1, 5, 6];
    let mut cases = Vec::new();
    for (tag, c2) in [("b2c3h5w6", None), ("b2c3h5w6-c2-9e-4", Some(9e-4))] {
        let (name, mut rng) = random_case(id, tag);
        let x = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
        let y = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
        let weight = uniform_vec(&mut rng, count(&weight_shape), 0.0, 1.0);
        let mut case = CaseSpec::new(name)
            .input("x", shape.to_vec(), x)
            .input("y", shape.to_vec(), y)
            .input("weight", weight_shape.to_vec(), weight);
        if let Some(c2) = c2 {
            case = case.number("c2", c2);
        }
        cases.push(case);
    }
    let small = [1, 3, 4, 5];
    let small_weight = [1, 1, 4, 5];
    let (name_identical, mut rng) = random_case(id, "b1c3h4w5-identical");
    let same = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    let weight_identical = uniform_vec(&mut rng, count(&small_weight), 0.0, 1.0);
    cases.push(
        CaseSpec::new(name_identical)
            .input("x", small.to_vec(), same.clone())
            .input("y", small.to_vec(), same)
            .input("weight", small_weight.to_vec(), weight_identical),
    );
    // Weights of zero: only weight_epsilon remains, so the moments are plain box means and
    // avg_weight is exactly 0.
    let (name_zero, mut rng) = random_case(id, "b1c3h4w5-zero-weight");
    let zx = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    let zy = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    cases.push(
        CaseSpec::new(name_zero)
            .input("x", small.to_vec(), zx)
            .input("y", small.to_vec(), zy)
            .input("weight", small_weight.to_vec(), vec![0.0; count(&small_weight)]),
    );
    // A constant weight: the plain (unweighted) formula on the valid region.
    let (name_constant_weight, mut rng) = random_case(id, "b1c3h4w5-constant-weight");
    let cx = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    let cy = uniform_vec(&mut rng, count(&small), 0.0, 1.0);
    cases.push(
        CaseSpec::new(name_constant_weight)
            .input("x", small.to_vec(), cx)
            .input("y", small.to_vec(), cy)
            .input("weight", small_weight.to_vec(), vec![0.5; count(&small_weight)]),
    );
    // Flat, different images: with weight 1 and weight_epsilon 1 every moment is exact, the
    // variances are exactly 0 and SSIM is c2/c2 = 1 without a luminance term (loss 0: the
    // offset invariance). With weight_epsilon 0.01 the result would depend on rounding.
    cases.push(
        CaseSpec::new("edge-constant-images-exact-moments")
            .input("x", vec![1, 1, 3, 4], vec![0.25; 12])
            .input("y", vec![1, 1, 3, 4], vec![0.75; 12])
            .input("weight", vec![1, 1, 3, 4], vec![1.0; 12])
            .number("weight_epsilon", 1.0),
    );
    // Anti-correlated checkerboards with equal means: the upper end of the loss.
    let board = [1, 1, 4, 4];
    let board_x = checkerboard(board);
    let board_y: Vec<f32> = board_x.iter().map(|v| 1.0 - v).collect();
    cases.push(
        CaseSpec::new("edge-anticorrelated-checkerboards")
            .input("x", board.to_vec(), board_x)
            .input("y", board.to_vec(), board_y)
            .input("weight", board.to_vec(), vec![1.0; 16]),
    );
    cases
}

fn cases_depth_error_weight() -> Vec<CaseSpec> {
    let id = "depth_error_weight";
    let shape = [2, 1, 4, 5];
    let (name, mut rng) = random_case(id, "b2h4w5");
    let warped = uniform_vec(&mut rng, count(&shape), 1.0, 10.0);
    let sampled = uniform_vec(&mut rng, count(&shape), 1.0, 10.0);
    let valid: Vec<f32> = uniform_vec(&mut rng, count(&shape), 0.0, 1.0)
        .into_iter()
        .map(|u| if u < 0.8 { 1.0 } else { 0.0 })
        .collect();
    let row = vec![1, 1, 1, 6];
    vec![
        CaseSpec::new(name)
            .input("warped_depth", shape.to_vec(), warped)
            .input("sampled_depth", shape.to_vec(), sampled)
            .input("valid", shape.to_vec(), valid),
        // Equal depths: no pixel is strictly closer, M2 = 1e-4 and every valid weight is 1.
        CaseSpec::new("edge-constant-equal-depth")
            .input("warped_depth", vec![1, 1, 2, 3], vec![5.0; 6])
            .input("sampled_depth", vec![1, 1, 2, 3], vec![5.0; 6])
            .input("valid", vec![1, 1, 2, 3], vec![1.0, 1.0, 0.0, 1.0, 1.0, 1.0]),
        // Ties (not closer), closer, farther, and an invalid closer pixel (left out of M2).
        CaseSpec::new("edge-ties-strict-and-invalid")
            .input("warped_depth", row.clone(), vec![2.0, 2.0, 3.0, 4.0, 1.0, 6.0])
            .input("sampled_depth", row.clone(), vec![2.0, 3.0, 2.0, 6.0, 9.0, 6.0])
            .input("valid", row.clone(), vec![1.0, 1.0, 1.0, 1.0, 0.0, 1.0]),
        CaseSpec::new("edge-all-invalid")
            .input("warped_depth", row.clone(), vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
            .input("sampled_depth", row.clone(), vec![2.0, 2.0, 2.0, 2.0, 2.0, 2.0])
            .input("valid", row, vec![0.0; 6]),
    ]
}

fn cases_mean_normalize() -> Vec<CaseSpec> {
    let id = "mean_normalize";
    let shape = [2, 1, 4, 5];
    let (name, mut rng) = random_case(id, "b2h4w5");
    let disp = uniform_vec(&mut rng, count(&shape), 0.01, 10.0);
    vec![
        CaseSpec::new(name).input("disp", shape.to_vec(), disp),
        // Constant disparity: just below 1 (the 1e-7); zero disparity stays 0.
        CaseSpec::new("edge-constant-and-zero-disparity").input(
            "disp",
            vec![2, 1, 2, 3],
            vec![0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ),
    ]
}

fn cases_smoothness() -> Vec<CaseSpec> {
    let id = "edge_aware_smoothness";
    let disp_shape = [2, 1, 5, 6];
    let image_shape = [2, 3, 5, 6];
    let (name, mut rng) = random_case(id, "b2c3h5w6");
    let disp = uniform_vec(&mut rng, count(&disp_shape), 0.0, 2.0);
    let image = uniform_vec(&mut rng, count(&image_shape), 0.0, 1.0);
    let (name_constant, mut rng) = random_case(id, "b2c3h5w6-constant-disparity");
    let image_constant = uniform_vec(&mut rng, count(&image_shape), 0.0, 1.0);
    vec![
        CaseSpec::new(name).input("disp", disp_shape.to_vec(), disp).input(
            "image",
            image_shape.to_vec(),
            image,
        ),
        // A constant disparity has no gradient: loss 0 whatever the image.
        CaseSpec::new(name_constant)
            .input("disp", disp_shape.to_vec(), vec![0.7; count(&disp_shape)])
            .input("image", image_shape.to_vec(), image_constant),
        // A flat image: e^0 = 1, plain total variation: (1 + 0.25)/2 + (0.5 + 0.75)/2 = 1.25.
        CaseSpec::new("edge-constant-image-min-size")
            .input("disp", vec![1, 1, 2, 2], vec![0.0, 1.0, 0.5, 0.25])
            .input("image", vec![1, 1, 2, 2], vec![0.5; 4]),
        // An image edge exactly where the disparity jumps: loss = (0 + 2/e) * 2/4 + 0 = 1/e.
        CaseSpec::new("edge-aligned-edges")
            .input("disp", vec![1, 1, 2, 3], vec![1.0, 1.0, 3.0, 1.0, 1.0, 3.0])
            .input("image", vec![1, 1, 2, 3], vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0]),
    ]
}
