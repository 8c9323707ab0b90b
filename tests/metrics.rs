//! Family `metrics`: properties, the Garg crop table and a snapshot.

use monodepth_repro::ops::metrics::*;
use proptest::prelude::*;

use crate::common::round_sig;

fn config() -> ProptestConfig {
    ProptestConfig { cases: 64, ..ProptestConfig::default() }
}

#[test]
fn garg_crop_matches_the_reference_for_the_four_kitti_sizes() {
    // reference-semantics.md 7.3
    let table = [
        ((375, 1242), (153..371, 44..1197)),
        ((370, 1224), (151..366, 43..1180)),
        ((374, 1238), (152..370, 44..1193)),
        ((376, 1241), (153..372, 44..1196)),
    ];
    for ((h, w), expected) in table {
        assert_eq!(garg_crop(h, w), expected, "{h}x{w}");
    }
}

#[test]
fn eval_mask_bounds_are_strict_and_the_crop_applies() {
    let gt = [1e-3, 1.1e-3, 79.99, 80.0];
    assert_eq!(
        eval_mask(&gt, 1, 4, Crop::None, EVAL_MIN_DEPTH, EVAL_MAX_DEPTH),
        vec![false, true, true, false]
    );
    let (h, w) = (375, 1242);
    let mask = eval_mask(&vec![10.0; h * w], h, w, Crop::Garg, EVAL_MIN_DEPTH, EVAL_MAX_DEPTH);
    assert_eq!(mask.iter().filter(|m| **m).count(), (371 - 153) * (1197 - 44));
    assert!(
        mask[153 * w + 44] && !mask[152 * w + 44] && !mask[153 * w + 43] && !mask[370 * w + 1197]
    );
}

#[test]
fn median_follows_numpy_for_odd_and_even_counts() {
    assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
    assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
    assert_eq!(median(&[7.0]), 7.0);
}

#[test]
fn thresholds_are_strict() {
    let errors = depth_errors(&[1.25, 1.5625, 1.953125], &[1.0, 1.0, 1.0]);
    assert_eq!((errors.a1, errors.a2, errors.a3), (0.0, 1.0 / 3.0, 2.0 / 3.0));
}

fn depths(n: usize) -> impl Strategy<Value = Vec<f32>> {
    prop::collection::vec(1.0f32..80.0, n)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn a_perfect_prediction_has_zero_error_and_full_accuracy(gt in prop::collection::vec(0.01f32..80.0, 1..40)) {
        let e = depth_errors(&gt, &gt);
        prop_assert_eq!(e.to_array(), [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    }

    #[test]
    fn errors_are_non_negative_and_accuracies_ordered(gt in depths(20), pred in depths(20)) {
        let e = depth_errors(&gt, &pred);
        prop_assert!(e.abs_rel >= 0.0 && e.sq_rel >= 0.0 && e.rmse >= 0.0 && e.rmse_log >= 0.0);
        prop_assert!(e.a1 <= e.a2 && e.a2 <= e.a3 && e.a3 <= 1.0 && e.a1 >= 0.0);
    }

    #[test]
    fn median_scaled_metrics_ignore_the_prediction_scale(
        gt in depths(25),
        pred in prop::collection::vec(0.5f32..2.0, 25),
        exponent in -6i32..=6,
        factor in 0.01f32..100.0,
    ) {
        let metrics = |p: &[f32]| {
            let (_, scaled) = median_scaling(&gt, p, EVAL_MIN_DEPTH, EVAL_MAX_DEPTH);
            depth_errors(&gt, &scaled).to_array()
        };
        let base = metrics(&pred);
        // A power of two scales exactly: identical bits.
        let exact: Vec<f32> = pred.iter().map(|p| p * 2f32.powi(exponent)).collect();
        prop_assert_eq!(base, metrics(&exact));
        // Any other factor: equal up to float rounding (the accuracies may flip only for a
        // pixel sitting on a threshold, which these ranges make vanishingly unlikely).
        let scaled: Vec<f32> = pred.iter().map(|p| p * factor).collect();
        for (a, b) in base.iter().zip(metrics(&scaled)) {
            prop_assert!((a - b).abs() <= 1e-4 * a.abs().max(1e-3), "{} vs {}", a, b);
        }
    }

    #[test]
    fn median_scaling_matches_medians_and_clamps(gt in depths(15), pred in prop::collection::vec(1e-6f32..10.0, 15)) {
        let (ratio, scaled) = median_scaling(&gt, &pred, EVAL_MIN_DEPTH, EVAL_MAX_DEPTH);
        prop_assert_eq!(ratio, median(&gt) / median(&pred));
        for (s, p) in scaled.iter().zip(&pred) {
            prop_assert!((EVAL_MIN_DEPTH..=EVAL_MAX_DEPTH).contains(s));
            prop_assert_eq!(*s, (p * ratio).clamp(EVAL_MIN_DEPTH, EVAL_MAX_DEPTH));
        }
    }
}

#[test]
fn snapshot() {
    let gt = [5.0, 10.0, 20.0, 30.0, 40.0, 60.0];
    let pred = [0.6, 0.9, 2.2, 2.8, 4.5, 5.0];
    let (ratio, scaled) = median_scaling(&gt, &pred, EVAL_MIN_DEPTH, EVAL_MAX_DEPTH);
    let errors = depth_errors(&gt, &scaled);
    let mut out = format!("ratio {}\n", round_sig(ratio, 7));
    for (name, value) in DepthErrors::NAMES.iter().zip(errors.to_array()) {
        out.push_str(&format!("{name:<8} {}\n", round_sig(value, 6)));
    }
    let crops: Vec<String> = [(375, 1242), (370, 1224), (374, 1238), (376, 1241)]
        .iter()
        .map(|&(h, w)| format!("{h}x{w}: {:?}", garg_crop(h, w)))
        .collect();
    out.push_str(&crops.join("\n"));
    crate::snapshot!("metrics", out);
}
