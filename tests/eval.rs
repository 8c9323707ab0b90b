//! The evaluation protocol: resize in disparity space, mask, scaling, per-image means and
//! the scale-ratio report.

use monodepth_repro::eval::*;
use monodepth_repro::host::HostTensor;
use monodepth_repro::ops::metrics::Crop;

#[test]
fn resize_uses_half_pixel_centres_and_clamps_the_edges() {
    // 1x2 -> 1x4: sources at -0.25 (clamped to 0), 0.25, 0.75, 1.25 (clamped to 1).
    let out = resize_bilinear(&[0.0, 4.0], (1, 2), (1, 4));
    assert_eq!(out, vec![0.0, 1.0, 3.0, 4.0]);
    // Downsampling 4 -> 2 samples at 0.5 and 2.5.
    assert_eq!(resize_bilinear(&[0.0, 2.0, 4.0, 6.0], (1, 4), (1, 2)), vec![1.0, 5.0]);
    // The same size is the identity, in both directions of a 2-D map.
    let map: Vec<f32> = (0..12).map(|v| v as f32).collect();
    assert_eq!(resize_bilinear(&map, (3, 4), (3, 4)), map);
    // Rows interpolate like columns: 2x1 -> 4x1.
    assert_eq!(resize_bilinear(&[0.0, 4.0], (2, 1), (4, 1)), vec![0.0, 1.0, 3.0, 4.0]);
}

fn constant(h: usize, w: usize, v: f32) -> HostTensor {
    HostTensor::new(vec![h, w], vec![v; h * w])
}

#[test]
fn a_prediction_off_by_a_constant_scale_is_perfect_after_median_scaling() {
    // Disparity 0.5 everywhere -> depth 2; gt 10 -> ratio 5, errors 0.
    let report = evaluate(
        &[constant(4, 8, 0.5)],
        &[constant(8, 16, 10.0)],
        &EvalConfig { crop: Crop::None, ..EvalConfig::default() },
    )
    .unwrap();
    assert_eq!(report.errors.to_array(), [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    assert_eq!((report.ratio_median, report.ratio_std), (5.0, 0.0));
    assert_eq!(report.images[0].valid_pixels, 128);
}

#[test]
fn resizing_happens_in_disparity_space() {
    // Disparities 1 and 0.25 (depths 1 and 4) resized 1x2 -> 1x4 sample at 0.25 and 0.75:
    // disparities 0.8125 and 0.4375, depths 1.2308 and 2.2857 (depth-space resizing would
    // give 1.75 and 3.25).
    let pred = HostTensor::new(vec![1, 2], vec![1.0, 0.25]);
    let gt = HostTensor::new(vec![1, 4], vec![1.0, 1.0 / 0.8125, 1.0 / 0.4375, 4.0]);
    let config =
        EvalConfig { crop: Crop::None, scaling: Scaling::Fixed(1.0), ..EvalConfig::default() };
    let report = evaluate(&[pred], &[gt], &config).unwrap();
    assert!(report.errors.abs_rel < 1e-6, "{:?}", report.errors);
}

#[test]
fn fixed_scaling_does_not_rescale_and_still_clamps() {
    // Depth 2 (disp 0.5) times 100 = 200, clamped to 80; gt 40 -> abs_rel 1.
    let config =
        EvalConfig { crop: Crop::None, scaling: Scaling::Fixed(100.0), ..EvalConfig::default() };
    let report = evaluate(&[constant(2, 2, 0.5)], &[constant(2, 2, 40.0)], &config).unwrap();
    assert_eq!(report.errors.abs_rel, 1.0);
    assert_eq!(report.images[0].ratio, 100.0);
}

#[test]
fn errors_are_averaged_per_image_not_per_pixel() {
    // Image A: 4 pixels, abs_rel 0.5; image B: 16 pixels, abs_rel 0. Per-image mean 0.25
    // (a pixel-pooled mean would be 0.1).
    let config =
        EvalConfig { crop: Crop::None, scaling: Scaling::Fixed(1.0), ..EvalConfig::default() };
    let report = evaluate(
        &[constant(2, 2, 1.0), constant(4, 4, 0.5)],
        &[constant(2, 2, 2.0), constant(4, 4, 2.0)],
        &config,
    )
    .unwrap();
    assert_eq!(report.errors.abs_rel, 0.25);
}

#[test]
fn the_ratio_report_is_the_median_and_the_std_of_normalised_ratios() {
    let (med, std) = ratio_summary(&[1.0, 2.0, 4.0]);
    assert_eq!(med, 2.0);
    // ratios / median = 0.5, 1, 2: mean 7/6, population variance (0.444+0.0278+0.694)/3.
    let expected = ((0.5f64 - 7.0 / 6.0).powi(2)
        + (1.0f64 - 7.0 / 6.0).powi(2)
        + (2.0f64 - 7.0 / 6.0).powi(2))
        / 3.0;
    assert!((std as f64 - expected.sqrt()).abs() < 1e-6);
}

#[test]
fn bad_input_is_an_error_naming_the_image() {
    let config = EvalConfig::default();
    let error =
        evaluate(&[constant(2, 2, 1.0)], &[constant(2, 2, 0.0)], &config).unwrap_err().to_string();
    assert!(error.contains("test image 0") && error.contains("no valid pixel"), "{error}");
    let error =
        evaluate(&[HostTensor::new(vec![4], vec![1.0; 4])], &[constant(2, 2, 1.0)], &config)
            .unwrap_err()
            .to_string();
    assert!(error.contains("[H, W]") && error.contains("[4]"), "{error}");
    assert!(evaluate(&[], &[], &config).is_err());
}

#[test]
fn a_non_finite_prediction_is_an_error_not_a_panic() {
    let config = EvalConfig { crop: Crop::None, ..EvalConfig::default() };
    let gt = constant(4, 6, 10.0);
    for bad in [f32::NAN, 0.0] {
        let mut pred = constant(4, 6, 0.5);
        pred.data[7] = bad;
        let error = evaluate(&[constant(4, 6, 0.5), pred], &[gt.clone(), gt.clone()], &config)
            .expect_err("a non-finite depth must be refused");
        let text = error.to_string();
        assert!(text.contains("test image 1") && text.contains("non-finite"), "{text}");
    }
}
