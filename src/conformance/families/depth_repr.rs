//! Family `depth_repr`: depth representations and the depth-variance loss.

use super::{case_rng, outputs, random_name};
use crate::conformance::args::CaseArgs;
use crate::conformance::format::Tolerance;
use crate::conformance::registry::{CaseSpec, FunctionSpec, Outputs, ParamDefault};
use crate::determinism::uniform_vec;
use crate::error::Result;
use crate::host::HostTensor;
use crate::ops::depth_repr as ops;

const FAMILY: &str = "depth_repr";
const ONE_CHANNEL: [Option<usize>; 4] = [None, Some(1), None, None];

/// The functions of this family.
pub fn functions() -> Vec<FunctionSpec> {
    vec![
        FunctionSpec {
            id: "scaled_disparity_to_depth",
            family: FAMILY,
            inputs: &["sigmoid"],
            optional_inputs: &[],
            params: &[
                ("min_depth", ParamDefault::Number(ops::DEFAULT_MIN_DEPTH)),
                ("max_depth", ParamDefault::Number(ops::DEFAULT_MAX_DEPTH)),
            ],
            outputs: &["disp", "depth"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-6 },
            run: run_scaled_disparity,
            cases: cases_scaled_disparity,
        },
        FunctionSpec {
            id: "disparity_to_depth",
            family: FAMILY,
            inputs: &["disp"],
            optional_inputs: &[],
            params: &[],
            outputs: &["depth"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-6 },
            run: run_disparity,
            cases: cases_disparity,
        },
        FunctionSpec {
            id: "softplus_depth",
            family: FAMILY,
            inputs: &["x"],
            optional_inputs: &[],
            params: &[],
            outputs: &["depth"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-5 },
            run: run_softplus,
            cases: cases_softplus,
        },
        FunctionSpec {
            id: "depth_variance_loss",
            family: FAMILY,
            inputs: &["depth"],
            optional_inputs: &[],
            params: &[],
            outputs: &["loss"],
            tolerance: Tolerance { abs: 1e-6, rel: 1e-4 },
            run: run_variance,
            cases: cases_variance,
        },
    ]
}

fn run_scaled_disparity(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("sigmoid", &ONE_CHANNEL)?;
    let (min_depth, max_depth) = (args.number("min_depth")?, args.number("max_depth")?);
    if !(min_depth > 0.0 && min_depth < max_depth) {
        return Err(args.error(format!(
            "params: expected 0 < min_depth < max_depth, found {min_depth} and {max_depth}"
        )));
    }
    let (disp, depth) =
        ops::scaled_disparity_to_depth(args.tensor("sigmoid")?, min_depth, max_depth);
    Ok(outputs([
        ("disp", HostTensor::from_tensor(disp)),
        ("depth", HostTensor::from_tensor(depth)),
    ]))
}

fn run_disparity(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("disp", &ONE_CHANNEL)?;
    if let Some((index, value)) =
        args.host("disp")?.data.iter().enumerate().find(|(_, v)| **v <= 0.0)
    {
        return Err(args.error(format!(
            "field `inputs.disp.data[{index}]`: the contract requires disp > 0, found {value}"
        )));
    }
    let depth = ops::disparity_to_depth(args.tensor("disp")?);
    Ok(outputs([("depth", HostTensor::from_tensor(depth))]))
}

fn run_softplus(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("x", &ONE_CHANNEL)?;
    Ok(outputs([("depth", HostTensor::from_tensor(ops::softplus_depth(args.tensor("x")?)))]))
}

fn run_variance(args: &CaseArgs<'_>) -> Result<Outputs> {
    args.shaped("depth", &ONE_CHANNEL)?;
    let loss = ops::depth_variance_loss(args.tensor("depth")?);
    let loss = HostTensor::scalar_from_tensor(loss);
    if !loss.data[0].is_finite() {
        return Err(args.error(
            "inputs.depth: the depth is constant (zero variance), so the loss is infinite",
        ));
    }
    Ok(outputs([("loss", loss)]))
}

fn random(
    function: &str,
    tag: &str,
    shape: [usize; 4],
    lo: f32,
    hi: f32,
) -> (String, Vec<usize>, Vec<f32>) {
    let name = random_name(tag);
    let mut rng = case_rng(function, &name);
    let data = uniform_vec(&mut rng, shape.iter().product(), lo, hi);
    (name, shape.to_vec(), data)
}

fn cases_scaled_disparity() -> Vec<CaseSpec> {
    let id = "scaled_disparity_to_depth";
    let (name, shape, data) = random(id, "b2h5w7", [2, 1, 5, 7], 0.0, 1.0);
    let (name_range, shape_range, data_range) =
        random(id, "b1h4w6-range0.5-50", [1, 1, 4, 6], 0.0, 1.0);
    vec![
        CaseSpec::new(name).input("sigmoid", shape, data),
        CaseSpec::new(name_range)
            .input("sigmoid", shape_range, data_range)
            .number("min_depth", 0.5)
            .number("max_depth", 50.0),
        // The reference test vectors of reference-semantics.md 1.1, saturation included.
        CaseSpec::new("edge-reference-vectors").input(
            "sigmoid",
            vec![1, 1, 1, 5],
            vec![0.0, 0.25, 0.5, 0.75, 1.0],
        ),
        CaseSpec::new("edge-constant").input("sigmoid", vec![1, 1, 2, 3], vec![0.3; 6]),
    ]
}

fn cases_disparity() -> Vec<CaseSpec> {
    let (name, shape, data) = random("disparity_to_depth", "b2h4w5", [2, 1, 4, 5], 0.01, 10.0);
    vec![
        CaseSpec::new(name).input("disp", shape, data),
        CaseSpec::new("edge-limits").input(
            "disp",
            vec![1, 1, 1, 6],
            vec![1e-3, 0.01, 0.1, 1.0, 10.0, 1e3],
        ),
    ]
}

fn cases_softplus() -> Vec<CaseSpec> {
    let (name, shape, data) = random("softplus_depth", "b2h4w5", [2, 1, 4, 5], -10.0, 10.0);
    vec![
        CaseSpec::new(name).input("x", shape, data),
        // Both sides of the threshold, and |x| up to 100.
        CaseSpec::new("edge-threshold-and-extremes").input(
            "x",
            vec![1, 1, 2, 6],
            vec![-100.0, -30.0, -1.0, 0.0, 1.0, 19.99, 20.0, 20.01, 30.0, 50.0, 88.0, 100.0],
        ),
    ]
}

fn cases_variance() -> Vec<CaseSpec> {
    let (name, shape, data) = random("depth_variance_loss", "b2h4w6", [2, 1, 4, 6], 1.0, 80.0);
    vec![
        CaseSpec::new(name).input("depth", shape, data),
        // Depth 1 and 3 in equal shares: mean 2, normalised values 0.5 and 1.5, var 0.25, loss 4.
        CaseSpec::new("edge-two-values").input("depth", vec![1, 1, 2, 2], vec![1.0, 3.0, 3.0, 1.0]),
        // Scaling the depth does not change the loss (same values times 10).
        CaseSpec::new("edge-two-values-scaled").input(
            "depth",
            vec![1, 1, 2, 2],
            vec![10.0, 30.0, 30.0, 10.0],
        ),
    ]
}
