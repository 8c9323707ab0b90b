//! All 43 rows train on the smoke profile and give the pinned checksums (two tests, one per
//! paper table, so that the test harness runs them on both cores).
//!
//! Two tiers of pins:
//! - bits (`snapshots/train_smoke_checksums_table{2,3}.json`): the sha256 of weights,
//!   predictions and metrics, one set per CPU feature set they were pinned on (burn and gemm
//!   pick SIMD kernels at run time, see docs/training.md, "Determinism"). On a CPU whose
//!   fingerprint has no set the bit comparison is reported as not comparable on stderr;
//! - values (`snapshots/train_smoke_values_table{2,3}.json`, pinned on the first CPU of the
//!   bit pins): every row's loss curve (total and every term per step) and its metrics,
//!   compared on every CPU, so a change in training behaviour fails on any machine, not only
//!   on a pinning one. The first step's loss (the initial weights' forward pass) within
//!   [`FIRST_STEP_TOLERANCE`]; later steps and the metrics within [`RELATIVE_TOLERANCE`]; the
//!   a1-a3 threshold shares within [`SHARE_TOLERANCE`].
//!
//! `MONODEPTH_REPIN=1 cargo test train::smoke` rewrites this CPU's bit pins (adding its set
//! if it has none) and, on the first CPU of the bit pins, the values (say why in the commit).

use std::collections::BTreeMap;

use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::fingerprint::cpu_fingerprint;
use monodepth_repro::train::rows::table_rows;
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::{TrainConfig, TrainProfile};
use serde::{Deserialize, Serialize};

/// The bit pins of one CPU feature set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PinSet {
    cpu: String,
    rows: BTreeMap<String, [String; 3]>,
}

/// Every CPU's bit pins; the first set's CPU also pinned the values.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Pins {
    sets: Vec<PinSet>,
}

/// Relative tolerance of the first step's loss values: the same initial weights and batch on
/// another SIMD family differ only in the rounding of f32 sums, which the DW-SSIM's small
/// variances (c2 = 9e-6) amplify most. Measured between an AVX-512 Intel CPU (the value pins
/// until 2026-12-18) and an AVX2 AMD EPYC: at most 1.05e-5 (S5), 8.8e-7 in the rows without
/// DW-SSIM (R1).
const FIRST_STEP_TOLERANCE: f64 = 5e-5;

/// Relative tolerance of the later steps' losses and of the metrics: the first Adam step
/// amplifies the rounding differences (Adam divides by the root of tiny second moments).
/// Measured between the same two CPUs: at most 2.4e-3 (ResNet-50's scale-ratio std), 1.3e-3
/// for losses (DeResNet-101 at step 1).
const RELATIVE_TOLERANCE: f64 = 1e-2;

/// Absolute floor of every value comparison: the variance term of the disparity rows is about
/// 3e-16 (R5), where a relative tolerance means nothing.
const ABSOLUTE_FLOOR: f64 = 1e-12;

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
    let m: monodepth_repro::record::RunMetrics =
        serde_json::from_slice(&std::fs::read(dir.join("metrics.json")).unwrap()).unwrap();
    let e = m.metrics;
    let metrics =
        [e.abs_rel, e.sq_rel, e.rmse, e.rmse_log, e.a1, e.a2, e.a3, m.ratio_median, m.ratio_std]
            .map(|v| v as f64);
    Values { loss, metrics }
}

#[derive(Debug, Clone, Copy)]
enum Tolerance {
    /// [`SHARE_TOLERANCE`], absolute.
    Share,
    /// Relative to the larger magnitude.
    Relative(f64),
}

/// Where `found` is outside the tolerance of `pinned`, as readable lines.
fn value_differences(row: &str, pinned: &Values, found: &Values) -> Vec<String> {
    let mut out = Vec::new();
    let close = |a: f64, b: f64, tolerance: Tolerance| {
        let tol = match tolerance {
            Tolerance::Share => SHARE_TOLERANCE,
            Tolerance::Relative(r) => r * a.abs().max(b.abs()),
        };
        (a - b).abs() <= tol.max(ABSOLUTE_FLOOR)
    };
    if pinned.loss.len() != found.loss.len() {
        out.push(format!(
            "{row}: {} loss rows pinned, {} found",
            pinned.loss.len(),
            found.loss.len()
        ));
    }
    for (step, (p, f)) in pinned.loss.iter().zip(&found.loss).enumerate() {
        let tolerance =
            Tolerance::Relative(if step == 0 { FIRST_STEP_TOLERANCE } else { RELATIVE_TOLERANCE });
        if p.len() != f.len() || p.iter().zip(f).any(|(a, b)| !close(*a, *b, tolerance)) {
            out.push(format!("{row}: loss at step {step}: pinned {p:?}, found {f:?}"));
        }
    }
    for (i, (a, b)) in pinned.metrics.iter().zip(&found.metrics).enumerate() {
        let tolerance = if (4..7).contains(&i) {
            Tolerance::Share
        } else {
            Tolerance::Relative(RELATIVE_TOLERANCE)
        };
        if !close(*a, *b, tolerance) {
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
    let mut rows: BTreeMap<String, [String; 3]> = BTreeMap::new();
    let mut values = BTreeMap::new();
    for row in table_rows(table).unwrap() {
        let config = TrainConfig::resolve(&row, TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
        // M0 and M1 are the runs of L1 and L2, trained above in this table.
        let sums = match rows.get(&config.row) {
            Some(sums) => sums.clone(),
            None => {
                let sums = super::finished(&config, &options);
                [sums.weights, sums.predictions, sums.metrics]
            }
        };
        rows.insert(row.id.clone(), sums);
        values.insert(row.id.clone(), row_values(&runs.path().join("smoke").join(&config.row)));
    }
    assert_eq!(rows.len(), expected_rows);
    let found = PinSet { cpu: cpu_fingerprint(), rows };
    let root = crate::common::repo_root();
    let path = root.join(format!("snapshots/train_smoke_checksums_table{table}.json"));
    let values_path = root.join(format!("snapshots/train_smoke_values_table{table}.json"));
    let mut pinned: Pins = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let values_cpu = pinned.sets.first().map(|set| set.cpu.clone());
    if std::env::var_os("MONODEPTH_REPIN").is_some() {
        match pinned.sets.iter_mut().find(|set| set.cpu == found.cpu) {
            Some(set) => *set = found.clone(),
            None => pinned.sets.push(found.clone()),
        }
        let text = serde_json::to_string_pretty(&pinned).unwrap() + "\n";
        std::fs::write(&path, text).unwrap();
        if values_cpu.is_none_or(|cpu| cpu == found.cpu) {
            std::fs::write(&values_path, serde_json::to_string_pretty(&values).unwrap() + "\n")
                .unwrap();
        }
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
    // Tier 1, on a CPU with pins: the bits.
    let Some(set) = pinned.sets.iter().find(|set| set.cpu == found.cpu) else {
        let cpus: Vec<&str> = pinned.sets.iter().map(|set| set.cpu.as_str()).collect();
        eprintln!(
            "bits NOT COMPARABLE: the smoke checksums in {} were pinned on CPUs with features\n  {}\n\
             and this CPU has\n  {}\nburn selects SIMD kernels from these features, so the bits \
             differ by design. The value pins ({}) were compared and passed; the run-to-run, \
             thread-count and resume tests still apply.",
            path.display(),
            cpus.join("\n  "),
            found.cpu,
            values_path.display()
        );
        return;
    };
    let differing: Vec<&String> =
        found.rows.keys().filter(|id| set.rows.get(*id) != found.rows.get(*id)).collect();
    assert!(
        differing.is_empty(),
        "rows whose smoke checksums changed on this CPU: {differing:?}\nfound: {}",
        serde_json::to_string_pretty(&found).unwrap()
    );
}

#[test]
fn rows_that_repeat_a_row_are_pinned_to_its_run() {
    let read = |table: u32| -> Pins {
        let path = crate::common::repo_root()
            .join(format!("snapshots/train_smoke_checksums_table{table}.json"));
        serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
    };
    let (table2, table3) = (read(2), read(3));
    assert_eq!(table2.sets.len(), table3.sets.len(), "both tables pinned on the same CPUs");
    for (two, three) in table2.sets.iter().zip(&table3.sets) {
        assert_eq!(two.cpu, three.cpu);
        // M0, M1 and ResNet-18 resolve to L1's, L2's and M3's runs (`TableRow::same_run_as`):
        // the same three files.
        assert_eq!(two.rows["M3"], three.rows["ResNet-18"], "on {}", two.cpu);
        assert_eq!(two.rows["L1"], two.rows["M0"], "on {}", two.cpu);
        assert_eq!(two.rows["L2"], two.rows["M1"], "on {}", two.cpu);
    }
}
