//! All 43 rows train on the smoke profile and give the pinned checksums (two tests, one per
//! paper table, so that the test harness runs them on both cores).
//!
//! The pins (`snapshots/train_smoke_checksums_table{2,3}.json`) hold for one CPU feature set: burn picks
//! SIMD kernels at run time. On a CPU with another fingerprint the comparison is reported as
//! not comparable (loudly, on stderr) instead of failing with unexplained digests; the
//! thread-count and resume tests (determinism.rs) still compare runs on that machine.
//! `MONODEPTH_REPIN=1 cargo test train::smoke` rewrites the pins (say why in the commit).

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
    for row in table_rows(table).unwrap() {
        let config = TrainConfig::resolve(&row, TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
        let sums = super::finished(&config, &options);
        rows.insert(row.id.clone(), [sums.weights, sums.predictions, sums.metrics]);
    }
    assert_eq!(rows.len(), expected_rows);
    let found = Pins { cpu: cpu_fingerprint(), rows };
    let path = crate::common::repo_root()
        .join(format!("snapshots/train_smoke_checksums_table{table}.json"));
    if std::env::var_os("MONODEPTH_REPIN").is_some() {
        let text = serde_json::to_string_pretty(&found).unwrap() + "\n";
        std::fs::write(&path, text).unwrap();
        return;
    }
    let pinned: Pins = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    if pinned.cpu != found.cpu {
        eprintln!(
            "NOT COMPARABLE: the smoke checksums in {} were pinned on a CPU with features\n  {}\n\
             and this CPU has\n  {}\nburn selects SIMD kernels from these features, so the bits \
             differ by design. The run-to-run, thread-count and resume tests still apply.",
            path.display(),
            pinned.cpu,
            found.cpu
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
