//! Family `masks`: minimum reprojection, auto-masking, the depth-consistency mask, the
//! uncertainty loss and the motion-field regularisers.

use super::{case_rng, count, outputs, random_case};
use crate::conformance::args::CaseArgs;
use crate::conformance::format::Tolerance;
use crate::conformance::registry::{CaseSpec, FunctionSpec, Outputs, ParamDefault};
use crate::determinism::{standard_normal, uniform_f32, uniform_vec};
use crate::error::Result;
use crate::host::HostTensor;
use crate::ops::masks::{self as ops, Boundary};

const FAMILY: &str = "masks";
const ANY4: [Option<usize>; 4] = [None, None, None, None];
const ONE_CHANNEL: [Option<usize>; 4] = [None, Some(1), None, None];
const MOTION: [Option<usize>; 4] = [None, Some(3), None, None];
/// Selections and comparisons are exact: no arithmetic beyond one f32 addition.
pub(super) const EXACT: Tolerance = Tolerance { abs: 0.0, rel: 0.0 };
/// `ln`, `sqrt` and means may differ by a few ulps between implementations.
pub(super) const ROUNDED: Tolerance = Tolerance { abs: 1e-6, rel: 1e-5 };
/// The scale of monodepth2's tie-break noise, `1e-5 N(0,1)` (reference-semantics.md 4.1).
const TIE_NOISE_SCALE: f64 = 1e-5;

/// The functions of this family.
pub fn functions() -> Vec<FunctionSpec> {
    vec![
        FunctionSpec {
            id: "min_reprojection",
            family: FAMILY,
            inputs: &["errors"],
            optional_inputs: &[],
            params: &[],
            outputs: &["min", "argmin"],
            tolerance: EXACT,
            run: run_min_reprojection,
            cases: cases_min_reprojection,
        },
        FunctionSpec {
            id: "auto_mask",
            family: FAMILY,
            inputs: &["reprojection_errors", "identity_errors", "tie_noise"],
            optional_inputs: &[],
            params: &[],
            outputs: &["loss_map", "mask"],
            tolerance: EXACT,
            run: run_auto_mask,
            cases: cases_auto_mask,
        },
        FunctionSpec {
            id: "depth_consistency_mask",
            family: FAMILY,
            inputs: &["warped_depth", "sampled_depth", "valid"],
            optional_inputs: &[],
            params: &[],
            outputs: &["mask"],
            tolerance: EXACT,
            run: run_depth_consistency,
            cases: cases_depth_consistency,
        },
        FunctionSpec {
            id: "uncertainty_loss",
            family: FAMILY,
            inputs: &["errors", "sigma"],
            optional_inputs: &[],
            params: &[],
            outputs: &["out"],
            tolerance: ROUNDED,
            run: run_uncertainty,
            cases: cases_uncertainty,
        },
        FunctionSpec {
            id: "sqrt_sparsity",
            family: FAMILY,
            inputs: &["motion"],
            optional_inputs: &[],
            params: &[],
            outputs: &["loss"],
            tolerance: ROUNDED,
            run: run_sparsity,
            cases: cases_sparsity,
        },
        FunctionSpec {
            id: "motion_smoothness",
            family: FAMILY,
            inputs: &["motion"],
            optional_inputs: &[],
            params: &[("wrap_around", ParamDefault::Bool(false))],
            outputs: &["loss"],
            tolerance: ROUNDED,
            run: run_smoothness,
            cases: cases_smoothness,
        },
    ]
}

fn run_min_reprojection(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("errors", &ANY4)?;
    let (min, argmin) = ops::min_reprojection(args.tensor("errors")?);
    Ok(outputs([
        ("min", HostTensor::from_tensor(min)),
        ("argmin", HostTensor::from_tensor(argmin)),
    ]))
}

fn run_auto_mask(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("reprojection_errors", &ANY4)?;
    args.same_shape("reprojection_errors", "identity_errors")?;
    args.same_shape("reprojection_errors", "tie_noise")?;
    let (loss_map, mask) = ops::auto_mask(
        args.tensor("reprojection_errors")?,
        args.tensor("identity_errors")?,
        args.tensor("tie_noise")?,
    );
    Ok(outputs([
        ("loss_map", HostTensor::from_tensor(loss_map)),
        ("mask", HostTensor::from_tensor(mask)),
    ]))
}

fn run_depth_consistency(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("warped_depth", &ONE_CHANNEL)?;
    args.same_shape("warped_depth", "sampled_depth")?;
    args.same_shape("warped_depth", "valid")?;
    args.binary_mask("valid")?;
    let valid = args.tensor::<4>("valid")?.equal_elem(1.0);
    let mask = ops::depth_consistency_mask(
        args.tensor("warped_depth")?,
        args.tensor("sampled_depth")?,
        valid,
    );
    Ok(outputs([("mask", HostTensor::from_tensor(mask))]))
}

fn run_uncertainty(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("errors", &ONE_CHANNEL)?;
    args.same_shape("errors", "sigma")?;
    if let Some((index, value)) =
        args.host("sigma")?.data.iter().enumerate().find(|(_, v)| v.is_nan() || **v <= 0.0)
    {
        return Err(args.error(format!(
            "field `inputs.sigma.data[{index}]`: the contract requires sigma > 0, found {value}"
        )));
    }
    let out = HostTensor::from_tensor(ops::uncertainty_loss(
        args.tensor("errors")?,
        args.tensor("sigma")?,
    ));
    if let Some((index, value)) = out.data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(args.error(format!(
            "output `out.data[{index}]` is {value}: errors / sigma overflows float32 \
             (sigma too small for its error)"
        )));
    }
    Ok(outputs([("out", out)]))
}

fn run_sparsity(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("motion", &MOTION)?;
    let loss = ops::sqrt_sparsity(args.tensor("motion")?);
    Ok(outputs([("loss", HostTensor::scalar_from_tensor(loss))]))
}

fn run_smoothness(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("motion", &MOTION)?;
    let boundary = if args.flag("wrap_around")? { Boundary::Wrap } else { Boundary::Crop };
    if boundary == Boundary::Crop && (shape[2] < 2 || shape[3] < 2) {
        return Err(args.error(format!(
            "field `inputs.motion.shape`: without wrap_around the first row and column are \
             dropped, so H and W must be at least 2, found {shape:?}"
        )));
    }
    let loss = ops::motion_smoothness(args.tensor("motion")?, boundary);
    Ok(outputs([("loss", HostTensor::scalar_from_tensor(loss))]))
}

fn cases_min_reprojection() -> Vec<CaseSpec> {
    let id = "min_reprojection";
    let mut cases = Vec::new();
    for (tag, shape) in [("b2s2h4w5", [2, 2, 4, 5]), ("b1s4h3w4", [1, 4, 3, 4])] {
        let (name, mut rng) = random_case(id, tag);
        let errors = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
        cases.push(CaseSpec::new(name).input("errors", shape.to_vec(), errors));
    }
    // Three channels, six pixels: exact ties in every pattern. Argmins (first minimum):
    // all equal -> 0; 0 == 1 < 2 -> 0; 1 == 2 < 0 -> 1; 0 == 2 < 1 -> 0; all distinct -> 2;
    // all zero -> 0.
    let ties = vec![
        0.5, 0.25, 0.75, 0.75, 0.125, 0.0, // channel 0
        0.5, 0.25, 0.5, 0.875, 0.375, 0.0, // channel 1
        0.5, 0.625, 0.5, 0.75, 0.0625, 0.0, // channel 2
    ];
    cases.push(CaseSpec::new("edge-exact-ties").input("errors", vec![1, 3, 2, 3], ties));
    // Two identical channels everywhere: the first always wins.
    let mut rng = case_rng(id, "edge-identical-channels");
    let channel = uniform_vec(&mut rng, 6, 0.0, 1.0);
    let twice = [channel.clone(), channel].concat();
    cases.push(CaseSpec::new("edge-identical-channels").input("errors", vec![1, 2, 2, 3], twice));
    cases.push(CaseSpec::new("edge-single-source").input(
        "errors",
        vec![1, 1, 2, 2],
        vec![0.3, 0.0, 1.0, 0.7],
    ));
    cases
}

fn cases_auto_mask() -> Vec<CaseSpec> {
    let id = "auto_mask";
    let shape = vec![2, 2, 4, 5];
    let (name, mut rng) = random_case(id, "b2s2h4w5");
    let reprojection = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
    let identity = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
    let noise: Vec<f32> =
        (0..count(&shape)).map(|_| (TIE_NOISE_SCALE * standard_normal(&mut rng)) as f32).collect();
    let mut cases = vec![
        CaseSpec::new(name)
            .input("reprojection_errors", shape.clone(), reprojection)
            .input("identity_errors", shape, identity)
            .input("tie_noise", vec![2, 2, 4, 5], noise),
    ];
    // Zero noise, exact ties between identity and reprojection channels: identity wins
    // (mask 0). Pixel 3 has a strictly smaller reprojection error (mask 1); pixel 4 a
    // reprojection error tied with the minimum of the two identity errors (mask 0).
    let s2 = vec![1, 2, 1, 5];
    cases.push(
        CaseSpec::new("edge-zero-noise-ties")
            .input(
                "reprojection_errors",
                s2.clone(),
                vec![
                    0.5, 0.25, 0.75, 0.0625, 0.3, //
                    0.5, 0.75, 0.25, 0.5, 0.4,
                ],
            )
            .input(
                "identity_errors",
                s2.clone(),
                vec![
                    0.5, 0.25, 0.25, 0.125, 0.4, //
                    0.75, 0.25, 0.5, 0.125, 0.3,
                ],
            )
            .input("tie_noise", s2.clone(), vec![0.0; 10]),
    );
    // The source equals the target: identity errors 0 with zero noise. Masked out
    // everywhere, even where the warp is perfect too (reprojection error 0).
    cases.push(
        CaseSpec::new("edge-source-equals-target")
            .input(
                "reprojection_errors",
                s2.clone(),
                vec![
                    0.0, 0.1, 0.5, 0.0, 1.0, //
                    0.2, 0.0, 0.0, 0.3, 0.0,
                ],
            )
            .input("identity_errors", s2.clone(), vec![0.0; 10])
            .input("tie_noise", s2.clone(), vec![0.0; 10]),
    );
    // Identity == reprojection and the noise decides: negative noise keeps the identity
    // channel (mask 0), positive noise lets the reprojection win (mask 1).
    cases.push(
        CaseSpec::new("edge-noise-breaks-ties")
            .input("reprojection_errors", vec![1, 1, 1, 4], vec![0.5, 0.5, 0.0, 0.0])
            .input("identity_errors", vec![1, 1, 1, 4], vec![0.5, 0.5, 0.0, 0.0])
            .input("tie_noise", vec![1, 1, 1, 4], vec![-1e-5, 1e-5, -1e-5, 1e-5]),
    );
    cases
}

fn cases_depth_consistency() -> Vec<CaseSpec> {
    let id = "depth_consistency_mask";
    let shape = vec![2, 1, 4, 5];
    let (name, mut rng) = random_case(id, "b2h4w5");
    let warped = uniform_vec(&mut rng, count(&shape), 0.1, 80.0);
    let sampled = uniform_vec(&mut rng, count(&shape), 0.1, 80.0);
    let valid: Vec<f32> =
        (0..count(&shape)).map(|_| if uniform_f32(&mut rng) < 0.8 { 1.0 } else { 0.0 }).collect();
    let mut cases = vec![
        CaseSpec::new(name)
            .input("warped_depth", shape.clone(), warped)
            .input("sampled_depth", shape.clone(), sampled)
            .input("valid", shape, valid),
    ];
    // Equal depths (strict: 0), one float32 ulp in front (1) and behind (0), an invalid
    // pixel that is in front (0), depth behind (0) and clearly in front (1).
    let ulp_below = f32::from_bits(10.0f32.to_bits() - 1);
    let ulp_above = f32::from_bits(10.0f32.to_bits() + 1);
    let s = vec![1, 1, 2, 3];
    cases.push(
        CaseSpec::new("edge-equal-and-adjacent-depths")
            .input("warped_depth", s.clone(), vec![10.0, ulp_below, ulp_above, 5.0, 20.0, 5.0])
            .input("sampled_depth", s.clone(), vec![10.0, 10.0, 10.0, 10.0, 10.0, 10.0])
            .input("valid", s.clone(), vec![1.0, 1.0, 1.0, 0.0, 1.0, 1.0]),
    );
    // Constant depth, warped == sampled everywhere: nothing passes the strict test.
    cases.push(
        CaseSpec::new("edge-constant-depth")
            .input("warped_depth", s.clone(), vec![7.5; 6])
            .input("sampled_depth", s.clone(), vec![7.5; 6])
            .input("valid", s, vec![1.0; 6]),
    );
    cases
}

fn cases_uncertainty() -> Vec<CaseSpec> {
    let id = "uncertainty_loss";
    let shape = vec![2, 1, 4, 5];
    let (name, mut rng) = random_case(id, "b2h4w5");
    let errors = uniform_vec(&mut rng, count(&shape), 0.0, 1.0);
    // The D3VO re-implementation's range, 10 sigmoid + 0.1.
    let sigma = uniform_vec(&mut rng, count(&shape), 0.1, 10.1);
    let s = vec![1, 1, 1, 5];
    let errors_edge = vec![0.0, 0.01, 0.1, 0.5, 1.0];
    vec![
        CaseSpec::new(name).input("errors", shape.clone(), errors).input("sigma", shape, sigma),
        // Sigma at the D3VO lower bound 0.1.
        CaseSpec::new("edge-sigma-lower-bound")
            .input("errors", s.clone(), errors_edge.clone())
            .input("sigma", s.clone(), vec![0.1; 5]),
        // Tiny sigma: large but finite errors / sigma, ln sigma strongly negative.
        CaseSpec::new("edge-sigma-tiny").input("errors", s.clone(), errors_edge.clone()).input(
            "sigma",
            s.clone(),
            vec![1e-6, 1e-6, 1e-4, 1e-3, 1e-2],
        ),
        // Sigma 1: out = errors.
        CaseSpec::new("edge-sigma-one").input("errors", s.clone(), errors_edge).input(
            "sigma",
            s,
            vec![1.0; 5],
        ),
    ]
}

fn cases_sparsity() -> Vec<CaseSpec> {
    let id = "sqrt_sparsity";
    let shape = vec![2, 3, 4, 5];
    let (name, mut rng) = random_case(id, "b2c3h4w5");
    let motion = uniform_vec(&mut rng, count(&shape), -1.0, 1.0);
    let s = vec![1, 3, 2, 3];
    let mut sparse = vec![0.0; 18];
    sparse[4] = 1e-3; // one moving pixel in channel 0
    sparse[6 + 1] = -0.5; // and one in channel 1; channel 2 stays 0
    vec![
        CaseSpec::new(name).input("motion", shape, motion),
        // m = 0 everywhere: the 1e-24 keeps a / m finite and the loss is exactly 0.
        CaseSpec::new("edge-zero-field").input("motion", s.clone(), vec![0.0; 18]),
        // |t| constant per channel (a = m): loss = mean over channels of 2 sqrt(2) m.
        CaseSpec::new("edge-constant-magnitude").input(
            "motion",
            s.clone(),
            [vec![0.5; 6], vec![-0.25, 0.25, -0.25, 0.25, -0.25, 0.25], vec![0.0; 6]].concat(),
        ),
        // Sparse field with an all-zero channel.
        CaseSpec::new("edge-sparse-with-zero-channel").input("motion", s, sparse),
    ]
}

fn cases_smoothness() -> Vec<CaseSpec> {
    let id = "motion_smoothness";
    let shape = vec![2, 3, 4, 5];
    let mut cases = Vec::new();
    for (tag, wrap) in [("b2c3h4w5", false), ("b2c3h4w5-wrap", true)] {
        let (name, mut rng) = random_case(id, tag);
        let motion = uniform_vec(&mut rng, count(&shape), -1.0, 1.0);
        let case = CaseSpec::new(name).input("motion", shape.clone(), motion);
        cases.push(if wrap { case.flag("wrap_around", true) } else { case });
    }
    // A zero or constant field gives sqrt(1e-24) = 1e-12, not 0.
    let s = vec![1, 3, 3, 4];
    cases.push(CaseSpec::new("edge-zero-field").input("motion", s.clone(), vec![0.0; 36]));
    let constant = [vec![0.5; 12], vec![-2.0; 12], vec![0.0; 12]].concat();
    cases.push(CaseSpec::new("edge-constant-field").input("motion", s.clone(), constant.clone()));
    cases.push(
        CaseSpec::new("edge-constant-field-wrap")
            .input("motion", s.clone(), constant)
            .flag("wrap_around", true),
    );
    // A ramp along the columns, value 0.25 x in every channel: 0.25 when cropped; with
    // wrap_around column 0 sees the jump from the last column (-0.75).
    let ramp: Vec<f32> = (0..36).map(|i| 0.25 * (i % 4) as f32).collect();
    cases.push(CaseSpec::new("edge-column-ramp").input("motion", s.clone(), ramp.clone()));
    cases.push(
        CaseSpec::new("edge-column-ramp-wrap").input("motion", s, ramp).flag("wrap_around", true),
    );
    // The smallest shapes: 2x2 cropped to one pixel; a single row with wrap_around.
    cases.push(CaseSpec::new("edge-smallest-crop").input(
        "motion",
        vec![1, 3, 2, 2],
        vec![0.0, 1.0, 2.0, 4.0, 1.0, 1.0, 1.0, 1.0, -1.0, 0.0, 0.0, 0.0],
    ));
    cases.push(
        CaseSpec::new("edge-single-row-wrap")
            .input("motion", vec![1, 3, 1, 4], (0..12).map(|i| (i * i) as f32 * 0.1).collect())
            .flag("wrap_around", true),
    );
    cases
}
