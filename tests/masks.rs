//! Family `masks`: properties, gradient checks, bad input and a snapshot (the goldens are
//! checked in conformance).

use std::collections::BTreeMap;

use burn::tensor::{Bool, DType, Device, Tensor, TensorData};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::conformance::format::ParamValue;
use monodepth_repro::conformance::registry::lookup;
use monodepth_repro::host::HostTensor;
use monodepth_repro::ops::masks::*;
use proptest::prelude::*;

use crate::common::{round_sig, tensor4, values};

fn config() -> ProptestConfig {
    ProptestConfig { cases: 32, ..ProptestConfig::default() }
}

/// Values on a coarse grid, so that exact ties between channels are frequent.
fn coarse(len: usize) -> impl Strategy<Value = Vec<f32>> {
    prop::collection::vec((0u8..4).prop_map(|k| k as f32 * 0.25), len)
}

fn bool4(shape: [usize; 4], data: Vec<bool>, device: &Device) -> Tensor<4, Bool> {
    Tensor::from_data(TensorData::new(data, shape.to_vec()), device)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn min_reprojection_is_the_first_minimum(sources in 1usize..5, errors in coarse(4 * 6)) {
        let pixels = 6;
        let errors = errors[..sources * pixels].to_vec();
        let (min, argmin) = min_reprojection(tensor4([1, sources, 1, pixels], errors.clone(), &default_device()));
        let (min, argmin) = (values(min), values(argmin));
        for p in 0..pixels {
            let channel = |s: usize| errors[s * pixels + p];
            let first = argmin[p] as usize;
            prop_assert_eq!(argmin[p], first as f32);
            prop_assert!(first < sources);
            prop_assert_eq!(min[p], channel(first));
            for s in 0..sources {
                prop_assert!(min[p] <= channel(s), "min {} > channel {} = {}", min[p], s, channel(s));
                if s < first {
                    prop_assert!(channel(s) > min[p], "channel {} ties earlier than argmin {}", s, first);
                }
            }
        }
    }

    #[test]
    fn auto_mask_is_zero_where_the_source_equals_the_target(reprojection in prop::collection::vec(0.0f32..1.0, 2 * 6)) {
        let device = default_device();
        let shape = [1, 2, 2, 3];
        let zeros = vec![0.0; 12];
        let (loss_map, mask) = auto_mask(
            tensor4(shape, reprojection, &device),
            tensor4(shape, zeros.clone(), &device),
            tensor4(shape, zeros, &device),
        );
        prop_assert_eq!(values(mask), vec![0.0; 6]);
        prop_assert_eq!(values(loss_map), vec![0.0; 6]);
    }

    #[test]
    fn auto_mask_agrees_with_min_over_the_concatenation(
        reprojection in coarse(12),
        identity in coarse(12),
        noise in prop::collection::vec(prop_oneof![Just(0.0f32), -1e-5f32..1e-5], 12),
    ) {
        let device = default_device();
        let shape = [1, 2, 2, 3];
        let (loss_map, mask) = auto_mask(
            tensor4(shape, reprojection.clone(), &device),
            tensor4(shape, identity.clone(), &device),
            tensor4(shape, noise.clone(), &device),
        );
        // monodepth2's rule, written out: cat(identity + noise, reprojection), first argmin,
        // mask = argmin >= S.
        let noisy: Vec<f32> = identity.iter().zip(&noise).map(|(i, n)| i + n).collect();
        let combined = [noisy, reprojection].concat();
        let (min, argmin) = min_reprojection(tensor4([1, 4, 2, 3], combined, &device));
        let expected_mask: Vec<f32> = values(argmin).iter().map(|a| if *a >= 2.0 { 1.0 } else { 0.0 }).collect();
        prop_assert_eq!(values(mask), expected_mask);
        prop_assert_eq!(values(loss_map), values(min));
    }

    #[test]
    fn depth_consistency_is_valid_and_strictly_in_front(
        warped in coarse(8),
        sampled in coarse(8),
        valid in prop::collection::vec(any::<bool>(), 8),
    ) {
        let device = default_device();
        let shape = [2, 1, 2, 2];
        let mask = values(depth_consistency_mask(
            tensor4(shape, warped.clone(), &device),
            tensor4(shape, sampled.clone(), &device),
            bool4(shape, valid.clone(), &device),
        ));
        for i in 0..8 {
            let expected = valid[i] && warped[i] < sampled[i];
            prop_assert_eq!(mask[i], if expected { 1.0 } else { 0.0 });
        }
    }

    #[test]
    fn uncertainty_at_sigma_one_equals_the_errors(errors in prop::collection::vec(0.0f32..10.0, 6)) {
        let device = default_device();
        let out = uncertainty_loss(tensor4([1, 1, 2, 3], errors.clone(), &device), tensor4([1, 1, 2, 3], vec![1.0; 6], &device));
        prop_assert_eq!(values(out), errors);
    }

    #[test]
    fn sparsity_is_non_negative_and_minimal_at_zero(motion in prop::collection::vec(-2.0f32..2.0, 3 * 4)) {
        let device = default_device();
        let at_zero = values(sqrt_sparsity(tensor4([1, 3, 2, 2], vec![0.0; 12], &device)))[0];
        let loss = values(sqrt_sparsity(tensor4([1, 3, 2, 2], motion.clone(), &device)))[0];
        prop_assert_eq!(at_zero, 0.0);
        prop_assert!(loss.is_finite() && loss >= at_zero);
        if motion.iter().any(|v| *v != 0.0) {
            prop_assert!(loss > 0.0);
        }
    }

    #[test]
    fn smoothness_of_a_constant_field_is_sqrt_eps(
        level in prop::collection::vec(-5.0f32..5.0, 3),
        h in 2usize..4,
        w in 2usize..4,
        wrap in any::<bool>(),
    ) {
        let data: Vec<f32> = level.iter().flat_map(|v| std::iter::repeat_n(*v, h * w)).collect();
        let boundary = if wrap { Boundary::Wrap } else { Boundary::Crop };
        let loss = values(motion_smoothness(tensor4([1, 3, h, w], data, &default_device()), boundary))[0];
        // sqrt(1e-24 + 0) = 1e-12: zero up to the reference's epsilon.
        prop_assert!((loss - 1e-12).abs() <= 1e-18, "loss {}", loss);
    }
}

#[test]
fn uncertainty_commutes_with_the_minimum_over_sources() {
    // sigma [B,1,H,W] broadcasts over the sources; x/sigma + ln sigma is increasing in x, so
    // applying it before or after the minimum gives the same map.
    let device = default_device();
    let errors = vec![0.3, 0.9, 0.0, 0.5, 0.2, 0.7, 0.4, 0.5];
    let sigma = vec![0.1, 2.0, 1.0, 7.5];
    let before = uncertainty_loss(
        tensor4([1, 2, 1, 4], errors.clone(), &device),
        tensor4([1, 1, 1, 4], sigma.clone(), &device),
    );
    let (before, _) = min_reprojection(before);
    let (min, _) = min_reprojection(tensor4([1, 2, 1, 4], errors, &device));
    let after = uncertainty_loss(min, tensor4([1, 1, 1, 4], sigma, &device));
    assert_eq!(values(before), values(after));
}

#[test]
fn tie_gradient_goes_to_the_first_minimum_only() {
    let device = autodiff_device();
    let errors = tensor4([1, 3, 1, 1], vec![0.5, 0.5, 0.5], &device).require_grad();
    let (min, _) = min_reprojection(errors.clone());
    let grads = min.sum().backward();
    assert_eq!(values(errors.grad(&grads).unwrap()), vec![1.0, 0.0, 0.0]);
    // auto_mask with zero noise and a tie: the identity channel wins and gets the gradient.
    let reprojection = tensor4([1, 1, 1, 1], vec![0.25], &device).require_grad();
    let identity = tensor4([1, 1, 1, 1], vec![0.25], &device).require_grad();
    let noise = tensor4([1, 1, 1, 1], vec![0.0], &device);
    let (loss_map, mask) = auto_mask(reprojection.clone(), identity.clone(), noise);
    assert_eq!(values(mask.clone()), vec![0.0]);
    let grads = loss_map.sum().backward();
    assert_eq!(values(identity.grad(&grads).unwrap()), vec![1.0]);
    assert_eq!(values(reprojection.grad(&grads).unwrap()), vec![0.0]);
}

// ---- Gradient checks: autodiff in f64 against f64 central differences -------------------

const STEP: f64 = 1e-6;

/// A rank-4 f64 tensor on `device` (without the explicit dtype, `from_data` converts to the
/// device's default float type, f32; [`scalar_f64`] checks the result).
fn tensor64(shape: [usize; 4], data: &[f64], device: &Device) -> Tensor<4> {
    Tensor::from_data(TensorData::new(data.to_vec(), shape.to_vec()), (device, DType::F64))
}

/// The value of a one-element tensor, asserting that it was computed in f64.
fn scalar_f64(t: Tensor<1>) -> f64 {
    assert_eq!(t.dtype(), DType::F64, "the gradient check must run in f64");
    t.into_data().try_to_vec::<f64>().unwrap()[0]
}

/// Autodiff gradient of `f` at `x` (all inputs f64) and the central differences of `f`,
/// for the input `wrt`; returns both.
fn gradients(
    f: &dyn Fn(&[Tensor<4>]) -> Tensor<1>,
    shapes: &[[usize; 4]],
    inputs: &[Vec<f64>],
    wrt: usize,
) -> (Vec<f64>, Vec<f64>) {
    let ad = autodiff_device();
    let tracked: Vec<Tensor<4>> = shapes
        .iter()
        .zip(inputs)
        .enumerate()
        .map(|(i, (s, d))| {
            let t = tensor64(*s, d, &ad);
            if i == wrt { t.require_grad() } else { t }
        })
        .collect();
    let out = f(&tracked);
    assert_eq!(out.dtype(), DType::F64);
    let grads = out.backward();
    let autodiff: Vec<f64> = tracked[wrt].grad(&grads).unwrap().into_data().try_to_vec().unwrap();

    let plain = Device::flex();
    let eval = |data: &[Vec<f64>]| {
        let ts: Vec<Tensor<4>> =
            shapes.iter().zip(data).map(|(s, d)| tensor64(*s, d, &plain)).collect();
        scalar_f64(f(&ts))
    };
    let numeric = (0..inputs[wrt].len())
        .map(|k| {
            let mut plus = inputs.to_vec();
            let mut minus = inputs.to_vec();
            plus[wrt][k] += STEP;
            minus[wrt][k] -= STEP;
            (eval(&plus) - eval(&minus)) / (2.0 * STEP)
        })
        .collect();
    (autodiff, numeric)
}

fn assert_close(what: &str, autodiff: &[f64], numeric: &[f64]) {
    assert_eq!(autodiff.len(), numeric.len());
    for (k, (a, n)) in autodiff.iter().zip(numeric).enumerate() {
        assert!(
            (a - n).abs() <= 1e-6 * n.abs().max(1.0),
            "{what}: d/dx{k}: autodiff {a} vs numeric {n}"
        );
    }
}

/// A weighted sum of a map, so every output pixel enters the check with its own weight.
fn weighted(map: Tensor<4>, weights: &[f64]) -> Tensor<1> {
    let w = tensor64(map.dims(), weights, &map.device());
    map.mul(w).sum()
}

/// Distinct values in `(0.1, 2)` without ties closer than 1e-3 (the minimum is smooth there).
fn spread(n: usize, seed: u64) -> Vec<f64> {
    (0..n)
        .map(|i| 0.1 + ((i as u64 * 7919 + seed * 104729) % 1000) as f64 * 1.9e-3 + i as f64 * 1e-6)
        .collect()
}

#[test]
fn min_reprojection_gradient_matches_finite_differences() {
    let errors = spread(3 * 4, 1);
    let weights = spread(4, 2);
    let f = |x: &[Tensor<4>]| weighted(min_reprojection(x[0].clone()).0, &weights);
    let (a, n) = gradients(&f, &[[1, 3, 2, 2]], &[errors], 0);
    assert_close("min_reprojection", &a, &n);
    assert!(a.iter().filter(|g| **g != 0.0).count() == 4, "one winner per pixel: {a:?}");
}

#[test]
fn auto_mask_loss_map_gradient_matches_finite_differences() {
    let shape = [1, 2, 2, 2];
    let inputs = vec![spread(8, 3), spread(8, 4), spread(8, 5).iter().map(|v| v * 1e-3).collect()];
    let weights = spread(4, 6);
    let f =
        |x: &[Tensor<4>]| weighted(auto_mask(x[0].clone(), x[1].clone(), x[2].clone()).0, &weights);
    for (wrt, name) in [(0, "reprojection_errors"), (1, "identity_errors"), (2, "tie_noise")] {
        let (a, n) = gradients(&f, &[shape; 3], &inputs, wrt);
        assert_close(name, &a, &n);
    }
}

#[test]
fn uncertainty_loss_gradient_matches_finite_differences() {
    let shape = [1, 1, 2, 3];
    let errors = spread(6, 7);
    let sigma: Vec<f64> = spread(6, 8).iter().map(|v| v * 5.0).collect();
    let weights = spread(6, 9);
    let f = |x: &[Tensor<4>]| weighted(uncertainty_loss(x[0].clone(), x[1].clone()), &weights);
    for (wrt, name) in [(0, "errors"), (1, "sigma")] {
        let (a, n) = gradients(&f, &[shape; 2], &[errors.clone(), sigma.clone()], wrt);
        assert_close(name, &a, &n);
    }
}

#[test]
fn motion_smoothness_gradient_matches_finite_differences() {
    let motion: Vec<f64> = spread(3 * 9, 10).iter().map(|v| v - 1.0).collect();
    for boundary in [Boundary::Crop, Boundary::Wrap] {
        let f = |x: &[Tensor<4>]| motion_smoothness(x[0].clone(), boundary);
        let (a, n) = gradients(&f, &[[1, 3, 3, 3]], std::slice::from_ref(&motion), 0);
        assert_close(&format!("motion_smoothness {boundary:?}"), &a, &n);
    }
}

/// The sparsity with `m` held at `frozen` (per channel): what the stop-gradient differentiates.
fn sparsity_frozen(motion: &[f64], frozen: &[f64], hw: usize) -> f64 {
    let terms = motion.iter().enumerate().map(|(k, t)| {
        let m = frozen[k / hw];
        2.0 * m * (t.abs() / (m + 1e-24) + 1.0).sqrt()
    });
    terms.sum::<f64>() / motion.len() as f64
}

#[test]
fn sqrt_sparsity_gradient_holds_the_mean_fixed() {
    let (shape, hw) = ([1, 3, 2, 2], 4);
    let motion: Vec<f64> =
        spread(12, 11).iter().enumerate().map(|(i, v)| if i % 3 == 0 { -v } else { *v }).collect();
    let mean = |m: &[f64]| -> Vec<f64> {
        m.chunks(hw).map(|c| c.iter().map(|v| v.abs()).sum::<f64>() / hw as f64).collect()
    };
    let frozen = mean(&motion);
    // The op itself in f64 equals the host formula.
    let value = scalar_f64(sqrt_sparsity(tensor64(shape, &motion, &Device::flex())));
    assert!((value - sparsity_frozen(&motion, &frozen, hw)).abs() <= 1e-12);

    let f = |x: &[Tensor<4>]| sqrt_sparsity(x[0].clone());
    let (autodiff, full) = gradients(&f, &[shape], std::slice::from_ref(&motion), 0);
    // Oracle: central differences with m frozen at the unperturbed field.
    let held: Vec<f64> = (0..motion.len())
        .map(|k| {
            let (mut plus, mut minus) = (motion.clone(), motion.clone());
            plus[k] += STEP;
            minus[k] -= STEP;
            (sparsity_frozen(&plus, &frozen, hw) - sparsity_frozen(&minus, &frozen, hw))
                / (2.0 * STEP)
        })
        .collect();
    assert_close("sqrt_sparsity (m stop-gradient)", &autodiff, &held);
    // And the check can fail: letting m move changes the derivative noticeably.
    let gap = autodiff.iter().zip(&full).map(|(a, f)| (a - f).abs()).fold(0.0, f64::max);
    assert!(gap > 1e-3, "the stop-gradient must matter here, largest gap {gap}");
}

#[test]
fn sqrt_sparsity_of_a_zero_field_has_zero_finite_gradient() {
    let device = autodiff_device();
    let motion = tensor4([1, 3, 2, 2], vec![0.0; 12], &device).require_grad();
    let loss = sqrt_sparsity(motion.clone());
    let grads = loss.clone().backward();
    assert_eq!(values(loss), vec![0.0]);
    let gradient = values(motion.grad(&grads).unwrap());
    assert!(gradient.iter().all(|g| *g == 0.0), "{gradient:?}");
}

// ---- Contract violations: ops panic naming function and shapes; adapters return errors ----

#[test]
#[should_panic(
    expected = "auto_mask: `reprojection_errors` and `identity_errors` must have the same shape, found [1, 2, 1, 1] and [1, 1, 1, 1]"
)]
fn auto_mask_panics_on_mismatched_shapes() {
    let device = default_device();
    let _ = auto_mask(
        tensor4([1, 2, 1, 1], vec![0.0; 2], &device),
        tensor4([1, 1, 1, 1], vec![0.0], &device),
        tensor4([1, 1, 1, 1], vec![0.0], &device),
    );
}

#[test]
#[should_panic(expected = "motion_smoothness: `motion` must have 3 channel(s)")]
fn motion_smoothness_panics_on_wrong_channels() {
    let _ =
        motion_smoothness(tensor4([1, 2, 2, 2], vec![0.0; 8], &default_device()), Boundary::Crop);
}

#[test]
#[should_panic(
    expected = "motion_smoothness: cropping needs H >= 2 and W >= 2, found shape [1, 3, 1, 4]"
)]
fn motion_smoothness_panics_when_cropping_a_single_row() {
    let _ =
        motion_smoothness(tensor4([1, 3, 1, 4], vec![0.0; 12], &default_device()), Boundary::Crop);
}

fn evaluate(
    id: &str,
    inputs: &[(&str, Vec<usize>, Vec<f32>)],
    params: &[(&str, ParamValue)],
) -> String {
    let spec = lookup(id, "test").unwrap();
    let inputs: BTreeMap<String, HostTensor> = inputs
        .iter()
        .map(|(n, s, d)| (n.to_string(), HostTensor::new(s.clone(), d.clone())))
        .collect();
    let params: BTreeMap<String, ParamValue> =
        params.iter().map(|(n, v)| (n.to_string(), v.clone())).collect();
    match spec.evaluate("case masks/test", &params, &inputs, &default_device()) {
        Ok(_) => panic!("{id}: the bad input was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn adapters_reject_bad_input_with_clear_errors() {
    let s = vec![1, 1, 1, 2];
    let error = evaluate(
        "uncertainty_loss",
        &[("errors", s.clone(), vec![0.1, 0.2]), ("sigma", s.clone(), vec![0.5, 0.0])],
        &[],
    );
    assert!(
        error.contains("inputs.sigma.data[1]")
            && error.contains("sigma > 0")
            && error.contains("found 0"),
        "{error}"
    );
    let error = evaluate(
        "uncertainty_loss",
        &[("errors", s.clone(), vec![0.1, 0.2]), ("sigma", s.clone(), vec![-1.0, 1.0])],
        &[],
    );
    assert!(error.contains("inputs.sigma.data[0]") && error.contains("found -1"), "{error}");
    let error = evaluate(
        "uncertainty_loss",
        &[("errors", s.clone(), vec![1e30, 0.2]), ("sigma", s.clone(), vec![1e-30, 1.0])],
        &[],
    );
    assert!(error.contains("overflows"), "{error}");
    let error = evaluate(
        "uncertainty_loss",
        &[
            ("errors", vec![1, 2, 1, 1], vec![0.1, 0.2]),
            ("sigma", vec![1, 2, 1, 1], vec![1.0, 1.0]),
        ],
        &[],
    );
    assert!(error.contains("inputs.errors.shape") && error.contains("[_, 1, _, _]"), "{error}");
    let error = evaluate(
        "depth_consistency_mask",
        &[
            ("warped_depth", s.clone(), vec![1.0, 2.0]),
            ("sampled_depth", s.clone(), vec![2.0, 1.0]),
            ("valid", s.clone(), vec![1.0, 0.5]),
        ],
        &[],
    );
    assert!(error.contains("inputs.valid.data[1]") && error.contains("0.0 / 1.0"), "{error}");
    let error = evaluate(
        "auto_mask",
        &[
            ("reprojection_errors", vec![1, 2, 1, 1], vec![0.0; 2]),
            ("identity_errors", vec![1, 1, 1, 1], vec![0.0]),
            ("tie_noise", vec![1, 2, 1, 1], vec![0.0; 2]),
        ],
        &[],
    );
    assert!(
        error.contains("same shape")
            && error.contains("[1, 2, 1, 1]")
            && error.contains("[1, 1, 1, 1]"),
        "{error}"
    );
    let error = evaluate("sqrt_sparsity", &[("motion", vec![1, 2, 2, 2], vec![0.0; 8])], &[]);
    assert!(error.contains("inputs.motion.shape") && error.contains("[_, 3, _, _]"), "{error}");
    let error = evaluate("motion_smoothness", &[("motion", vec![1, 3, 1, 4], vec![0.0; 12])], &[]);
    assert!(error.contains("at least 2") && error.contains("[1, 3, 1, 4]"), "{error}");
    let error = evaluate(
        "motion_smoothness",
        &[("motion", vec![1, 3, 2, 2], vec![0.0; 12])],
        &[("wrap_around", ParamValue::Number(1.0))],
    );
    assert!(error.contains("params.wrap_around") && error.contains("boolean"), "{error}");
}

#[test]
fn snapshot() {
    let device = default_device();
    let mut out = String::new();
    // Three channels, six pixels with exact ties (as in the golden edge case).
    let ties = vec![
        0.5, 0.25, 0.75, 0.75, 0.125, 0.0, //
        0.5, 0.25, 0.5, 0.875, 0.375, 0.0, //
        0.5, 0.625, 0.5, 0.75, 0.0625, 0.0,
    ];
    let (min, argmin) = min_reprojection(tensor4([1, 3, 1, 6], ties, &device));
    out.push_str(&format!(
        "min_reprojection ties: min {:?} argmin {:?}\n",
        values(min),
        values(argmin)
    ));
    let (loss_map, mask) = auto_mask(
        tensor4([1, 1, 1, 4], vec![0.0, 0.5, 0.25, 0.5], &device),
        tensor4([1, 1, 1, 4], vec![0.0, 0.5, 0.5, 0.5], &device),
        tensor4([1, 1, 1, 4], vec![0.0, 0.0, 0.0, 1e-5], &device),
    );
    let rounded =
        |v: Vec<f32>| v.into_iter().map(|x| round_sig(x, 7)).collect::<Vec<_>>().join(", ");
    out.push_str(&format!(
        "auto_mask: loss_map [{}] mask {:?}\n",
        rounded(values(loss_map)),
        values(mask)
    ));
    let depth = depth_consistency_mask(
        tensor4([1, 1, 1, 4], vec![1.0, 2.0, 3.0, 1.0], &device),
        tensor4([1, 1, 1, 4], vec![2.0, 2.0, 2.0, 2.0], &device),
        bool4([1, 1, 1, 4], vec![true, true, true, false], &device),
    );
    out.push_str(&format!("depth_consistency_mask: {:?}\n", values(depth)));
    let sigma = vec![0.1, 1.0, 10.1, 1e-3];
    let uncertainty = uncertainty_loss(
        tensor4([1, 1, 1, 4], vec![0.5; 4], &device),
        tensor4([1, 1, 1, 4], sigma, &device),
    );
    out.push_str(&format!(
        "uncertainty_loss(0.5, [0.1, 1, 10.1, 1e-3]): [{}]\n",
        rounded(values(uncertainty))
    ));
    let field: Vec<f32> = (0..27).map(|i| ((i * 7) % 11) as f32 * 0.1 - 0.5).collect();
    let sparsity = values(sqrt_sparsity(tensor4([1, 3, 3, 3], field.clone(), &device)))[0];
    let zero = values(sqrt_sparsity(tensor4([1, 3, 3, 3], vec![0.0; 27], &device)))[0];
    out.push_str(&format!(
        "sqrt_sparsity: field {} zero {}\n",
        round_sig(sparsity, 7),
        round_sig(zero, 7)
    ));
    for boundary in [Boundary::Crop, Boundary::Wrap] {
        let loss =
            values(motion_smoothness(tensor4([1, 3, 3, 3], field.clone(), &device), boundary))[0];
        out.push_str(&format!("motion_smoothness {boundary:?}: {}\n", round_sig(loss, 7)));
    }
    crate::snapshot!("masks", out);
}
