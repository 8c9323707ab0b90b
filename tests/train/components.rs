//! Whether the brightness transform, the uncertainty map and the motion map act
//! (`train::components`): what a smoke run of each kind of row writes into diagnostics.json,
//! with the answers that follow from the configuration and the data.

use monodepth_repro::data::layout::exposure_path;
use monodepth_repro::data::loader::{FrameSet, ImageFormat, KittiDataset, LoaderOptions};
use monodepth_repro::data::split_files::SplitFiles;
use monodepth_repro::diagnostics::ComponentActivity;
use monodepth_repro::record::RunDiagnostics;
use monodepth_repro::record::RunDir;
use monodepth_repro::train::components::correlation;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::run::{Checkpoints, run_dir};
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn diagnostics(id: &str) -> RunDiagnostics {
    let runs = tempfile::tempdir().unwrap();
    let config =
        TrainConfig::resolve(&super::row(id), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    super::finished(&config, &super::options(runs.path(), Checkpoints::Off));
    let path = RunDir::new(run_dir(runs.path(), &config)).diagnostics();
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn activity(id: &str) -> Option<ComponentActivity> {
    diagnostics(id).components
}

fn test_targets() -> KittiDataset {
    let root = super::smoke_root();
    let options = LoaderOptions {
        width: 64,
        height: 64,
        frames: FrameSet::Triplet,
        images: ImageFormat::Png,
    };
    KittiDataset::open(&root, &SplitFiles::of_root(&root).test, options).unwrap()
}

#[test]
fn correlation_is_one_for_a_line_minus_one_reversed_and_undefined_without_spread() {
    assert!((correlation(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]).unwrap() - 1.0).abs() < 1e-12);
    assert!((correlation(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]).unwrap() + 1.0).abs() < 1e-12);
    assert_eq!(correlation(&[1.0, 2.0, 3.0], &[5.0, 5.0, 5.0]), None);
}

#[test]
fn a_brightness_row_reports_its_pairs_against_the_rendered_exposure() {
    let brightness = activity("S3").expect("S3 has a brightness transform").brightness.unwrap();
    let test = test_targets();
    assert_eq!(brightness.pairs, test.len(), "one pair (target, next) per test target");
    assert_eq!(brightness.bias_bound, 0.01);
    // The true transform maps the next frame's rendering onto the target's: from each
    // frame's `gain bias` line, a* = g_t / g_t+1 and b* = b_t - a* b_t+1.
    let mut expected = 0.0;
    for entry in test.entries() {
        let text =
            std::fs::read_to_string(exposure_path(&super::smoke_root(), &entry.folder)).unwrap();
        let line = |f: u32| -> (f64, f64) {
            let v: Vec<f64> = text
                .lines()
                .nth(f as usize)
                .unwrap()
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            (v[0], v[1])
        };
        let ((g0, b0), (g1, b1)) = (line(entry.frame), line(entry.frame + 1));
        expected += (b0 - g0 / g1 * b1).abs() / test.len() as f64;
    }
    let found = brightness.true_bias_mean_abs.unwrap();
    assert!((found - expected).abs() < 1e-12, "{found} vs {expected}");
    // Two steps from a zero-initialised head: b is still far from its bound.
    assert_eq!(brightness.bias_bound_share, 0.0);
    assert!(brightness.predicted_bias_mean_abs < 0.01);
}

#[test]
fn an_uncertainty_and_motion_row_reports_sigma_against_its_floor_and_the_motion_schedule() {
    let components = activity("C4").expect("C4 has uncertainty and a motion map");
    assert!(components.brightness.is_none());
    let sigma = components.uncertainty.unwrap();
    assert_eq!(sigma.floor, 0.1);
    assert!((0.0..=1.0).contains(&sigma.floor_share), "{sigma:?}");
    assert!(sigma.median_sigma >= 0.1 && sigma.median_sigma <= 10.1, "{sigma:?}");
    let motion = components.motion.unwrap();
    // Smoke schedule: off at step 0, ramp 0.5 at step 1 (of 2 steps).
    assert_eq!(motion.active_step_share, 0.5);
    assert!(motion.static_mean.is_finite() && motion.camera_translation_mean > 0.0, "{motion:?}");
    assert!(motion.moving_mean.is_some(), "the smoke data has moving objects: {motion:?}");
}

#[test]
fn a_row_without_these_components_writes_none() {
    assert_eq!(activity("S2"), None);
}

#[test]
fn the_report_table_shows_each_component_and_dashes_where_a_row_has_none() {
    use monodepth_repro::diagnostics::components::{BrightnessActivity, MotionActivity};
    use monodepth_repro::results::component_table::render_components;
    let base: RunDiagnostics = serde_json::from_value(serde_json::json!({
        "row": "S3",
        "bounds": {"floor": 0.1, "ceiling": 100.0},
        "saturation": {"pixels": 10, "bound_share": 0.0, "median_depth": 1.0, "median_over_floor": 10.0},
        "layout_prior": {"abs_rel": 0.3, "sq_rel": 0.1, "rmse": 1.0, "rmse_log": 0.2, "a1": 0.5, "a2": 0.7, "a3": 0.9},
        "regions": null
    }))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(render_components(std::slice::from_ref(&base)), "", "no row with components");
    let brightness = BrightnessActivity {
        pairs: 4,
        bias_bound: 0.01,
        bias_bound_share: 0.25,
        predicted_bias_mean_abs: 0.002,
        predicted_gain_mean_abs_log: 0.0004,
        true_bias_mean_abs: Some(0.03),
        true_gain_mean_abs_log: Some(0.05),
        bias_correlation: Some(0.5),
    };
    let motion = MotionActivity {
        active_step_share: 0.5,
        moving_mean: None,
        static_mean: 0.01,
        camera_translation_mean: 0.2,
        agreement: Some(monodepth_repro::diagnostics::mask_agreement(
            &[true, true, false, false],
            &[true, false, true, false],
        )),
    };
    let s3 = RunDiagnostics {
        components: Some(ComponentActivity { brightness: Some(brightness), ..Default::default() }),
        ..base.clone()
    };
    let m3 = RunDiagnostics {
        row: "M3".into(),
        components: Some(ComponentActivity { motion: Some(motion), ..Default::default() }),
        ..base
    };
    let table = render_components(&[s3, m3]);
    assert!(
        table.contains(
            "| S3 | 0.0020 / 0.0300 | 0.0004 / 0.0500 | 25% | 0.50 | - | - | - | - | - | - |"
        ),
        "{table}"
    );
    assert!(
        table.contains(
            "| M3 | - | - | - | - | - | - | - / 0.0100 | 0.2000 | 50% | 0.50 / 0.50 / 0.33 |"
        ),
        "{table}"
    );
}

#[test]
fn the_masks_are_measured_against_the_truth_for_the_rows_that_have_them() {
    let pixels = test_targets().len() as u64 * 64 * 64;
    assert_eq!(diagnostics("R0").masks, None, "R0: no auto-mask, the plain mean");
    let share = |s: Option<f64>| {
        let s = s.expect("pixels of the class");
        assert!((0.0..=1.0).contains(&s), "{s}");
        s
    };
    // M3: auto-masking and min reprojection.
    let m3 = diagnostics("M3").masks.expect("M3 has masks");
    let auto = m3.auto_mask.expect("M3 auto-masks");
    assert_eq!(auto.moving_pixels + auto.still_frame_pixels + auto.other_pixels, pixels);
    assert!(auto.moving_pixels > 0 && auto.still_frame_pixels > 0, "{auto:?}");
    share(auto.moving_removed);
    share(auto.other_removed);
    // A still camera renders the same static scene: the un-warped source wins (ties included).
    assert!(share(auto.still_frame_removed) > 0.9, "{auto:?}");
    let choice = m3.min_reprojection.expect("M3 takes the minimum");
    assert!(choice.pixels > 0 && choice.pixels < pixels, "{choice:?}");
    share(choice.picks_visible);
    assert_eq!(m3.depth_consistency, None);
    // D0: depth consistency alone; C0: the penalised minimum, so both.
    let d0 = diagnostics("D0").masks.expect("D0 has a mask");
    assert_eq!((d0.auto_mask, d0.min_reprojection), (None, None));
    let dc = d0.depth_consistency.expect("D0's depth-consistency mask");
    let counted = dc.true_positive + dc.false_positive + dc.false_negative + dc.true_negative;
    assert!(counted > 0 && counted <= 2 * pixels, "both sources, pixels with truth: {dc:?}");
    let c0 = diagnostics("C0").masks.expect("C0 has masks");
    assert!(
        c0.min_reprojection.is_some() && c0.depth_consistency.is_some() && c0.auto_mask.is_none()
    );
}

#[test]
fn the_report_table_of_the_masks_shows_each_measurement_and_dashes_where_a_row_has_none() {
    use monodepth_repro::diagnostics::masks::{AutoMaskRemoval, MaskTruth, SourceChoice};
    use monodepth_repro::results::mask_table::render_masks;
    let base: RunDiagnostics = serde_json::from_value(serde_json::json!({
        "row": "M3",
        "bounds": {"floor": 0.1, "ceiling": 100.0},
        "saturation": {"pixels": 10, "bound_share": 0.0, "median_depth": 1.0, "median_over_floor": 10.0},
        "layout_prior": {"abs_rel": 0.3, "sq_rel": 0.1, "rmse": 1.0, "rmse_log": 0.2, "a1": 0.5, "a2": 0.7, "a3": 0.9},
        "regions": null
    }))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(base.masks, None, "records from before the measurement read back without it");
    assert_eq!(render_masks(std::slice::from_ref(&base)), "", "no row with masks");
    let m3 = RunDiagnostics {
        masks: Some(MaskTruth {
            auto_mask: Some(AutoMaskRemoval {
                moving_pixels: 4,
                moving_removed: Some(0.25),
                still_frame_pixels: 0,
                still_frame_removed: None,
                other_pixels: 10,
                other_removed: Some(0.1),
            }),
            min_reprojection: Some(SourceChoice { pixels: 8, picks_visible: Some(0.75) }),
            depth_consistency: None,
        }),
        ..base.clone()
    };
    let d1 = RunDiagnostics {
        row: "D1".into(),
        masks: Some(MaskTruth {
            depth_consistency: Some(monodepth_repro::diagnostics::mask_agreement(
                &[true, true, false, false],
                &[true, false, true, false],
            )),
            ..Default::default()
        }),
        ..base
    };
    let table = render_masks(&[m3, d1]);
    assert!(table.contains("| M3 | 25% | - | 10% | 0.75 (8) | - |"), "{table}");
    assert!(table.contains("| D1 | - | - | - | - | 0.50 / 0.50 / 0.33 |"), "{table}");
}
