//! Family `metrics`: the evaluation mask, median scaling and the seven depth errors.

use super::{case_rng, outputs, random_name};
use crate::conformance::args::CaseArgs;
use crate::conformance::format::Tolerance;
use crate::conformance::registry::{CaseSpec, FunctionSpec, Outputs, ParamDefault};
use crate::determinism::uniform_vec;
use crate::error::Result;
use crate::host::HostTensor;
use crate::ops::metrics::{self as ops, Crop, EVAL_MAX_DEPTH, EVAL_MIN_DEPTH};

const FAMILY: &str = "metrics";
const DEPTH_RANGE: [(&str, ParamDefault); 2] = [
    ("min_depth", ParamDefault::Number(EVAL_MIN_DEPTH as f64)),
    ("max_depth", ParamDefault::Number(EVAL_MAX_DEPTH as f64)),
];

/// The functions of this family.
pub fn functions() -> Vec<FunctionSpec> {
    vec![
        FunctionSpec {
            id: "eval_mask",
            family: FAMILY,
            inputs: &["gt_depth"],
            optional_inputs: &[],
            params: &[
                ("crop", ParamDefault::Choice(&["garg", "none"])),
                DEPTH_RANGE[0],
                DEPTH_RANGE[1],
            ],
            outputs: &["mask"],
            tolerance: Tolerance { abs: 0.0, rel: 0.0 },
            run: run_eval_mask,
            cases: cases_eval_mask,
        },
        FunctionSpec {
            id: "median_scaling",
            family: FAMILY,
            inputs: &["gt", "pred"],
            optional_inputs: &[],
            params: &DEPTH_RANGE,
            outputs: &["ratio", "scaled"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-6 },
            run: run_median_scaling,
            cases: cases_median_scaling,
        },
        FunctionSpec {
            id: "depth_errors",
            family: FAMILY,
            inputs: &["gt", "pred"],
            optional_inputs: &[],
            params: &[],
            outputs: &["errors"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-5 },
            run: run_depth_errors,
            cases: cases_depth_errors,
        },
    ]
}

fn depth_range(args: &CaseArgs<'_>) -> Result<(f32, f32)> {
    let (lo, hi) = (args.number("min_depth")?, args.number("max_depth")?);
    if lo >= 0.0 && lo < hi {
        Ok((lo as f32, hi as f32))
    } else {
        Err(args.error(format!("params: expected 0 <= min_depth < max_depth, found {lo} and {hi}")))
    }
}

fn run_eval_mask(args: &CaseArgs<'_>) -> Result<Outputs> {
    let shape = args.shaped("gt_depth", &[None, None])?;
    let crop = match args.choice("crop")? {
        "garg" => Crop::Garg,
        _ => Crop::None,
    };
    let (lo, hi) = depth_range(args)?;
    let mask = ops::eval_mask(&args.host("gt_depth")?.data, shape[0], shape[1], crop, lo, hi);
    let mask = mask.into_iter().map(|m| m as u8 as f32).collect();
    Ok(outputs([("mask", HostTensor::new(shape, mask))]))
}

/// Checks that `gt` and `pred` are non-empty vectors of equal length with positive values.
fn valid_pixels<'a>(args: &'a CaseArgs<'_>) -> Result<(&'a [f32], &'a [f32])> {
    let n = args.shaped("gt", &[None])?[0];
    args.shaped("pred", &[Some(n)])?;
    let (gt, pred) = (&args.host("gt")?.data, &args.host("pred")?.data);
    for (name, values) in [("gt", gt), ("pred", pred)] {
        if let Some((index, value)) = values.iter().enumerate().find(|(_, v)| **v <= 0.0) {
            return Err(args.error(format!(
                "field `inputs.{name}.data[{index}]`: valid pixels must be > 0, found {value}"
            )));
        }
    }
    Ok((gt, pred))
}

fn run_median_scaling(args: &CaseArgs<'_>) -> Result<Outputs> {
    let (gt, pred) = valid_pixels(args)?;
    let (lo, hi) = depth_range(args)?;
    let (ratio, scaled) = ops::median_scaling(gt, pred, lo, hi);
    Ok(outputs([
        ("ratio", HostTensor::scalar(ratio)),
        ("scaled", HostTensor::new(vec![scaled.len()], scaled)),
    ]))
}

fn run_depth_errors(args: &CaseArgs<'_>) -> Result<Outputs> {
    let (gt, pred) = valid_pixels(args)?;
    let errors = ops::depth_errors(gt, pred).to_array().to_vec();
    Ok(outputs([("errors", HostTensor::new(vec![7], errors))]))
}

fn random_vec(function: &str, name: &str, count: usize, lo: f32, hi: f32) -> Vec<f32> {
    uniform_vec(&mut case_rng(function, name), count, lo, hi)
}

fn cases_eval_mask() -> Vec<CaseSpec> {
    let id = "eval_mask";
    let name = random_name("h37w124");
    let mut gt = random_vec(id, &name, 37 * 124, -20.0, 100.0);
    // About a sixth of the pixels invalid (0), as in sparse LiDAR ground truth.
    gt.iter_mut().for_each(|v| *v = v.max(0.0));
    let name_none = random_name("h6w9-crop-none");
    let gt_none: Vec<f32> =
        random_vec(id, &name_none, 54, -20.0, 100.0).into_iter().map(|v| v.max(0.0)).collect();
    vec![
        CaseSpec::new(name).input("gt_depth", vec![37, 124], gt),
        CaseSpec::new(name_none).input("gt_depth", vec![6, 9], gt_none).choice("crop", "none"),
        // Values at and beside both strict bounds.
        CaseSpec::new("edge-bounds").choice("crop", "none").input(
            "gt_depth",
            vec![2, 4],
            vec![0.0, 1e-3, 1.0001e-3, 1.0, 79.99, 80.0, 80.01, 1000.0],
        ),
    ]
}

fn cases_median_scaling() -> Vec<CaseSpec> {
    let id = "median_scaling";
    let mut cases = Vec::new();
    for (tag, n) in [("n31-odd", 31), ("n40-even", 40)] {
        let name = random_name(tag);
        let gt = random_vec(id, &name, n, 1.0, 80.0);
        let pred = random_vec(id, &format!("{name}/pred"), n, 0.01, 1.0);
        cases.push(CaseSpec::new(name).input("gt", vec![n], gt).input("pred", vec![n], pred));
    }
    // Median ratio 10: the smallest prediction falls below 1e-3 and the largest above 80
    // after scaling, so both clamps act.
    cases.push(
        CaseSpec::new("edge-clamp-limits")
            .input("gt", vec![5], vec![5.0, 10.0, 20.0, 30.0, 40.0])
            .input("pred", vec![5], vec![1e-5, 0.5, 1.0, 2.0, 9.0]),
    );
    cases
}

fn cases_depth_errors() -> Vec<CaseSpec> {
    let id = "depth_errors";
    let name = random_name("n50");
    let gt = random_vec(id, &name, 50, 1.0, 80.0);
    let pred = random_vec(id, &format!("{name}/pred"), 50, 1.0, 80.0);
    let perfect = random_vec(id, "edge-perfect", 12, 1.0, 80.0);
    vec![
        CaseSpec::new(name).input("gt", vec![50], gt).input("pred", vec![50], pred),
        CaseSpec::new("edge-perfect").input("gt", vec![12], perfect.clone()).input(
            "pred",
            vec![12],
            perfect,
        ),
        // Ratios exactly at 1.25, 1.5625 and 1.953125 (strict <: they fail a1, a2, a3 in turn)
        // and just inside them.
        CaseSpec::new("edge-thresholds")
            .input("gt", vec![6], vec![1.25, 1.5625, 1.953125, 1.2499, 1.5624, 1.9531])
            .input("pred", vec![6], vec![1.0; 6]),
    ]
}
