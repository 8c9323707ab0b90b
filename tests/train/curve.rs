//! The learning curve (issue 17, item 5): evaluations on the validation split while a run
//! trains change nothing the training computes, survive an interruption, and parse back.

use std::path::Path;

use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::curve::{CURVE_HEADER, curve_csv, parse_curve_csv};
use monodepth_repro::train::run::{Checkpoints, run_dir};
use monodepth_repro::train::run_dir::RunDir;
use monodepth_repro::train::{
    LearningCurve, RunOptions, RunStatus, TrainConfig, TrainProfile, run_row,
};

fn s2_three_steps() -> TrainConfig {
    let mut c =
        TrainConfig::resolve(&super::row("S2"), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    c.steps = 3;
    c
}

fn curve_text(runs: &Path, config: &TrainConfig) -> String {
    std::fs::read_to_string(RunDir::new(run_dir(runs, config)).curve()).unwrap()
}

#[test]
fn a_curve_changes_no_bit_of_the_run_and_survives_a_resume() {
    let config = s2_three_steps();
    let plain = tempfile::tempdir().unwrap();
    let expected = super::finished(&config, &super::options(plain.path(), Checkpoints::Off));
    assert!(!RunDir::new(run_dir(plain.path(), &config)).curve().exists());

    let with_curve = |runs: &Path| RunOptions {
        curve: LearningCurve::Every(1),
        ..super::options(runs, Checkpoints::Periodic)
    };
    let straight = tempfile::tempdir().unwrap();
    assert_eq!(super::finished(&config, &with_curve(straight.path())), expected);
    let text = curve_text(straight.path(), &config);
    let points = parse_curve_csv(Path::new("curve.csv"), &text).unwrap();
    let steps: Vec<u64> = points.iter().map(|p| p.step).collect();
    assert_eq!(steps, [0, 1, 2, 3], "one point before training and one per step:\n{text}");
    for p in &points {
        assert!(p.abs_rel > 0.0 && p.baseline_abs_rel > 0.0, "{p:?}");
        assert!((0.0..=1.0).contains(&p.bound_share), "{p:?}");
        assert!(p.median_depth >= 0.1 && p.median_depth <= 100.0, "S2's range: {p:?}");
    }
    assert_eq!(curve_csv(&points), text, "the file is what curve_csv writes");

    let interrupted = tempfile::tempdir().unwrap();
    let stop = RunOptions { stop_after: Some(2), ..with_curve(interrupted.path()) };
    assert!(matches!(run_row(&config, &stop).unwrap(), RunStatus::Stopped { steps: 2 }));
    let resume = RunOptions { resume: true, ..with_curve(interrupted.path()) };
    assert_eq!(super::finished(&config, &resume), expected);
    assert_eq!(curve_text(interrupted.path(), &config), text, "the resumed curve is the same");
}

#[test]
fn a_damaged_curve_file_is_refused_with_its_line() {
    let path = Path::new("runs/x/curve.csv");
    let error = parse_curve_csv(path, "step,abs_rel\n").unwrap_err().to_string();
    assert!(error.contains("runs/x/curve.csv") && error.contains("line 1"), "{error}");
    let bad = format!("{CURVE_HEADER}\n0,1,1,1,1,1,0,1\n5,1,1,x,1,1,0,1\n");
    let error = parse_curve_csv(path, &bad).unwrap_err().to_string();
    assert!(error.contains("line 3") && error.contains("numbers"), "{error}");
    let backwards = format!("{CURVE_HEADER}\n5,1,1,1,1,1,0,1\n5,1,1,1,1,1,0,1\n");
    let error = parse_curve_csv(path, &backwards).unwrap_err().to_string();
    assert!(error.contains("line 3") && error.contains("increasing"), "{error}");
}
