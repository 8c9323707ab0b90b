//! Properties of the photometric family, on tiny images with few proptest cases.

use monodepth_repro::backend::default_device;
use monodepth_repro::ops::photometric::*;
use proptest::prelude::*;

use super::oracle::{self, Image};
use crate::common::{tensor4, values};

fn config() -> ProptestConfig {
    ProptestConfig { cases: 16, ..ProptestConfig::default() }
}

const SHAPE: [usize; 4] = [1, 2, 4, 5];
const PIXELS: usize = 40;

fn image() -> impl Strategy<Value = Vec<f32>> {
    prop::collection::vec(0.0f32..=1.0, PIXELS)
}

fn close(actual: &[f32], expected: &[f64], abs: f64, what: &str) -> Result<(), TestCaseError> {
    prop_assert_eq!(actual.len(), expected.len());
    for (i, (a, e)) in actual.iter().zip(expected).enumerate() {
        prop_assert!((*a as f64 - e).abs() <= abs, "{} [{}]: {} vs f64 {}", what, i, a, e);
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn ssim_loss_is_zero_on_itself_symmetric_bounded_and_matches_f64(x in image(), y in image()) {
        let device = default_device();
        let t = |v: &Vec<f32>| tensor4(SHAPE, v.clone(), &device);
        let itself = values(ssim_loss(t(&x), t(&x)));
        prop_assert!(itself.iter().all(|v| *v == 0.0), "ssim_loss(x, x) = {:?}", itself);
        let xy = values(ssim_loss(t(&x), t(&y)));
        let yx = values(ssim_loss(t(&y), t(&x)));
        prop_assert_eq!(&xy, &yx);
        prop_assert!(xy.iter().all(|v| (0.0..=1.0).contains(v)));
        let (x, y) = (Image::new(SHAPE, &x), Image::new(SHAPE, &y));
        let (expected, tolerance) = (oracle::ssim_loss(&x, &y), oracle::ssim_loss_f32_tolerance(&x, &y));
        prop_assert_eq!(xy.len(), expected.len());
        for (i, ((a, e), tol)) in xy.iter().zip(&expected).zip(&tolerance).enumerate() {
            prop_assert!((*a as f64 - e).abs() <= *tol, "ssim_loss [{}]: {} vs f64 {} (tolerance {})", i, a, e, tol);
        }
    }

    #[test]
    fn photometric_error_of_an_image_with_itself_is_zero(x in prop::collection::vec(0.0f32..=1.0, 36)) {
        let device = default_device();
        let t = || tensor4([1, 3, 3, 4], x.clone(), &device);
        for mix in [PhotometricMix::default(), PhotometricMix::SsimAndL1 { alpha: 0.3 }, PhotometricMix::L1Only] {
            let out = values(photometric_error(t(), t(), mix));
            prop_assert_eq!(out.len(), 12);
            prop_assert!(out.iter().all(|v| *v == 0.0), "{:?}: {:?}", mix, out);
        }
    }

    #[test]
    fn photometric_error_mixes_ssim_and_l1(x in prop::collection::vec(0.0f32..=1.0, 36), y in prop::collection::vec(0.0f32..=1.0, 36)) {
        let device = default_device();
        let t = |v: &Vec<f32>| tensor4([1, 3, 3, 4], v.clone(), &device);
        let ssim = Image::new([1, 3, 3, 4], &x);
        let ssim = oracle::ssim_loss(&ssim, &Image::new([1, 3, 3, 4], &y));
        let expected: Vec<f64> = (0..12)
            .map(|p| {
                let mean = |f: &dyn Fn(usize) -> f64| (0..3).map(|c| f(c * 12 + p)).sum::<f64>() / 3.0;
                let l1 = mean(&|i| (x[i] as f64 - y[i] as f64).abs());
                0.85 * mean(&|i| ssim[i]) + 0.15 * l1
            })
            .collect();
        close(&values(photometric_error(t(&x), t(&y), PhotometricMix::default())), &expected, 1e-5, "pe")?;
        let l1: Vec<f64> = (0..12)
            .map(|p| (0..3).map(|c| (x[c * 12 + p] as f64 - y[c * 12 + p] as f64).abs()).sum::<f64>() / 3.0)
            .collect();
        close(&values(photometric_error(t(&x), t(&y), PhotometricMix::L1Only)), &l1, 1e-6, "l1")?;
    }

    #[test]
    fn brightness_affine_with_unit_gain_and_zero_offset_is_the_identity(x in image(), a in 0.5f32..2.0, b in -0.5f32..0.5) {
        let device = default_device();
        let scalar = |v: f32| tensor4([1, 1, 1, 1], vec![v], &device);
        let out = values(brightness_affine(tensor4(SHAPE, x.clone(), &device), scalar(1.0), scalar(0.0)));
        prop_assert_eq!(&out, &x);
        let out = values(brightness_affine(tensor4(SHAPE, x.clone(), &device), scalar(a), scalar(b)));
        for (o, v) in out.iter().zip(&x) {
            prop_assert_eq!(*o, a * v + b);
        }
    }

    #[test]
    fn weighted_ssim_with_a_constant_weight_is_the_plain_formula_on_the_valid_region(
        x in image(), y in image(), w in 0.0f32..=1.0,
    ) {
        let device = default_device();
        let (out, avg_weight) = weighted_ssim(
            tensor4(SHAPE, x.clone(), &device),
            tensor4(SHAPE, y.clone(), &device),
            tensor4([1, 1, 4, 5], vec![w; 20], &device),
            WEIGHTED_SSIM_C2,
            WEIGHT_EPSILON,
        );
        prop_assert_eq!(out.dims(), [1, 2, 2, 3]);
        for v in values(avg_weight) {
            prop_assert!((v - w).abs() <= 1e-6, "avg_weight {} for constant {}", v, w);
        }
        let expected = oracle::valid_ssim_without_luminance(&Image::new(SHAPE, &x), &Image::new(SHAPE, &y), 9e-6);
        // c2 = 9e-6 leaves the variances' rounding less damped than in plain SSIM.
        close(&values(out), &expected, 1e-4, "weighted_ssim")?;
    }

    #[test]
    fn weighted_ssim_matches_f64_for_random_weights(x in image(), y in image(), w in prop::collection::vec(0.0f32..=1.0, 20)) {
        let device = default_device();
        let (out, avg_weight) = weighted_ssim(
            tensor4(SHAPE, x.clone(), &device),
            tensor4(SHAPE, y.clone(), &device),
            tensor4([1, 1, 4, 5], w.clone(), &device),
            WEIGHTED_SSIM_C2,
            WEIGHT_EPSILON,
        );
        let (expected, expected_avg) = oracle::weighted_ssim(
            &Image::new(SHAPE, &x), &Image::new(SHAPE, &y), &Image::new([1, 1, 4, 5], &w), 9e-6, 0.01,
        );
        close(&values(out), &expected, 1e-4, "weighted_ssim")?;
        close(&values(avg_weight), &expected_avg, 1e-6, "avg_weight")?;
    }

    #[test]
    fn smoothness_matches_f64(disp in prop::collection::vec(0.0f32..2.0, 20), image in prop::collection::vec(0.0f32..=1.0, 60)) {
        let device = default_device();
        let loss = values(edge_aware_smoothness(
            tensor4([1, 1, 4, 5], disp.clone(), &device),
            tensor4([1, 3, 4, 5], image.clone(), &device),
        ));
        let expected = oracle::edge_aware_smoothness(&Image::new([1, 1, 4, 5], &disp), &Image::new([1, 3, 4, 5], &image));
        close(&loss, &[expected], 1e-5, "smoothness")?;
    }

    #[test]
    fn weighted_ssim_is_offset_invariant_and_zero_on_itself(x in image(), w in prop::collection::vec(0.0f32..=1.0, 20)) {
        let device = default_device();
        let run = |a: &Vec<f32>, b: &Vec<f32>| {
            values(weighted_ssim(
                tensor4(SHAPE, a.clone(), &device),
                tensor4(SHAPE, b.clone(), &device),
                tensor4([1, 1, 4, 5], w.clone(), &device),
                WEIGHTED_SSIM_C2,
                WEIGHT_EPSILON,
            ).0)
        };
        prop_assert!(run(&x, &x).iter().all(|v| *v == 0.0));
        // No luminance term: a brightness offset changes the loss only by rounding.
        let shifted: Vec<f32> = x.iter().map(|v| v + 0.25).collect();
        for v in run(&x, &shifted) {
            prop_assert!(v <= 1e-3, "an offset of 0.25 gave loss {}", v);
        }
    }

    #[test]
    fn depth_error_weight_matches_f64_and_lies_in_its_range(
        warped in prop::collection::vec(1.0f32..10.0, 24),
        sampled in prop::collection::vec(1.0f32..10.0, 24),
        valid in prop::collection::vec(prop::bool::weighted(0.8), 24),
    ) {
        let device = default_device();
        let valid: Vec<f32> = valid.into_iter().map(|v| v as u8 as f32).collect();
        let shape = [2, 1, 3, 4];
        let weight = values(depth_error_weight(
            tensor4(shape, warped.clone(), &device),
            tensor4(shape, sampled.clone(), &device),
            tensor4(shape, valid.clone(), &device),
        ));
        for (i, w) in weight.iter().enumerate() {
            if valid[i] == 0.0 {
                prop_assert_eq!(*w, 0.0);
            } else {
                prop_assert!(*w > 0.0 && *w <= 1.0, "weight {}", w);
            }
        }
        let expected = oracle::depth_error_weight(shape, &warped, &sampled, &valid);
        for (a, e) in weight.iter().zip(&expected) {
            prop_assert!((*a as f64 - e).abs() <= 1e-5 * e.max(1.0), "{} vs f64 {}", a, e);
        }
    }

    #[test]
    fn mean_normalize_gives_unit_mean(disp in prop::collection::vec(0.01f32..10.0, 24)) {
        let out = values(mean_normalize(tensor4([2, 1, 3, 4], disp, &default_device())));
        for image in out.chunks(12) {
            let mean = image.iter().map(|v| *v as f64).sum::<f64>() / 12.0;
            prop_assert!((mean - 1.0).abs() <= 1e-5, "mean {}", mean);
        }
    }

    #[test]
    fn smoothness_is_zero_for_a_constant_disparity_and_positive_otherwise(
        image in prop::collection::vec(0.0f32..=1.0, 60), d in 0.0f32..10.0,
    ) {
        let device = default_device();
        let img = || tensor4([1, 3, 4, 5], image.clone(), &device);
        let flat = values(edge_aware_smoothness(tensor4([1, 1, 4, 5], vec![d; 20], &device), img()));
        prop_assert_eq!(flat, vec![0.0]);
        let mut ramp = vec![d; 20];
        ramp[7] += 1.0;
        let bumped = values(edge_aware_smoothness(tensor4([1, 1, 4, 5], ramp, &device), img()))[0];
        prop_assert!(bumped > 0.0);
    }
}

#[test]
fn ssim_loss_reflection_pad_excludes_the_edge() {
    // A 1x1x2x3 image: with the edge excluded, row -1 mirrors row 1 and column -1 column 1.
    // The f64 oracle implements that rule independently.
    let x = [0.0f32, 0.5, 1.0, 0.25, 0.75, 0.125];
    let y = [0.5f32, 0.5, 0.0, 1.0, 0.25, 0.5];
    let device = default_device();
    let out = values(ssim_loss(
        tensor4([1, 1, 2, 3], x.to_vec(), &device),
        tensor4([1, 1, 2, 3], y.to_vec(), &device),
    ));
    let expected = oracle::ssim_loss(&Image::new([1, 1, 2, 3], &x), &Image::new([1, 1, 2, 3], &y));
    for (a, e) in out.iter().zip(&expected) {
        assert!((*a as f64 - e).abs() <= 1e-6, "{a} vs {e}");
    }
}

/// proptest's shrunk case that exceeded the former fixed tolerance of 1e-5 (by 1.03e-5): the
/// f32 SSIM loss stays within the derived per-pixel bound
/// ([`oracle::ssim_loss_f32_tolerance`]) on it.
#[test]
fn ssim_loss_stays_within_the_f32_bound_on_the_case_that_broke_a_fixed_tolerance() {
    let x: [f32; PIXELS] = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.9811546, 0.8297993, 0.0, 0.0, 0.0,
        0.9530861, 0.802303, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let y: [f32; PIXELS] = [
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.34311205,
        0.4370335,
        0.0,
        0.0,
        0.0,
        0.30810764,
        0.42944095,
        0.032485295,
        0.30454245,
        0.76712507,
        0.5038107,
        0.8735688,
        0.4465483,
        0.6236098,
        0.96021473,
        0.887194,
        0.9794158,
        0.35313413,
        0.4817596,
        0.9284177,
        0.51701397,
        0.5669376,
        0.31239864,
        0.24429892,
        0.0074147196,
        0.014595338,
        0.7270957,
        0.5723214,
        0.14480254,
        0.71950424,
    ];
    let device = default_device();
    let out =
        values(ssim_loss(tensor4(SHAPE, x.to_vec(), &device), tensor4(SHAPE, y.to_vec(), &device)));
    let (x, y) = (Image::new(SHAPE, &x), Image::new(SHAPE, &y));
    let (expected, tolerance) =
        (oracle::ssim_loss(&x, &y), oracle::ssim_loss_f32_tolerance(&x, &y));
    assert_eq!(out.len(), PIXELS);
    for (i, ((a, e), tol)) in out.iter().zip(&expected).zip(&tolerance).enumerate() {
        assert!((*a as f64 - e).abs() <= *tol, "[{i}]: {a} vs f64 {e} (tolerance {tol})");
    }
}

#[test]
fn depth_error_weight_uses_a_strict_comparison() {
    let device = default_device();
    let t = |v: Vec<f32>| tensor4([1, 1, 1, 3], v, &device);
    // Pixel 0 ties (not closer) and pixel 2 is closer with delta 2: M2 = 4 / (1 + 1) + 1e-4.
    let weight =
        values(depth_error_weight(t(vec![3.0, 5.0, 1.0]), t(vec![3.0, 4.0, 3.0]), t(vec![1.0; 3])));
    let m2 = 2.0f32 + 1e-4;
    assert_eq!(weight[0], 1.0);
    assert!((weight[1] - m2 / (1.0 + m2)).abs() <= 1e-6);
    assert!((weight[2] - m2 / (4.0 + m2)).abs() <= 1e-6);
}
