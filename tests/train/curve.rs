//! The learning curve (issue 17, item 5): evaluations on the validation split while a run
//! trains change nothing the training computes, survive an interruption, and parse back.

use std::path::Path;

use monodepth_repro::record::RunDir;
use monodepth_repro::record::curve::{CURVE_HEADER, curve_csv, parse_curve_csv};
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::run::{Checkpoints, run_dir};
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

#[test]
fn a_curve_of_an_older_configuration_is_not_shown_beside_the_current_ones() {
    use monodepth_repro::results::rows::collect;
    use monodepth_repro::results::truth::collect_curves;
    let results = tempfile::tempdir().unwrap();
    let group = results.path().join("smoke-3steps");
    let point = "0,5e-1,3e-1,1.3e1,5.5e-1,1e1,0e0,1e0\n100,3e-1,5e-1,7.7e0,5.5e-1,1.7e1,0e0,1e0\n";
    let curve = format!("{CURVE_HEADER}\n{point}");
    // S2: a run of this code still training (its config.json is what S2 resolves to now).
    let s2 = RunDir::new(group.join("S2"));
    std::fs::create_dir_all(s2.path()).unwrap();
    std::fs::write(s2.config(), serde_json::to_vec_pretty(&s2_three_steps()).unwrap()).unwrap();
    std::fs::write(s2.curve(), &curve).unwrap();
    // M3: a record whose configuration this code no longer resolves.
    let m3 = RunDir::new(group.join("M3"));
    std::fs::create_dir_all(m3.path()).unwrap();
    let mut old = s2_three_steps();
    old.row = "M3".into();
    std::fs::write(m3.config(), serde_json::to_vec_pretty(&old).unwrap()).unwrap();
    std::fs::write(m3.curve(), &curve).unwrap();

    let rows = collect(results.path(), "smoke-3steps").unwrap();
    let stale: Vec<&str> = rows.iter().filter(|r| r.stale).map(|r| r.row.id.as_str()).collect();
    // Table 3's ResNet-18 reads M3's record (M3's run).
    assert_eq!(stale, ["M3", "ResNet-18"], "M3's record is of S2's settings, not M3's");
    let curves = collect_curves(results.path(), "smoke-3steps", &rows).unwrap();
    let shown: Vec<&str> = curves.iter().map(|(row, _)| row.as_str()).collect();
    assert_eq!(shown, ["S2"]);
    assert_eq!(curves[0].1.len(), 2);
}

#[test]
fn a_run_that_two_rows_share_is_one_curve_labelled_with_both() {
    use monodepth_repro::results::rows::collect;
    use monodepth_repro::results::truth::collect_curves;
    let results = tempfile::tempdir().unwrap();
    let group = results.path().join("smoke-3steps");
    let curve = format!("{CURVE_HEADER}\n0,5e-1,3e-1,1.3e1,5.5e-1,1e1,0e0,1e0\n");
    // M3's run, still training: Table 3's ResNet-18 repeats M3's settings and reads it.
    let mut m3 =
        TrainConfig::resolve(&super::row("M3"), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    m3.steps = 3;
    let dir = RunDir::new(group.join("M3"));
    std::fs::create_dir_all(dir.path()).unwrap();
    std::fs::write(dir.config(), serde_json::to_vec_pretty(&m3).unwrap()).unwrap();
    std::fs::write(dir.curve(), &curve).unwrap();

    let rows = collect(results.path(), "smoke-3steps").unwrap();
    let curves = collect_curves(results.path(), "smoke-3steps", &rows).unwrap();
    let shown: Vec<&str> = curves.iter().map(|(row, _)| row.as_str()).collect();
    assert_eq!(shown, ["M3 = ResNet-18"], "one curve for the one run, not a copy per row");
}

#[test]
fn a_run_still_training_is_recorded_as_such_with_its_last_curve_step() {
    use monodepth_repro::results::records::{RecordChange, record_runs};
    let (runs, results) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let config = s2_three_steps();
    let dir = RunDir::new(runs.path().join("smoke-3steps").join("S2"));
    std::fs::create_dir_all(dir.path()).unwrap();
    std::fs::write(dir.config(), serde_json::to_vec_pretty(&config).unwrap()).unwrap();
    std::fs::write(dir.curve(), format!("{CURVE_HEADER}\n0,5e-1,3e-1,1.3e1,5.5e-1,1e1,0e0,1e0\n"))
        .unwrap();
    let record = results.path().join("smoke-3steps").join("S2");
    let changes = record_runs(runs.path(), results.path(), "smoke-3steps").unwrap();
    assert_eq!(changes, [RecordChange::Training(record.clone(), Some(0))]);

    let two = "0,5e-1,3e-1,1.3e1,5.5e-1,1e1,0e0,1e0\n2,3e-1,5e-1,7.7e0,5.5e-1,1.7e1,0e0,1e0\n";
    std::fs::write(dir.curve(), format!("{CURVE_HEADER}\n{two}")).unwrap();
    let changes = record_runs(runs.path(), results.path(), "smoke-3steps").unwrap();
    assert_eq!(changes, [RecordChange::Training(record.clone(), Some(2))]);
    let said = changes[0].to_string();
    assert!(said.contains("still training") && said.contains("to step 2"), "{said}");
    assert!(RunDir::new(&record).curve().is_file());
}
