//! Gradient checks: burn's autodiff gradient of each training function against central
//! finite differences of the SAME op run on float64 tensors (flex computes in f64 when the
//! data is f64; the first test proves it). Autodiff runs twice: in f64, compared tightly
//! (this checks the backward formulas), and in f32, the training precision, compared with a
//! tolerance for f32 rounding.

use burn::tensor::{DType, Device, Tensor, TensorData};
use monodepth_repro::backend::autodiff_device;
use monodepth_repro::ops::photometric::*;

type Op = dyn Fn(Vec<Tensor<4>>) -> Tensor<1>;

/// A rank-4 tensor on `device` holding f64 (`double`) or f32 data.
fn tensor(shape: [usize; 4], data: &[f64], double: bool, device: &Device) -> Tensor<4> {
    if double {
        Tensor::from_data(TensorData::new(data.to_vec(), shape.to_vec()), (device, DType::F64))
    } else {
        let data: Vec<f32> = data.iter().map(|v| *v as f32).collect();
        Tensor::from_data(TensorData::new(data, shape.to_vec()), (device, DType::F32))
    }
}

fn to_f64<const D: usize>(t: Tensor<D>) -> Vec<f64> {
    t.into_data().convert::<f64>().try_to_vec::<f64>().expect("float data")
}

/// Smooth test data in (0.1, 0.9), distinct values (no ties for |.| or clamp kinks).
fn data(len: usize, salt: usize) -> Vec<f64> {
    (0..len).map(|i| 0.1 + 0.8 * (((i * 7919 + salt * 104_729) % 997) as f64 / 997.0)).collect()
}

/// A fixed cotangent so that the check covers more than the all-ones direction.
fn cotangent(len: usize) -> Vec<f64> {
    (0..len).map(|i| 0.3 + 0.7 * ((i * 31 % 17) as f64 / 17.0)).collect()
}

/// sum(t * r) for the fixed cotangent r, on t's device and dtype.
fn project(t: Tensor<4>) -> Tensor<1> {
    let r = cotangent(t.dims().iter().product());
    let double = t.dtype() == DType::F64;
    let r = tensor(t.dims(), &r, double, &t.device());
    (t * r).sum()
}

/// Compares d op / d inputs[wrt] from autodiff (f64 and f32) with f64 central differences.
fn check(name: &str, inputs: &[([usize; 4], Vec<f64>)], wrt: &[usize], op: &Op, f32_tol: f64) {
    let plain = Device::flex();
    let eval = |values: &[Vec<f64>]| -> f64 {
        let tensors =
            inputs.iter().zip(values).map(|((s, _), v)| tensor(*s, v, true, &plain)).collect();
        let out = op(tensors);
        assert_eq!(out.dtype(), DType::F64, "{name}: the finite differences must run in f64");
        to_f64(out)[0]
    };
    let base: Vec<Vec<f64>> = inputs.iter().map(|(_, v)| v.clone()).collect();
    for double in [true, false] {
        let device = autodiff_device();
        let tensors: Vec<Tensor<4>> =
            inputs.iter().map(|(s, v)| tensor(*s, v, double, &device).require_grad()).collect();
        let grads = op(tensors.clone()).backward();
        for &k in wrt {
            let gradient = to_f64(tensors[k].grad(&grads).expect("a gradient"));
            for i in 0..base[k].len() {
                let h = 1e-6;
                let (mut plus, mut minus) = (base.clone(), base.clone());
                plus[k][i] += h;
                minus[k][i] -= h;
                let numeric = (eval(&plus) - eval(&minus)) / (2.0 * h);
                let tol = if double { 1e-6 } else { f32_tol };
                assert!(
                    (gradient[i] - numeric).abs() <= tol * numeric.abs().max(1.0),
                    "{name}: d/d input {k} [{i}] ({}): autodiff {} vs central difference {numeric}",
                    if double { "f64" } else { "f32" },
                    gradient[i]
                );
            }
        }
    }
}

#[test]
fn flex_really_computes_in_f64() {
    let device = Device::flex();
    let x = tensor([1, 1, 1, 1], &[1.0], true, &device);
    assert_eq!(x.dtype(), DType::F64);
    let tiny = to_f64(x.clone().add_scalar(1e-12) - x)[0];
    assert!(tiny > 0.9e-12 && tiny < 1.1e-12, "1 + 1e-12 - 1 = {tiny}: not f64");
}

#[test]
fn ssim_loss_gradient() {
    let shape = [1, 2, 3, 4];
    let op: &Op = &|t: Vec<Tensor<4>>| project(ssim_loss(t[0].clone(), t[1].clone()));
    check("ssim_loss", &[(shape, data(24, 1)), (shape, data(24, 2))], &[0, 1], op, 1e-3);
}

#[test]
fn photometric_error_gradient() {
    let shape = [1, 3, 3, 3];
    let op: &Op = &|t: Vec<Tensor<4>>| {
        project(photometric_error(t[0].clone(), t[1].clone(), PhotometricMix::default()))
    };
    check("photometric_error", &[(shape, data(27, 3)), (shape, data(27, 4))], &[0, 1], op, 1e-3);
    let l1: &Op = &|t: Vec<Tensor<4>>| {
        project(photometric_error(t[0].clone(), t[1].clone(), PhotometricMix::L1Only))
    };
    check("photometric_error/l1", &[(shape, data(27, 3)), (shape, data(27, 4))], &[0], l1, 1e-4);
}

#[test]
fn brightness_affine_gradient() {
    let op: &Op =
        &|t: Vec<Tensor<4>>| project(brightness_affine(t[0].clone(), t[1].clone(), t[2].clone()));
    let inputs = [
        ([2, 2, 2, 2], data(16, 5)),
        ([2, 1, 1, 1], vec![0.9, 1.2]),
        ([2, 1, 1, 1], vec![-0.1, 0.05]),
    ];
    check("brightness_affine", &inputs, &[0, 1, 2], op, 1e-4);
}

#[test]
fn weighted_ssim_gradient() {
    let op: &Op = &|t: Vec<Tensor<4>>| {
        let (out, avg_weight) = weighted_ssim(
            t[0].clone(),
            t[1].clone(),
            t[2].clone(),
            WEIGHTED_SSIM_C2,
            WEIGHT_EPSILON,
        );
        project(out) + project(avg_weight)
    };
    let inputs =
        [([1, 2, 4, 4], data(32, 6)), ([1, 2, 4, 4], data(32, 7)), ([1, 1, 4, 4], data(16, 8))];
    check("weighted_ssim", &inputs, &[0, 1, 2], op, 1e-3);
}

#[test]
fn mean_normalize_gradient() {
    let op: &Op = &|t: Vec<Tensor<4>>| project(mean_normalize(t[0].clone()));
    check("mean_normalize", &[([2, 1, 2, 3], data(12, 9))], &[0], op, 1e-4);
}

#[test]
fn edge_aware_smoothness_gradient() {
    let op: &Op =
        &|t: Vec<Tensor<4>>| edge_aware_smoothness(t[0].clone(), t[1].clone()).mul_scalar(3.0);
    let inputs = [([1, 1, 3, 4], data(12, 10)), ([1, 3, 3, 4], data(36, 11))];
    check("edge_aware_smoothness", &inputs, &[0, 1], op, 1e-4);
}

#[test]
fn depth_error_weight_stops_the_gradient() {
    // loss = sum(weight * warped): with the stop-gradient the gradient is exactly `weight`
    // (only the explicit factor); without it, d weight / d warped would add to it.
    let device = autodiff_device();
    let shape = [1, 1, 2, 3];
    let warped = tensor(shape, &[2.0, 3.0, 4.0, 5.0, 6.0, 7.0], false, &device).require_grad();
    let sampled = tensor(shape, &[2.5, 2.0, 6.0, 5.5, 9.0, 6.0], false, &device).require_grad();
    let valid = tensor(shape, &[1.0, 1.0, 1.0, 1.0, 0.0, 1.0], false, &device).require_grad();
    let weight = depth_error_weight(warped.clone(), sampled.clone(), valid.clone());
    let grads = (weight.clone() * warped.clone() + weight.clone()).sum().backward();
    assert_eq!(to_f64(warped.grad(&grads).expect("explicit path")), to_f64(weight));
    for (name, input) in [("sampled_depth", &sampled), ("valid", &valid)] {
        let gradient = input.grad(&grads).map(to_f64);
        assert!(
            gradient.as_ref().is_none_or(|g| g.iter().all(|v| *v == 0.0)),
            "{name}: gradient {gradient:?} through a stop-gradient weight"
        );
    }
}
