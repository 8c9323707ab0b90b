//! The verdict table (issue 18, item 3): every ablation belongs to one of the paper's
//! claims, the truth diagnostic beside a verdict is the mean paired difference on hand-made
//! diagnostics, and the table groups the registered comparisons by claim.

use std::path::Path;

use monodepth_repro::protocol::{PairedComparison, Params, decide};
use monodepth_repro::record::RunDiagnostics;
use monodepth_repro::results::comparisons::COMPARISONS;
use monodepth_repro::results::preregistration::{Preregistration, RegisteredOutcome};
use monodepth_repro::results::verdicts::{Claim, Probe, ProbeValue, TruthRegion, measure, render};
use serde_json::json;

#[test]
fn the_registration_covers_all_five_claims() {
    let registered: Vec<Claim> = Preregistration::committed()
        .comparisons
        .iter()
        .map(|p| {
            let c = COMPARISONS.iter().find(|c| c.base == p.base && c.with == p.with).unwrap();
            Claim::of(c.change)
        })
        .collect();
    for claim in Claim::ALL {
        assert!(registered.contains(&claim), "{claim:?} has no registered comparison");
    }
}

fn errors(abs_rel: f64) -> serde_json::Value {
    json!({"abs_rel": abs_rel, "sq_rel": 1.0, "rmse": 1.0, "rmse_log": 0.1,
           "a1": 0.5, "a2": 0.8, "a3": 0.9})
}

fn part(inside: f64, outside: f64) -> serde_json::Value {
    json!({"inside": errors(inside), "outside": errors(outside),
           "inside_pixels": 10, "outside_pixels": 90})
}

/// A row's diagnostics with abs_rel `moving` / `static_` on the moving objects and the rest,
/// and `median_over_floor` (`None`: unbounded).
fn diagnostics(
    row: &str,
    moving: f64,
    static_: f64,
    median_over_floor: Option<f64>,
) -> RunDiagnostics {
    serde_json::from_value(json!({
        "row": row,
        "bounds": {"floor": median_over_floor.map(|_| 0.1), "ceiling": median_over_floor.map(|_| 100.0)},
        "saturation": {"pixels": 100, "bound_share": 0.0, "median_depth": 1.0,
                       "median_over_floor": median_over_floor},
        "layout_prior": errors(0.3),
        "regions": {"moving": part(moving, static_), "depth_edges": part(0.4, 0.3)}
    }))
    .unwrap()
}

#[test]
fn the_truth_diagnostic_is_the_mean_paired_difference_inside_and_outside() {
    let per_seed = vec![
        vec![diagnostics("S1", 0.9, 0.3, Some(5.0)), diagnostics("S2", 0.4, 0.25, Some(14.0))],
        vec![diagnostics("S1", 0.8, 0.3, Some(7.0)), diagnostics("S2", 0.5, 0.3, Some(12.0))],
        // A seed without S2 takes no part.
        vec![diagnostics("S1", 0.1, 0.1, Some(1.0))],
    ];
    let moving = Probe::Region(TruthRegion::MovingObjects);
    let Some(ProbeValue::Region { inside, outside, seeds, .. }) =
        measure(moving, "S1", "S2", &per_seed)
    else {
        panic!("expected a region value");
    };
    assert_eq!(seeds, 2);
    assert!((inside - (-0.4)).abs() < 1e-6, "mean of -0.5 and -0.3: {inside}");
    assert!((outside - (-0.025)).abs() < 1e-6, "mean of -0.05 and 0: {outside}");
    // No exposure split recorded, no second row, or no probe: no value.
    assert_eq!(measure(Probe::Region(TruthRegion::ExposureChange), "S1", "S2", &per_seed), None);
    assert_eq!(measure(moving, "S1", "S3", &per_seed), None);
    assert_eq!(measure(Probe::None, "S1", "S2", &per_seed), None);

    let floor = measure(Probe::Floor, "S1", "S2", &per_seed).unwrap();
    let ProbeValue::Floor { base: Some(b), with: Some(w), seeds: 2 } = floor else {
        panic!("expected both floors over two seeds: {floor:?}");
    };
    assert!((b - 6.0).abs() < 1e-6 && (w - 13.0).abs() < 1e-6, "{b} {w}");
    assert_eq!(floor.cell(), "median / floor 6.0 -> 13.0 (2 seeds)");
    let unbounded =
        vec![vec![diagnostics("S2", 0.4, 0.2, Some(14.0)), diagnostics("L2", 0.4, 0.2, None)]];
    assert_eq!(
        measure(Probe::Floor, "S2", "L2", &unbounded).unwrap().cell(),
        "median / floor 14.0 -> none (1 seed)"
    );
}

#[test]
fn the_table_groups_the_registered_comparisons_by_claim_in_the_papers_order() {
    let registration = Preregistration::parse(
        Path::new("p.json"),
        r#"{"registered": "2026-12-19", "rationale": "test", "profile": "mini", "steps": 500,
            "seeds": [1, 2], "metric": "abs_rel", "margin": 0.005, "alpha": 0.05,
            "comparisons": [{"base": "S1", "with": "S2"}, {"base": "R2", "with": "S2"},
                            {"base": "ResNet-18", "with": "DeResNet-18"}]}"#,
    )
    .unwrap();
    let auto_mask = PairedComparison::new("auto-mask: S1 -> S2", -0.004, vec![-0.5, -0.3]);
    let representation =
        PairedComparison::new("scaled disparity for disparity: R2 -> S2", -0.002, vec![0.01, 0.02]);
    let decided =
        decide(&[auto_mask.clone(), representation.clone()], &Params::with_margin(0.005)).unwrap();
    let outcomes = vec![
        RegisteredOutcome {
            comparison: auto_mask,
            decision: Some(decided[0].clone()),
            mixed_cpu: vec![],
        },
        RegisteredOutcome {
            comparison: representation,
            decision: Some(decided[1].clone()),
            mixed_cpu: vec![],
        },
        RegisteredOutcome {
            comparison: PairedComparison::new(
                "deformable convolutions: ResNet-18 -> DeResNet-18",
                0.016,
                vec![],
            ),
            decision: None,
            mixed_cpu: vec![],
        },
    ];
    let per_seed = vec![
        vec![diagnostics("S1", 0.9, 0.3, Some(5.0)), diagnostics("S2", 0.4, 0.25, Some(14.0))],
        vec![diagnostics("S1", 0.8, 0.3, Some(7.0)), diagnostics("S2", 0.5, 0.3, Some(12.0))],
    ];
    let table = render(&registration, &outcomes, &per_seed);
    let lines: Vec<&str> =
        table.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| claim")).collect();
    assert_eq!(lines.len(), 3, "{table}");
    assert!(
        lines[0].starts_with(
            "| representation | scaled disparity for disparity: R2 -> S2 | -0.002 | +0.0150 | ["
        ),
        "{table}"
    );
    assert!(lines[0].ends_with("| 2 | unresolved | - |"), "R2 has no diagnostics here: {table}");
    let mean_interval = decided[0].test.as_ref().unwrap().interval;
    assert!(
        lines[1].starts_with(&format!(
            "| dynamic objects | auto-mask: S1 -> S2 | -0.004 | -0.4000 | [{:+.4}, {:+.4}] | 2 | {} |",
            mean_interval.lower,
            mean_interval.upper,
            format!("{:?}", decided[0].verdict()).to_lowercase()
        )),
        "{table}"
    );
    assert!(lines[1].ends_with("| moving objects -0.400, static -0.025 (2 seeds) |"), "{table}");
    assert_eq!(
        lines[2],
        "| architecture | deformable convolutions: ResNet-18 -> DeResNet-18 | +0.016 |  |  | 0 | not run | - |"
    );
    assert!(table.contains("500 steps, seeds [1, 2]"), "{table}");
    // Nothing run: no table.
    assert_eq!(render(&registration, &outcomes[2..], &per_seed), "");
}
