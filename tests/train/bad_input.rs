//! Refusals: an existing run, a run of another configuration, a corrupted dataset, a
//! diverging run, an unknown row id.

use std::process::Command;

use monodepth_repro::Error;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::{RunOptions, TrainConfig, TrainProfile, run_row};

fn r0() -> TrainConfig {
    TrainConfig::resolve(&super::row("R0"), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap()
}

#[test]
fn an_existing_run_is_not_overwritten_without_force() {
    let runs = tempfile::tempdir().unwrap();
    let options = super::options(runs.path(), Checkpoints::Off);
    let first = super::finished(&r0(), &options);
    let error = run_row(&r0(), &options).unwrap_err().to_string();
    assert!(error.contains("finished run exists") && error.contains("--force"), "{error}");
    let again = super::finished(&r0(), &RunOptions { force: true, ..options });
    assert_eq!(first, again);
}

#[test]
fn reproduce_names_a_finished_run_of_another_configuration_instead_of_keeping_it() {
    use monodepth_repro::train::reproduce::{ReproduceOptions, reproduce};
    let runs = tempfile::tempdir().unwrap();
    let mut older = r0();
    older.optimizer.learning_rate = 2e-4; // as if an older version had resolved R0 so
    super::finished(&older, &super::options(runs.path(), Checkpoints::Off));
    let checksums = runs.path().join("smoke/R0/checksums.json");
    let before = std::fs::read(&checksums).unwrap();
    let args = |force| ReproduceOptions {
        rows: vec!["R0".to_string()],
        table: None,
        profile: TrainProfile::Smoke,
        seed: DEFAULT_RUN_SEED,
        data: Some(super::smoke_root()),
        runs: runs.path().to_path_buf(),
        steps: None,
        resume: true,
        force,
        mode: monodepth_repro::train::reproduce::ReproduceMode::Train,
        seeds: 1,
        curve_every: None,
        ..ReproduceOptions::default()
    };
    let error = reproduce(&args(false)).unwrap_err().to_string();
    assert!(error.contains("another configuration") && error.contains("R0"), "{error}");
    assert!(error.contains("--force"), "{error}");
    assert_eq!(std::fs::read(&checksums).unwrap(), before, "the older run is left as it was");
    reproduce(&args(true)).unwrap();
    assert_ne!(std::fs::read(&checksums).unwrap(), before);
    reproduce(&args(false)).expect("a run of this configuration is kept");
}

#[test]
fn a_dataset_that_does_not_match_its_manifest_is_refused_before_training() {
    let copy = tempfile::tempdir().unwrap();
    let root = copy.path().join("smoke");
    copy_dir(&super::smoke_root(), &root);
    let split = root.join("splits/train_files.txt");
    let mut text = std::fs::read_to_string(&split).unwrap();
    text.push('\n');
    std::fs::write(&split, text).unwrap();
    let runs = tempfile::tempdir().unwrap();
    let options =
        RunOptions { data_dir: Some(root), ..super::options(runs.path(), Checkpoints::Off) };
    let error = run_row(&r0(), &options).unwrap_err().to_string();
    assert!(error.contains("manifest") && error.contains("train_files.txt"), "{error}");
    assert!(!runs.path().join("smoke/R0/loss.csv").exists());
}

#[test]
fn a_non_finite_loss_stops_the_run_naming_row_step_and_term() {
    let mut config = r0();
    config.optimizer.learning_rate = 1e30;
    config.checkpoint_every = 1;
    let runs = tempfile::tempdir().unwrap();
    let error = run_row(&config, &super::options(runs.path(), Checkpoints::Periodic)).unwrap_err();
    match &error {
        Error::Diverged { row, step, term, value, checkpoint } => {
            assert_eq!(row, "R0");
            assert_eq!(*step, 1);
            assert!(!value.is_finite());
            assert!(["photometric", "smoothness", "variance"].contains(&term.as_str()), "{term}");
            assert!(checkpoint.ends_with("checkpoint"), "{checkpoint}");
        }
        other => panic!("expected a divergence, found {other}"),
    }
    let message = error.to_string();
    assert!(message.contains("row R0") && message.contains("step 1"), "{message}");
    let state =
        std::fs::read_to_string(runs.path().join("smoke/R0/checkpoint/state.json")).unwrap();
    assert!(state.contains("\"next_step\": 1"), "{state}");
    assert!(!runs.path().join("smoke/R0/metrics.json").exists());
}

#[test]
fn the_cli_lists_the_valid_ids_for_an_unknown_row() {
    let output = Command::new(env!("CARGO_BIN_EXE_monodepth-repro"))
        .args(["reproduce", "X1", "--profile", "smoke"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("\"X1\"") && stderr.contains("R0") && stderr.contains("DeResNet-101"),
        "{stderr}"
    );
}

fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}
