//! The pre-registration (issue 17, item 6): the committed file is valid, a bad one is
//! refused with what was expected, and its comparisons are decided from the records of every
//! registered seed.

use std::path::Path;

use monodepth_repro::results::preregistration::{Preregistration, decide_registered, render};
use monodepth_repro::results::records::record_runs;
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::{TrainConfig, TrainProfile};

#[test]
fn the_committed_preregistration_is_valid_and_names_only_the_papers_ablations() {
    let p = Preregistration::committed();
    assert!(p.seeds.len() >= 3, "issue 17: at least 3 seeds, found {:?}", p.seeds);
    assert!(!p.comparisons.is_empty());
}

fn registration(comparisons: &str, seeds: &str) -> String {
    format!(
        r#"{{"registered": "2026-12-18", "rationale": "test", "profile": "smoke", "steps": null,
            "seeds": {seeds}, "metric": "abs_rel", "margin": 0.005, "alpha": 0.05,
            "comparisons": {comparisons}}}"#
    )
}

#[test]
fn a_bad_preregistration_is_refused_with_what_was_expected() {
    let path = Path::new("my/prereg.json");
    let pair = r#"[{"base": "R0", "with": "R1"}]"#;
    let cases = [
        (registration(r#"[{"base": "R0", "with": "S2"}]"#, "[1, 2]"), "paper's ablations"),
        (registration(pair, "[1]"), "two distinct seeds"),
        (registration(pair, "[1, 1]"), "two distinct seeds"),
        (registration(&format!("[{0}, {0}]", &pair[1..pair.len() - 1]), "[1, 2]"), "twice"),
        (registration("[]", "[1, 2]"), "at least one comparison"),
        (registration(pair, "[1, 2]").replace("\"abs_rel\"", "\"a1\""), "abs_rel"),
        (registration(pair, "[1, 2]").replace("0.005", "-1"), "margin"),
        ("{}".to_string(), "pre-registration"),
    ];
    for (text, expected) in cases {
        let error = Preregistration::parse(path, &text).unwrap_err().to_string();
        assert!(
            error.contains("my/prereg.json") && error.contains(expected),
            "{expected}: {error}"
        );
    }
}

#[test]
fn the_registered_comparisons_are_decided_from_every_seeds_records() {
    let runs = tempfile::tempdir().unwrap();
    let results = tempfile::tempdir().unwrap();
    let options = crate::train::options(runs.path(), Checkpoints::Off);
    for seed in [2021, 2022] {
        for id in ["R0", "R1"] {
            let config =
                TrainConfig::resolve(&crate::train::row(id), TrainProfile::Smoke, seed).unwrap();
            crate::train::finished(&config, &options);
        }
    }
    let p = Preregistration::parse(
        Path::new("p.json"),
        &registration(
            r#"[{"base": "R0", "with": "R1"}, {"base": "R1", "with": "R2"}]"#,
            "[2021, 2022, 2023]",
        ),
    )
    .unwrap();
    assert_eq!(p.group(2021), "smoke");
    assert_eq!(p.group(2022), "smoke-seed2022");
    for seed in [2021, 2022] {
        record_runs(runs.path(), results.path(), &p.group(seed)).unwrap();
    }
    let outcomes = decide_registered(&p, results.path()).unwrap();
    assert_eq!(outcomes.len(), 2);
    // R0 -> R1: two seeds recorded (2023 has no runs), so a test with an interval.
    let first = &outcomes[0];
    assert_eq!(first.comparison.differences.len(), 2);
    let decision = first.decision.as_ref().expect("decided");
    assert_eq!(decision.summary.n, 2);
    assert!(decision.test.is_some());
    assert!((first.comparison.paper - (0.121 - 0.123)).abs() < 1e-9, "the paper's R1 - R0");
    // R1 -> R2: R2 never ran, so no decision yet.
    assert_eq!(outcomes[1].comparison.differences.len(), 0);
    assert!(outcomes[1].decision.is_none());
    let table = render(&p, &outcomes);
    assert!(table.contains("| min reprojection: R0 -> R1 |"), "{table}");
    assert!(table.contains("| auto-mask: R1 -> R2 | -0.002 | 0 | | | | not run | |"), "{table}");
    // The verdict and its reason in words, not as enum names.
    let verdict = format!("| {} | {} |", decision.verdict().word(), decision.reason.words());
    assert!(table.contains(&verdict), "{table}");
    assert!(!table.contains("Inconclusive") && !table.contains("Unresolved"), "{table}");
    assert!(!table.contains("Left out"), "{table}");

    // A seed whose two rows were computed on different kinds of CPU is left out and named.
    let set_cpu = |group: &str, cpu: &str| {
        let path = results.path().join(group).join("R1").join("checksums.json");
        let mut json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        json["cpu"] = serde_json::Value::String(cpu.to_string());
        std::fs::write(&path, serde_json::to_vec_pretty(&json).unwrap()).unwrap();
    };
    set_cpu(&p.group(2022), "x86_64: another kind");
    let outcomes = decide_registered(&p, results.path()).unwrap();
    assert_eq!(outcomes[0].mixed_cpu, vec![2022]);
    assert_eq!(outcomes[0].comparison.differences, first.comparison.differences[..1].to_vec());
    assert_eq!(outcomes[0].decision.as_ref().unwrap().summary.n, 1);
    assert!(outcomes[1].mixed_cpu.is_empty(), "R2 never ran");
    let table = render(&p, &outcomes);
    assert!(table.contains("Left out of `min reprojection: R0 -> R1`: seeds [2022]"), "{table}");
    set_cpu(&p.group(2021), "x86_64: another kind");
    let outcomes = decide_registered(&p, results.path()).unwrap();
    assert_eq!(outcomes[0].mixed_cpu, vec![2021, 2022]);
    assert!(outcomes[0].decision.is_none());
    let table = render(&p, &outcomes);
    assert!(
        table.contains("| min reprojection: R0 -> R1 | -0.002 | 0 | | | | not paired | |"),
        "{table}"
    );
}
