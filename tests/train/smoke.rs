//! All 43 rows train on the smoke profile and give the pinned checksums (two tests, one per
//! paper table, so that the test harness runs them on both cores).
//!
//! Two tiers of pins:
//! - bits (`snapshots/train_smoke_checksums_table{2,3}.json`): the sha256 of weights,
//!   predictions and metrics. They hold for one CPU feature set (burn and gemm pick SIMD
//!   kernels at run time, see REPRODUCING.md); on a CPU with another fingerprint the bit
//!   comparison is reported as not comparable on stderr;
//! - values (`snapshots/train_smoke_values_table{2,3}.json`): every row's loss curve (total
//!   and every term per step) and its metrics, compared on every CPU within
//!   [`RELATIVE_TOLERANCE`] (the a1-a3 threshold shares within [`SHARE_TOLERANCE`]), so a change
//!   in training behaviour fails on any machine, not only on the pinning one.
//!
//! `MONODEPTH_REPIN=1 cargo test train::smoke` rewrites both (say why in the commit).

use std::collections::BTreeMap;

use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::fingerprint::cpu_fingerprint;
use monodepth_repro::train::rows::table_rows;
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::{TrainConfig, TrainProfile};
use serde::{Deserialize, Serialize};

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Pins {
    cpu: String,
    rows: BTreeMap<String, [String; 3]>,
}

/// Relative tolerance of the value pins: kernels of another SIMD family round differently
/// (last bits of f32 sums), which two Adam steps and the evaluation carry far below this.
const RELATIVE_TOLERANCE: f64 = 1e-4;

/// Absolute tolerance of the a1, a2, a3 shares: a pixel whose ratio sits on a threshold may
/// cross it under another rounding (one pixel of the smoke test set is below 1e-4).
const SHARE_TOLERANCE: f64 = 2e-3;

/// A row's loss curve (per step: total, then every term in loss.csv order) and metrics.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Values {
    loss: Vec<Vec<f64>>,
    /// abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3, scale ratio median, ratio std.
    metrics: [f64; 9],
}

fn row_values(dir: &std::path::Path) -> Values {
    let csv = std::fs::read_to_string(dir.join("loss.csv")).unwrap();
    let loss = csv
        .lines()
        .skip(1)
        .map(|line| line.split(',').skip(2).map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    let m: monodepth_repro::train::evaluate::RunMetrics =
        serde_json::from_slice(&std::fs::read(dir.join("metrics.json")).unwrap()).unwrap();
    let e = m.metrics;
    let metrics =
        [e.abs_rel, e.sq_rel, e.rmse, e.rmse_log, e.a1, e.a2, e.a3, m.ratio_median, m.ratio_std]
            .map(|v| v as f64);
    Values { loss, metrics }
}

/// Where `found` is outside the tolerance of `pinned`, as readable lines.
fn value_differences(row: &str, pinned: &Values, found: &Values) -> Vec<String> {
    let mut out = Vec::new();
    let close = |a: f64, b: f64, share: bool| {
        let tol = if share { SHARE_TOLERANCE } else { RELATIVE_TOLERANCE * a.abs().max(b.abs()) };
        (a - b).abs() <= tol.max(1e-9)
    };
    if pinned.loss.len() != found.loss.len() {
        out.push(format!(
            "{row}: {} loss rows pinned, {} found",
            pinned.loss.len(),
            found.loss.len()
        ));
    }
    for (step, (p, f)) in pinned.loss.iter().zip(&found.loss).enumerate() {
        if p.len() != f.len() || p.iter().zip(f).any(|(a, b)| !close(*a, *b, false)) {
            out.push(format!("{row}: loss at step {step}: pinned {p:?}, found {f:?}"));
        }
    }
    for (i, (a, b)) in pinned.metrics.iter().zip(&found.metrics).enumerate() {
        if !close(*a, *b, (4..7).contains(&i)) {
            out.push(format!("{row}: metric {i}: pinned {a}, found {b}"));
        }
    }
    out
}

#[test]
fn every_table_2_row_trains_on_the_smoke_profile_to_its_pinned_checksums() {
    check_table(2, 33);
}

#[test]
fn every_table_3_row_trains_on_the_smoke_profile_to_its_pinned_checksums() {
    check_table(3, 10);
}

fn check_table(table: u32, expected_rows: usize) {
    let runs = tempfile::tempdir().unwrap();
    let options = super::options(runs.path(), Checkpoints::Off);
    let mut rows = BTreeMap::new();
    let mut values = BTreeMap::new();
    for row in table_rows(table).unwrap() {
        let config = TrainConfig::resolve(&row, TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
        let sums = super::finished(&config, &options);
        rows.insert(row.id.clone(), [sums.weights, sums.predictions, sums.metrics]);
        values.insert(row.id.clone(), row_values(&runs.path().join("smoke").join(&row.id)));
    }
    assert_eq!(rows.len(), expected_rows);
    let found = Pins { cpu: cpu_fingerprint(), rows };
    let root = crate::common::repo_root();
    let path = root.join(format!("snapshots/train_smoke_checksums_table{table}.json"));
    let values_path = root.join(format!("snapshots/train_smoke_values_table{table}.json"));
    if std::env::var_os("MONODEPTH_REPIN").is_some() {
        let text = serde_json::to_string_pretty(&found).unwrap() + "\n";
        std::fs::write(&path, text).unwrap();
        std::fs::write(&values_path, serde_json::to_string_pretty(&values).unwrap() + "\n")
            .unwrap();
        return;
    }
    // Tier 2, on every CPU: the values within tolerance.
    let pinned_values: BTreeMap<String, Values> =
        serde_json::from_slice(&std::fs::read(&values_path).unwrap()).unwrap();
    assert_eq!(
        pinned_values.keys().collect::<Vec<_>>(),
        values.keys().collect::<Vec<_>>(),
        "the rows of {}",
        values_path.display()
    );
    let outside: Vec<String> = values
        .iter()
        .flat_map(|(row, found)| value_differences(row, &pinned_values[row], found))
        .collect();
    assert!(
        outside.is_empty(),
        "smoke values outside tolerance of {}:\n{}",
        values_path.display(),
        outside.join("\n")
    );
    // Tier 1, on the pinning CPU's feature set: the bits.
    let pinned: Pins = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    if pinned.cpu != found.cpu {
        eprintln!(
            "bits NOT COMPARABLE: the smoke checksums in {} were pinned on a CPU with features\n  {}\n\
             and this CPU has\n  {}\nburn selects SIMD kernels from these features, so the bits \
             differ by design. The value pins ({}) were compared and passed; the run-to-run, \
             thread-count and resume tests still apply.",
            path.display(),
            pinned.cpu,
            found.cpu,
            values_path.display()
        );
        return;
    }
    let differing: Vec<&String> =
        found.rows.keys().filter(|id| pinned.rows.get(*id) != found.rows.get(*id)).collect();
    assert!(
        differing.is_empty(),
        "rows whose smoke checksums changed: {differing:?}\nfound: {}",
        serde_json::to_string_pretty(&found).unwrap()
    );
}

#[test]
fn table_3s_resnet_18_row_is_m3() {
    let read = |table: u32| -> Pins {
        let path = crate::common::repo_root()
            .join(format!("snapshots/train_smoke_checksums_table{table}.json"));
        serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
    };
    let (m3, resnet18) = (&read(2).rows["M3"], &read(3).rows["ResNet-18"]);
    // Same settings and seed: same weights and predictions; metrics.json names the row.
    assert_eq!(m3[..2], resnet18[..2]);
}
