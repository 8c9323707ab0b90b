//! Thread count and interruption do not change a run's bits.

use std::path::Path;
use std::process::Command;

use monodepth_repro::record::RunDir;
use monodepth_repro::record::{RunChecksums, Timing};
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::run::{Checkpoints, run_dir};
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

/// `row` on the smoke profile, trained for `steps` steps.
fn smoke_config(row: &str, steps: u64) -> TrainConfig {
    let mut config =
        TrainConfig::resolve(&super::row(row), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    config.steps = steps;
    config
}

#[test]
fn a_resumed_run_ends_with_the_checksums_of_an_uninterrupted_one() {
    // C3: min reprojection + depth consistency, auto-mask tie noise and the motion map.
    let config = smoke_config("C3", 3);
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

    // The time of both invocations is kept: the resumed run's is the first's plus its own.
    let timing = |runs: &Path| -> Timing {
        serde_json::from_slice(&std::fs::read(run_dir(runs, &config).join("timing.json")).unwrap())
            .unwrap()
    };
    let (straight, resumed) = (timing(straight.path()), timing(interrupted.path()));
    let (one, two) = (straight.spent.unwrap(), resumed.spent.unwrap());
    assert_eq!((one.invocations, two.invocations), (1, 2));
    assert_eq!(resumed.steps_run, 1, "the resumed invocation trains the last step alone");
    assert!(
        two.wall_seconds > resumed.train_seconds + resumed.eval_seconds,
        "the first invocation's time is kept: {two:?} against {resumed:?}"
    );
    assert!(one.wall_seconds >= straight.train_seconds + straight.eval_seconds, "{one:?}");
    if cfg!(unix) {
        let (cpu_one, cpu_two) = (one.cpu_seconds.unwrap(), two.cpu_seconds.unwrap());
        assert!(cpu_one > 0.0 && cpu_two > 0.0, "{one:?} {two:?}");
    }
}

#[test]
fn a_checkpoint_written_before_the_time_was_kept_resumes_with_its_time_unknown() {
    let config = smoke_config("S2", 2);
    let runs = tempfile::tempdir().unwrap();
    let stop =
        RunOptions { stop_after: Some(1), ..super::options(runs.path(), Checkpoints::Periodic) };
    assert!(matches!(run_row(&config, &stop).unwrap(), RunStatus::Stopped { steps: 1 }));
    // Rewrite the checkpoint's state as an older binary wrote it: no `spent`.
    let state_path = run_dir(runs.path(), &config).join("checkpoint").join("state.json");
    let mut state: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&state_path).unwrap()).unwrap();
    assert!(state["spent"]["invocations"] == 1, "{state}");
    state.as_object_mut().unwrap().remove("spent");
    std::fs::write(&state_path, serde_json::to_vec(&state).unwrap()).unwrap();
    let resume = RunOptions { resume: true, ..super::options(runs.path(), Checkpoints::Periodic) };
    super::finished(&config, &resume);
    let timing: Timing = serde_json::from_slice(
        &std::fs::read(run_dir(runs.path(), &config).join("timing.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(timing.spent, None, "unknown, not the last invocation's alone");
    assert_eq!(timing.steps_run, 1);
}
