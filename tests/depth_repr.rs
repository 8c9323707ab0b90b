//! Family `depth_repr`: properties and a snapshot (the goldens are checked in conformance).

use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::ops::depth_repr::*;
use proptest::prelude::*;

use crate::common::{round_sig, tensor4, values};

fn config() -> ProptestConfig {
    ProptestConfig { cases: 48, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn scaled_depth_is_positive_within_range_and_monotone(mut sigmoid in prop::collection::vec(0.0f32..=1.0, 2..24)) {
        sigmoid.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let n = sigmoid.len();
        let (disp, depth) = scaled_disparity_to_depth(tensor4([1, 1, 1, n], sigmoid, &default_device()), 0.1, 100.0);
        let (disp, depth) = (values(disp), values(depth));
        for pair in disp.windows(2) {
            prop_assert!(pair[0] <= pair[1], "disparity must grow with the sigmoid");
        }
        for pair in depth.windows(2) {
            prop_assert!(pair[0] >= pair[1], "depth must fall as the sigmoid grows");
        }
        for d in depth {
            prop_assert!(d > 0.0 && (0.1..=100.0).contains(&d), "depth {} outside [0.1, 100]", d);
        }
    }

    #[test]
    fn plain_disparity_inverts(disp in prop::collection::vec(1e-3f32..1e3, 1..16)) {
        let n = disp.len();
        let depth = values(disparity_to_depth(tensor4([1, 1, 1, n], disp.clone(), &default_device())));
        for (d, x) in depth.iter().zip(&disp) {
            prop_assert!((d * x - 1.0).abs() <= 1e-6, "{} * {} != 1", d, x);
        }
    }

    #[test]
    fn softplus_is_stable_and_monotone_for_large_magnitudes(mut x in prop::collection::vec(-100.0f32..=100.0, 2..24)) {
        x.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let n = x.len();
        let device = autodiff_device();
        let input = tensor4([1, 1, 1, n], x.clone(), &device).require_grad();
        let depth = softplus_depth(input.clone());
        let grads = depth.clone().sum().backward();
        let gradient = values(input.grad(&grads).unwrap());
        let depth = values(depth);
        for ((d, g), x) in depth.iter().zip(&gradient).zip(&x) {
            prop_assert!(d.is_finite() && *d >= 0.0, "softplus({}) = {}", x, d);
            prop_assert!(g.is_finite() && (0.0..=1.0).contains(g), "gradient at {} is {}", x, g);
            if *x > SOFTPLUS_THRESHOLD {
                prop_assert_eq!(*d, *x);
            }
            let reference = (*x as f64).exp().ln_1p();
            prop_assert!((*d as f64 - reference).abs() <= 1e-6 * reference.max(1.0), "softplus({}) = {}, expected {}", x, d, reference);
        }
        for pair in depth.windows(2) {
            prop_assert!(pair[0] <= pair[1]);
        }
    }

    #[test]
    fn variance_loss_is_positive_and_scale_invariant(
        depth in prop::collection::vec(0.5f32..80.0, 8),
        exponent in -4i32..=4,
    ) {
        prop_assume!(depth.iter().any(|d| (d - depth[0]).abs() > 0.5));
        let device = default_device();
        let loss = |d: Vec<f32>| values(depth_variance_loss(tensor4([2, 1, 2, 2], d, &device)))[0];
        let base = loss(depth.clone());
        prop_assert!(base.is_finite() && base > 0.0);
        // Scaling by a power of two is exact, so the loss is bit-identical.
        let scale = 2f32.powi(exponent);
        prop_assert_eq!(base, loss(depth.iter().map(|d| d * scale).collect()));
    }
}

#[test]
fn softplus_gradient_at_zero_is_one_half() {
    let device = autodiff_device();
    let x = tensor4([1, 1, 1, 1], vec![0.0], &device).require_grad();
    let grads = softplus_depth(x.clone()).sum().backward();
    assert_eq!(values(x.grad(&grads).unwrap()), vec![0.5]);
}

#[test]
fn variance_loss_gradient_matches_finite_differences() {
    // f64 central differences of the formula, against burn's autodiff on a tiny input.
    let depth = vec![1.0f32, 2.0, 4.0, 3.0];
    let formula = |d: &[f64]| {
        let mu = d.iter().sum::<f64>() / d.len() as f64;
        let var = d.iter().map(|x| (x / mu - 1.0).powi(2)).sum::<f64>() / d.len() as f64;
        1.0 / var
    };
    let device = autodiff_device();
    let input = tensor4([1, 1, 2, 2], depth.clone(), &device).require_grad();
    let grads = depth_variance_loss(input.clone()).sum().backward();
    let gradient = values(input.grad(&grads).unwrap());
    for i in 0..depth.len() {
        let h = 1e-6;
        let mut plus: Vec<f64> = depth.iter().map(|&v| v as f64).collect();
        let mut minus = plus.clone();
        plus[i] += h;
        minus[i] -= h;
        let numeric = (formula(&plus) - formula(&minus)) / (2.0 * h);
        assert!(
            (gradient[i] as f64 - numeric).abs() <= 1e-4 * numeric.abs().max(1.0),
            "d/dx{i}: {} vs {numeric}",
            gradient[i]
        );
    }
}

#[test]
fn snapshot() {
    let device = default_device();
    let sigmoid = vec![0.0, 0.25, 0.5, 0.75, 1.0];
    let (disp, depth) =
        scaled_disparity_to_depth(tensor4([1, 1, 1, 5], sigmoid.clone(), &device), 0.1, 100.0);
    let x = vec![-100.0, -20.0, -1.0, 0.0, 1.0, 20.0, 20.5, 100.0];
    let soft = values(softplus_depth(tensor4([1, 1, 1, 8], x.clone(), &device)));
    let variance =
        values(depth_variance_loss(tensor4([1, 1, 2, 2], vec![1.0, 3.0, 3.0, 1.0], &device)))[0];
    let mut out = String::from("sigmoid -> disp, depth (min 0.1, max 100)\n");
    for ((s, d), z) in sigmoid.iter().zip(values(disp)).zip(values(depth)) {
        out.push_str(&format!("{s:>5} -> {:>10} {:>10}\n", round_sig(d, 7), round_sig(z, 7)));
    }
    out.push_str("softplus\n");
    for (x, y) in x.iter().zip(soft) {
        out.push_str(&format!("{x:>6} -> {}\n", round_sig(y, 7)));
    }
    out.push_str(&format!("variance loss of [1, 3, 3, 1] = {}\n", round_sig(variance, 7)));
    crate::snapshot!("depth_repr", out);
}
