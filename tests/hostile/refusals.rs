//! A refused run leaves nothing behind; runs of another seed have their own folder; the
//! commands that messages suggest work as printed.

use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::reproduce::{ReproduceOptions, rerun_command};
use monodepth_repro::train::run::{Checkpoints, run_dir};
use monodepth_repro::train::{RunOptions, TrainConfig, TrainProfile, run_row};

use super::{assert_exit, run_in, text};

fn r0(seed: u64) -> TrainConfig {
    TrainConfig::resolve(&crate::train::row("R0"), TrainProfile::Smoke, seed).unwrap()
}

#[test]
fn a_run_refused_for_bad_data_leaves_no_run_folder_and_the_next_good_run_starts() {
    let runs = tempfile::tempdir().unwrap();
    let empty = tempfile::tempdir().unwrap();
    let bad = RunOptions {
        data_dir: Some(empty.path().to_path_buf()),
        ..crate::train::options(runs.path(), Checkpoints::Off)
    };
    let error = run_row(&r0(DEFAULT_RUN_SEED), &bad).unwrap_err().to_string();
    assert!(error.contains("dataset.json"), "{error}");
    let dir = run_dir(runs.path(), &r0(DEFAULT_RUN_SEED));
    assert!(!dir.exists(), "the refused run left {}", dir.display());
    // Without --resume or --force, a run with good data now starts.
    crate::train::finished(
        &r0(DEFAULT_RUN_SEED),
        &crate::train::options(runs.path(), Checkpoints::Off),
    );
}

#[test]
fn a_forced_run_refused_for_bad_data_keeps_the_run_it_would_replace() {
    let runs = tempfile::tempdir().unwrap();
    let good = crate::train::options(runs.path(), Checkpoints::Off);
    let first = crate::train::finished(&r0(DEFAULT_RUN_SEED), &good);
    let empty = tempfile::tempdir().unwrap();
    let bad = RunOptions { data_dir: Some(empty.path().to_path_buf()), force: true, ..good };
    assert!(run_row(&r0(DEFAULT_RUN_SEED), &bad).is_err());
    let dir = run_dir(runs.path(), &r0(DEFAULT_RUN_SEED));
    let kept: monodepth_repro::record::RunChecksums =
        serde_json::from_slice(&std::fs::read(dir.join("checksums.json")).unwrap()).unwrap();
    assert_eq!(kept, first);
}

#[test]
fn runs_of_another_seed_live_in_their_own_folder() {
    let runs = std::path::Path::new("runs");
    assert_eq!(run_dir(runs, &r0(DEFAULT_RUN_SEED)), runs.join("smoke/R0"));
    assert_eq!(run_dir(runs, &r0(7)), runs.join("smoke-seed7/R0"));
    assert_eq!(run_dir(runs, &r0(7).with_steps(5)), runs.join("smoke-5steps-seed7/R0"));
}

#[test]
fn a_seed_7_run_beside_a_seed_2021_run_trains_and_keeps_both() {
    let runs = tempfile::tempdir().unwrap();
    let data = crate::train::smoke_root();
    let args = |seed: &str| {
        run_in(
            runs.path(),
            &[
                "reproduce",
                "R0",
                "--profile",
                "smoke",
                "--seed",
                seed,
                "--runs",
                ".",
                "--data",
                data.to_str().unwrap(),
            ],
        )
    };
    assert_exit(&args("2021"), 0);
    let seven = args("7");
    assert_exit(&seven, 0);
    assert!(!text(&seven).contains("older version"), "{}", text(&seven));
    assert!(runs.path().join("smoke/R0/checksums.json").is_file());
    assert!(runs.path().join("smoke-seed7/R0/checksums.json").is_file());
}

#[test]
fn the_suggested_force_command_repeats_every_option_that_decides_the_run() {
    let args = ReproduceOptions {
        rows: vec!["R0".into()],
        table: None,
        profile: TrainProfile::Smoke,
        seed: 7,
        data: Some("my data".into()),
        runs: "elsewhere".into(),
        steps: Some(3),
        resume: false,
        force: false,
        mode: monodepth_repro::train::reproduce::ReproduceMode::Train,
        seeds: 1,
        curve_every: None,
        ..ReproduceOptions::default()
    };
    assert_eq!(
        rerun_command(&args, "R0", "--force"),
        "monodepth-repro reproduce R0 --profile smoke --seed 7 --steps 3 --data 'my data' --runs elsewhere --force"
    );
    // The real-KITTI options decide the run's data, input and start: they are repeated too.
    let kitti = ReproduceOptions {
        rows: vec!["M3".into()],
        profile: TrainProfile::Full,
        data: Some("kitti raw".into()),
        split: Some("md2/splits".into()),
        image_format: monodepth_repro::data::layout::ImageFormat::Jpeg,
        resolution: Some((320, 96)),
        batch_size: Some(4),
        encoder_weights: Some("w/resnet50.pth".into()),
        pose_encoder_weights: Some("w/resnet 18.pth".into()),
        ..ReproduceOptions::default()
    };
    assert_eq!(
        rerun_command(&kitti, "M3", "--resume"),
        "monodepth-repro reproduce M3 --profile full --data 'kitti raw' --split md2/splits --ext jpg \
         --resolution 320x96 --batch-size 4 --encoder-weights w/resnet50.pth \
         --pose-encoder-weights 'w/resnet 18.pth' --resume"
    );
}

#[test]
fn a_printed_force_command_runs_as_printed() {
    let runs = tempfile::tempdir().unwrap();
    let data = crate::train::smoke_root();
    let base = [
        "reproduce",
        "R0",
        "--profile",
        "smoke",
        "--seed",
        "7",
        "--runs",
        ".",
        "--data",
        data.to_str().unwrap(),
    ];
    assert_exit(&run_in(runs.path(), &base), 0);
    let again = text(&run_in(runs.path(), &base));
    let command = again
        .split('`')
        .find(|part| part.starts_with("monodepth-repro reproduce"))
        .unwrap_or_else(|| panic!("no suggested command in {again}"))
        .to_string();
    let words: Vec<&str> = command.split_whitespace().skip(1).collect();
    assert!(words.contains(&"--seed") && words.contains(&"--force"), "{command}");
    assert_exit(&run_in(runs.path(), &words), 0);
}

#[test]
fn an_error_inside_the_hidden_work_folder_is_named_by_the_users_path() {
    use monodepth_repro::Error;
    use std::path::Path;
    let (work, out) = (Path::new("data/.mini.partial"), Path::new("data/mini"));
    let file = work.join("2011_09_26/calib_cam_to_cam.txt");
    let io = Error::io(&file, "writing", std::io::Error::other("disk full"));
    assert_eq!(
        io.with_path_prefix(work, out).to_string(),
        "data/mini/2011_09_26/calib_cam_to_cam.txt: writing: disk full"
    );
    let invalid = Error::invalid(file.display().to_string(), "expected PNG");
    assert_eq!(
        invalid.with_path_prefix(work, out).to_string(),
        "data/mini/2011_09_26/calib_cam_to_cam.txt: expected PNG"
    );
    let elsewhere = Error::parse("other/file.txt", "line 1");
    assert_eq!(elsewhere.with_path_prefix(work, out).to_string(), "other/file.txt: line 1");
}
