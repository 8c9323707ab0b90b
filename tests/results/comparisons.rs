//! The paper's ablations: each pair changes what it names, and the verdict reads the signs.

use std::collections::BTreeSet;

use monodepth_repro::ops::metrics::DepthErrors;
use monodepth_repro::record::RunMetrics;
use monodepth_repro::record::{Divergence, RunChecksums};
use monodepth_repro::results::comparisons::{COMPARISONS, Verdict, differences, render};
use monodepth_repro::results::rows::RowResult;
use monodepth_repro::train::rows::all_rows;

/// The settings (field names of the row files) that `change` switches.
fn switched(change: &str) -> &'static [&'static str] {
    match change {
        "min reprojection"
        | "depth consistency for min reprojection"
        | "both for min reprojection" => &["occlusion"],
        "auto-mask" => &["auto_mask"],
        "brightness transform" => &["brightness_transform"],
        "DW-SSIM" => &["dw_ssim"],
        "brightness transform + DW-SSIM" => &["brightness_transform", "dw_ssim"],
        "scaled disparity for disparity" | "softplus for scaled disparity" => &["representation"],
        "uncertainty" => &["uncertainty"],
        "motion map" => &["motion_map"],
        _ => &["depth_encoder"],
    }
}

#[test]
fn each_ablation_changes_exactly_what_it_names() {
    for c in COMPARISONS {
        let settings = |id: &str| serde_json::to_value(crate::train::row(id).settings).unwrap();
        let (base, with) = (settings(c.base), settings(c.with));
        let differing: BTreeSet<&str> = base
            .as_object()
            .unwrap()
            .iter()
            .filter(|(key, value)| with.get(key.as_str()) != Some(value))
            .map(|(key, _)| key.as_str())
            .collect();
        let expected: BTreeSet<&str> = switched(c.change.name()).iter().copied().collect();
        assert_eq!(differing, expected, "{} -> {} ({})", c.base, c.with, c.change.name());
    }
}

#[test]
fn the_verdict_compares_signs() {
    assert_eq!(Verdict::of(-0.002, Some(-0.05)), Verdict::SameSign);
    assert_eq!(Verdict::of(0.004, Some(0.01)), Verdict::SameSign);
    assert_eq!(Verdict::of(-0.002, Some(0.001)), Verdict::OppositeSign);
    assert_eq!(Verdict::of(0.004, Some(-0.01)), Verdict::OppositeSign);
    assert_eq!(Verdict::of(0.0, Some(-0.01)), Verdict::PaperUnchanged);
    assert_eq!(Verdict::of(-0.01, Some(0.0)), Verdict::OursUnchanged);
    // Below the paper's printed precision (0.001) our sign says nothing either.
    assert_eq!(Verdict::of(0.003, Some(-0.0004)), Verdict::OursUnchanged);
    assert_eq!(Verdict::of(0.003, Some(0.0004)), Verdict::OursUnchanged);
    assert_eq!(Verdict::of(0.003, Some(-0.0006)), Verdict::OppositeSign);
    assert_eq!(Verdict::of(-0.01, None), Verdict::NotRun);
}

/// The constant-depth baseline of the made-up runs.
fn made_up_baseline() -> DepthErrors {
    DepthErrors { abs_rel: 0.5, sq_rel: 5.0, rmse: 13.0, rmse_log: 0.6, a1: 0.3, a2: 0.5, a3: 0.7 }
}

/// A made-up finished run of `id` with abs_rel `abs_rel` and every other metric of the baseline.
fn fabricated_run(id: &str, abs_rel: f32, baseline: DepthErrors) -> RowResult {
    let metrics = RunMetrics {
        row: id.to_string(),
        profile: "mini".to_string(),
        seed: 2021,
        steps: 100,
        test_images: 2,
        metrics: DepthErrors { abs_rel, ..baseline },
        ratio_median: 10.0,
        ratio_std: 0.1,
        ratios: vec![10.0, 10.0],
        constant_depth_baseline: baseline,
    };
    let checksums = RunChecksums {
        weights: "0".repeat(64),
        predictions: "1".repeat(64),
        metrics: "2".repeat(64),
        cpu: "test".to_string(),
        depth_encoder_weights: None,
        pose_encoder_weights: None,
        schema: Default::default(),
    };
    RowResult {
        row: crate::train::row(id),
        run: Some((metrics, checksums, None)),
        diverged: None,
        stale: false,
    }
}

/// Every row, with a made-up finished run of each row of `ran` (id, abs_rel) and no run of
/// the others.
fn made_up_results(ran: &[(&str, f32)], baseline: DepthErrors) -> Vec<RowResult> {
    all_rows()
        .into_iter()
        .map(|row| match ran.iter().find(|(id, _)| *id == row.id) {
            Some(&(id, abs_rel)) => fabricated_run(id, abs_rel, baseline),
            None => RowResult { row, run: None, diverged: None, stale: false },
        })
        .collect()
}

#[test]
fn a_row_with_constant_depth_is_named_and_left_out_of_the_count() {
    let baseline = made_up_baseline();
    // M0 learns (0.40), M2 predicts a constant depth (its metrics are the baseline's), M1
    // with auto-masking is better than M0 (the paper's sign too: 0.116 against 0.120).
    let results = made_up_results(&[("M0", 0.40), ("M2", 0.5), ("M1", 0.39)], baseline);
    let constant: Vec<&str> =
        results.iter().filter(|r| r.constant_depth()).map(|r| r.row.id.as_str()).collect();
    assert_eq!(constant, ["M2"]);

    let text = render(&results);
    assert!(
        text.contains("| uncertainty | M0 → M2 | +0.005 | +0.100 | a row's depth is constant |"),
        "{text}"
    );
    // M0 -> M1 is not one of the paper's ablations; none of the pairs has both rows running
    // and learning, so nothing is counted.
    assert!(text.contains("in 0 of the 0 comparisons"), "{text}");
    let only_m0: Vec<RowResult> = results
        .iter()
        .map(|r| if r.row.id == "M0" { r.clone() } else { RowResult { run: None, ..r.clone() } })
        .collect();
    assert_eq!(render(&only_m0), "", "no pair with both rows run: no table");
    let section = monodepth_repro::results::report::render(
        &monodepth_repro::results::section::Section::of_rows("mini", results.clone()),
        &[],
    );
    assert!(section.contains("| | | O, constant depth | 0.500 |"), "{section}");
    assert!(section.contains("| | | O | 0.400 |"), "{section}");
}

#[test]
fn a_diverged_row_is_named_and_left_out_of_the_count() {
    let baseline = made_up_baseline();
    // ResNet-50 finishes and DeResNet-50 diverged; M1 -> M3 (the motion map) both finish,
    // -0.010 against the paper's -0.002.
    let mut results = made_up_results(&[("ResNet-50", 0.26), ("M1", 0.30), ("M3", 0.29)], baseline);
    let de50 = results.iter_mut().find(|r| r.row.id == "DeResNet-50").expect("a Table 3 row");
    de50.diverged =
        Some(Divergence { step: 122, term: "smoothness".to_string(), value: "NaN".to_string() });
    let text = render(&results);
    assert!(
        text.contains(
            "| deformable convolutions | ResNet-50 → DeResNet-50 | -0.002 |  | a row diverged |"
        ),
        "{text}"
    );
    assert!(
        text.contains(
            "| deformable convolutions | ResNet-101 → DeResNet-101 | +0.002 |  | not run |"
        ),
        "{text}"
    );
    assert!(text.contains("| motion map | M1 → M3 | -0.002 | -0.010 | same sign |"), "{text}");
    assert!(text.contains("in 1 of the 1 comparisons"), "{text}");
}

#[test]
fn rows_from_different_cpus_are_named_and_left_out_of_the_count() {
    let baseline = made_up_baseline();
    // S1 -> S2 (auto-mask) on one CPU, S2 -> S4 (DW-SSIM) across two: the paper has -0.004
    // and +0.004; ours -0.100 and +0.010, both the paper's sign.
    let ran = [("S1", 0.40, "cpu a"), ("S2", 0.30, "cpu a"), ("S4", 0.31, "cpu b")];
    let results: Vec<RowResult> = all_rows()
        .into_iter()
        .map(|row| match ran.iter().find(|(id, _, _)| *id == row.id) {
            Some(&(id, abs_rel, cpu)) => {
                let mut result = fabricated_run(id, abs_rel, baseline);
                if let Some((_, checksums, _)) = result.run.as_mut() {
                    checksums.cpu = cpu.to_string();
                }
                result
            }
            None => RowResult { row, run: None, diverged: None, stale: false },
        })
        .collect();
    let text = render(&results);
    assert!(text.contains("| auto-mask | S1 → S2 | -0.004 | -0.100 | same sign |"), "{text}");
    assert!(
        text.contains(
            "| DW-SSIM | S2 → S4 | +0.004 | +0.010 | rows from different CPUs, not counted |"
        ),
        "{text}"
    );
    assert!(text.contains("in 1 of the 1 comparisons"), "{text}");
    let plotted: Vec<(String, Option<f64>)> =
        differences(&results).into_iter().map(|(label, _, ours)| (label, ours)).collect();
    let ours = |label: &str| plotted.iter().find(|(l, _)| l == label).and_then(|(_, o)| *o);
    assert!(ours("auto-mask: S1 → S2").is_some_and(|d| (d + 0.1).abs() < 1e-6), "{plotted:?}");
    assert_eq!(ours("DW-SSIM: S2 → S4"), None, "not drawn: {plotted:?}");
}
