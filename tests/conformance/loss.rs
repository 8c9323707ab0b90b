//! Family `loss` (an addition to v1): its adapters turn bad input into errors that name the
//! field, never a panic, and the cases the file format cannot hold (NaN) behave as the
//! contract says.

use std::collections::BTreeMap;

use monodepth_repro::backend;
use monodepth_repro::conformance::format::ParamValue;
use monodepth_repro::conformance::registry::{self, Outputs, ParamDefault};
use monodepth_repro::error::Result;
use monodepth_repro::host::HostTensor;

/// Runs function `id` on in-memory inputs (bypassing the file reader, so NaN can get in).
fn evaluate(id: &str, params: &[(&str, f64)], inputs: &[(&str, HostTensor)]) -> Result<Outputs> {
    let spec = registry::lookup(id, "test").unwrap();
    let params: BTreeMap<String, ParamValue> =
        params.iter().map(|(k, v)| (k.to_string(), ParamValue::Number(*v))).collect();
    let inputs: BTreeMap<String, HostTensor> =
        inputs.iter().map(|(k, v)| (k.to_string(), v.clone())).collect();
    spec.evaluate(&format!("case {id}"), &params, &inputs, &backend::default_device())
}

fn t(shape: &[usize], data: &[f32]) -> HostTensor {
    HostTensor::new(shape.to_vec(), data.to_vec())
}

fn filled(shape: &[usize], value: f32) -> HostTensor {
    HostTensor::new(shape.to_vec(), vec![value; shape.iter().product()])
}

/// The error of a call that must fail; the message must contain every one of `needles`.
fn fails(result: Result<Outputs>, needles: &[&str]) {
    let error = result.expect_err("bad input must be rejected").to_string();
    for needle in needles {
        assert!(error.contains(needle), "`{needle}` not in: {error}");
    }
}

#[test]
fn brightness_inputs_are_checked() {
    let pair = |a: &[f32], b: &[f32]| vec![("a", t(&[a.len(), 1], a)), ("b", t(&[b.len(), 1], b))];
    fails(
        evaluate("invert_brightness", &[], &pair(&[1.0, 0.0], &[0.0, 0.0])),
        &["inputs.a.data[1]", "a > 0"],
    );
    fails(evaluate("invert_brightness", &[], &pair(&[-0.5], &[0.0])), &["inputs.a.data[0]"]);
    fails(evaluate("invert_brightness", &[], &pair(&[f32::NAN], &[0.0])), &["inputs.a.data[0]"]);
    // A positive a whose inverse overflows float32 is an error, not an infinite golden.
    fails(evaluate("invert_brightness", &[], &pair(&[1e-40], &[0.0])), &["inv_a"]);
    fails(evaluate("invert_brightness", &[], &pair(&[1.0, 1.0], &[0.0])), &["same shape"]);
    let wrong_rank = vec![("a", filled(&[2, 1, 1, 1], 1.0)), ("b", filled(&[2, 1, 1, 1], 0.0))];
    fails(evaluate("brightness_regularizer", &[], &wrong_rank), &["inputs.a.shape", "[_, 1]"]);
    let out = evaluate("brightness_regularizer", &[], &pair(&[3.0], &[-1.0])).unwrap();
    assert_eq!(out["loss"], HostTensor::scalar(5.0), "(3 - 1)^2 + (-1)^2, written by hand");
}

#[test]
fn dw_photometric_error_inputs_and_params_are_checked() {
    let images = |h: usize, w: usize, weight: f32| {
        vec![
            ("warped", filled(&[1, 3, h, w], 0.25)),
            ("target", filled(&[1, 3, h, w], 0.5)),
            ("weight", filled(&[1, 1, h, w], weight)),
        ]
    };
    let call = |params: &[(&str, f64)], inputs: &[(&str, HostTensor)]| {
        evaluate("dw_photometric_error", params, inputs)
    };
    fails(call(&[("ssim_weight", 1.5)], &images(3, 4, 1.0)), &["params.ssim_weight", "1.5"]);
    fails(call(&[("ssim_weight", -0.1)], &images(3, 4, 1.0)), &["params.ssim_weight"]);
    fails(call(&[("c2", 0.0)], &images(3, 4, 1.0)), &["c2 > 0"]);
    fails(call(&[("weight_epsilon", -1.0)], &images(3, 4, 1.0)), &["weight_epsilon > 0"]);
    fails(call(&[], &images(3, 4, -0.5)), &["inputs.weight.data[0]", "weight >= 0"]);
    fails(call(&[], &images(1, 4, 1.0)), &["inputs.warped.shape", "H and W >= 2"]);
    let mut two_channel_weight = images(3, 4, 1.0);
    two_channel_weight[2].1 = filled(&[1, 2, 3, 4], 1.0);
    fails(call(&[], &two_channel_weight), &["inputs.weight.shape"]);
    let mut other_target = images(3, 4, 1.0);
    other_target[1].1 = filled(&[1, 3, 3, 5], 0.5);
    fails(call(&[], &other_target), &["`warped` and `target`"]);
    // ssim_weight 0 is the L1 term alone: |0.5 - 0.25| everywhere (by hand).
    let out = call(&[("ssim_weight", 0.0)], &images(2, 2, 1.0)).unwrap();
    assert_eq!(out["out"], filled(&[1, 1, 2, 2], 0.25));
}

#[test]
fn source_reductions_check_masks_shapes_and_the_penalty() {
    let with_mask = |mask: HostTensor| vec![("errors", filled(&[1, 2, 1, 2], 0.5)), ("mask", mask)];
    for id in ["consistency_masked_mean", "penalized_min_reprojection"] {
        fails(
            evaluate(id, &[], &with_mask(t(&[1, 2, 1, 2], &[1.0, 0.5, 0.0, 1.0]))),
            &["inputs.mask.data[1]", "0.0 / 1.0"],
        );
        fails(evaluate(id, &[], &with_mask(filled(&[1, 1, 1, 2], 1.0))), &["same shape"]);
        let rank_two = [("errors", filled(&[2, 2], 0.5)), ("mask", filled(&[2, 2], 1.0))];
        fails(evaluate(id, &[], &rank_two), &["inputs.errors.shape", "[_, _, _, _]"]);
    }
    fails(
        evaluate(
            "penalized_min_reprojection",
            &[("penalty", -1.0)],
            &with_mask(filled(&[1, 2, 1, 2], 1.0)),
        ),
        &["params.penalty", "penalty >= 0"],
    );
}

#[test]
fn motion_field_and_validity_shapes_are_checked() {
    let field = |residual: &[usize], background: &[usize]| {
        vec![("residual", filled(residual, 0.1)), ("background", filled(background, 0.2))]
    };
    fails(
        evaluate("normalize_motion_field", &[], &field(&[1, 2, 2, 2], &[1, 2, 1, 1])),
        &["inputs.residual.shape"],
    );
    fails(
        evaluate("normalize_motion_field", &[], &field(&[2, 3, 2, 2], &[1, 3, 1, 1])),
        &["inputs.background.shape", "[2, 3, 1, 1]"],
    );
    fails(
        evaluate("normalize_motion_field", &[], &field(&[1, 3, 2, 2], &[1, 3, 2, 2])),
        &["inputs.background.shape"],
    );
    let validity =
        |grid: &[usize], z: &[usize]| vec![("grid", filled(grid, 0.0)), ("z", filled(z, 1.0))];
    fails(
        evaluate("projection_validity", &[], &validity(&[1, 2, 3, 3], &[1, 1, 2, 3])),
        &["inputs.grid.shape"],
    );
    fails(
        evaluate("projection_validity", &[], &validity(&[1, 2, 3, 2], &[1, 1, 3, 2])),
        &["inputs.z.shape", "[1, 1, 2, 3]"],
    );
}

/// NaN cannot appear in a golden file, so the contract's "a NaN coordinate or depth is
/// invalid" is checked here on in-memory inputs.
#[test]
fn projection_validity_treats_nan_as_invalid() {
    let nan = f32::NAN;
    // Pixels: (NaN, 0, 1), (0, NaN, 1), (0, 0, NaN), and (0, 0, 1) as the valid control.
    let grid = t(&[1, 1, 4, 2], &[nan, 0.0, 0.0, nan, 0.0, 0.0, 0.0, 0.0]);
    let z = t(&[1, 1, 1, 4], &[1.0, 1.0, nan, 1.0]);
    let out = evaluate("projection_validity", &[], &[("grid", grid), ("z", z)]).unwrap();
    assert_eq!(out["valid"], t(&[1, 1, 1, 4], &[0.0, 0.0, 0.0, 1.0]));
}

#[test]
fn the_penalty_default_is_the_trainings() {
    let spec = registry::lookup("penalized_min_reprojection", "test").unwrap();
    let (_, default) = spec.params.iter().find(|(name, _)| *name == "penalty").unwrap();
    assert_eq!(
        *default,
        ParamDefault::Number(monodepth_repro::train::loss_constants::OCCLUDED_PENALTY),
        "the training's M+D penalty changed: the contract's default is fixed within v1, so \
         update the doc comment of DEFAULT_PENALTY (and docs/contract.md), not the default"
    );
}
