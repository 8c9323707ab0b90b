//! Thread count and interruption do not change a run's bits.

use std::path::Path;
use std::process::Command;

use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::run::{Checkpoints, RunChecksums, run_dir};
use monodepth_repro::train::run_dir::RunDir;
use monodepth_repro::train::{RunOptions, RunStatus, TrainConfig, TrainProfile, run_row};

fn reproduce(runs: &Path, threads: &str) {
    let output = Command::new(env!("CARGO_BIN_EXE_monodepth-repro"))
        .args(["reproduce", "DeResNet-18", "C2", "--profile", "smoke", "--data"])
        .arg(super::smoke_root())
        .arg("--runs")
        .arg(runs)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

fn checksums(runs: &Path, row: &str) -> RunChecksums {
    let path = runs.join("smoke").join(row).join("checksums.json");
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn one_and_two_threads_give_identical_checksums() {
    let (one, two) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    reproduce(one.path(), "1");
    reproduce(two.path(), "2");
    for row in ["DeResNet-18", "C2"] {
        assert_eq!(checksums(one.path(), row), checksums(two.path(), row), "row {row}");
        let loss =
            |dir: &Path| std::fs::read(dir.join("smoke").join(row).join("loss.csv")).unwrap();
        assert_eq!(loss(one.path()), loss(two.path()), "row {row}: loss curves");
    }
}

#[test]
fn a_resumed_run_ends_with_the_checksums_of_an_uninterrupted_one() {
    // C3: min reprojection + depth consistency, auto-mask tie noise and the motion map.
    let config = {
        let mut c =
            TrainConfig::resolve(&super::row("C3"), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
        c.steps = 3;
        c
    };
    let straight = tempfile::tempdir().unwrap();
    let expected = super::finished(&config, &super::options(straight.path(), Checkpoints::Off));

    let interrupted = tempfile::tempdir().unwrap();
    let stop = RunOptions {
        stop_after: Some(2),
        ..super::options(interrupted.path(), Checkpoints::Periodic)
    };
    assert!(matches!(run_row(&config, &stop).unwrap(), RunStatus::Stopped { steps: 2 }));
    // An outcome of an earlier attempt (here a made-up divergence) does not outlive the resume.
    let diverged = RunDir::new(run_dir(interrupted.path(), &config)).diverged();
    std::fs::write(&diverged, r#"{"step": 2, "term": "total", "value": "NaN"}"#).unwrap();
    let resume =
        RunOptions { resume: true, ..super::options(interrupted.path(), Checkpoints::Periodic) };
    let resumed = super::finished(&config, &resume);
    assert_eq!(resumed, expected);
    assert!(!diverged.exists(), "a stale {} is removed by the resume", diverged.display());
    let loss = |runs: &Path| std::fs::read(run_dir(runs, &config).join("loss.csv")).unwrap();
    assert_eq!(loss(interrupted.path()), loss(straight.path()));
}
