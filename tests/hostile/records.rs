//! Records that report will not take corrupt: every run file is verified (against the run's
//! checksums.json and the parsers' strictness) before anything is written, so a damaged run
//! is refused naming the file, and results/ and the report are left exactly as they were. A
//! `--results` that is missing or of the wrong kind is bad input, and a section that showed
//! rows is not emptied unless asked. Each case fails on ac17b3b's behaviour (a damaged file
//! copied over the good record, exit 0, an emptied section, or "stale").

use std::path::{Path, PathBuf};

use monodepth_repro::train::TrainProfile;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::run::Checkpoints;

use crate::hostile::{assert_exit, files_with_bytes, run_in, text};

/// A finished smoke R0 run in `<dir>/runs` recorded into `<dir>/results` by a first report
/// into `<dir>/R.md`.
fn recorded() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    let options = crate::train::options(&runs, Checkpoints::Off);
    let config = monodepth_repro::train::TrainConfig::resolve(
        &crate::train::row("R0"),
        TrainProfile::Smoke,
        DEFAULT_RUN_SEED,
    )
    .unwrap();
    crate::train::finished(&config, &options);
    assert_exit(&report(dir.path(), &[]), 0);
    assert!(dir.path().join("results/smoke/R0/metrics.json").is_file());
    dir
}

fn report(dir: &Path, extra: &[&str]) -> std::process::Output {
    let args = [
        &["report", "--profile", "smoke", "--runs", "runs", "--results", "results"][..],
        &["--out", "R.md", "--figures", "figures"],
        extra,
    ]
    .concat();
    run_in(dir, &args)
}

/// Every file of report's outputs under `dir` (results/, figures/, R.md) with its bytes.
fn outputs(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = files_with_bytes(&dir.join("results"));
    files.extend(files_with_bytes(&dir.join("figures")));
    files.push((dir.join("R.md"), std::fs::read(dir.join("R.md")).unwrap()));
    files
}

/// Damages the run's `file` with `edit` and checks that report refuses naming it and
/// leaves every output as it was.
#[track_caller]
fn refused(file: &str, named: &str, edit: impl FnOnce(&[u8]) -> Vec<u8>) {
    let dir = recorded();
    let before = outputs(dir.path());
    let path = dir.path().join("runs/smoke/R0").join(file);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, edit(&bytes)).unwrap();
    let output = report(dir.path(), &[]);
    assert_exit(&output, 2);
    assert!(text(&output).contains(file), "{file}: {}", text(&output));
    assert!(text(&output).contains(named), "{file}: no {named:?} in {}", text(&output));
    assert!(outputs(dir.path()) == before, "{file}: a refused report changed an output");
}

fn json_edit(bytes: &[u8], edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let mut value: serde_json::Value = serde_json::from_slice(bytes).unwrap();
    edit(&mut value);
    serde_json::to_vec_pretty(&value).unwrap()
}

#[test]
fn a_truncated_metrics_file_is_refused_and_the_record_kept() {
    refused("metrics.json", "metrics.json", |b| b[..b.len() / 2].to_vec());
}

#[test]
fn a_metrics_file_changed_after_the_run_is_refused_by_its_checksum() {
    refused("metrics.json", "sha256", |b| {
        json_edit(b, |v| v["metrics"]["abs_rel"] = serde_json::json!(0.001))
    });
}

#[test]
fn a_truncated_loss_curve_is_refused_and_the_record_kept() {
    refused("loss.csv", "cut short", |b| b[..b.len() - 7].to_vec());
}

#[test]
fn a_loss_curve_missing_its_last_steps_is_refused() {
    refused("loss.csv", "lines of steps", |b| {
        let text = String::from_utf8(b.to_vec()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        (lines[..lines.len() - 1].join("\n") + "\n").into_bytes()
    });
}

#[test]
fn a_loss_curve_with_a_nan_is_refused() {
    refused("loss.csv", "finite", |b| {
        let text = String::from_utf8(b.to_vec()).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let fields: Vec<&str> = lines[2].split(',').collect();
        lines[2] = format!("{},{},NaN,{}", fields[0], fields[1], fields[3..].join(","));
        (lines.join("\n") + "\n").into_bytes()
    });
}

#[test]
fn a_loss_curve_with_an_extra_column_is_refused() {
    refused("loss.csv", "fields", |b| {
        let text = String::from_utf8(b.to_vec()).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        lines[1].push_str(",1.0");
        (lines.join("\n") + "\n").into_bytes()
    });
}

#[test]
fn an_empty_loss_curve_is_refused() {
    refused("loss.csv", "header", |_| Vec::new());
}

#[test]
fn a_truncated_configuration_is_called_corrupt_not_stale() {
    refused("config.json", "corrupt", |b| b[..b.len() / 2].to_vec());
}

#[test]
fn a_configuration_naming_another_row_is_called_corrupt() {
    refused("config.json", "corrupt", |b| json_edit(b, |v| v["row"] = serde_json::json!("M3")));
}

#[test]
fn an_unknown_nested_field_is_refused() {
    refused("diagnostics.json", "unknown field", |b| {
        json_edit(b, |v| v["saturation"]["surprise"] = serde_json::json!(1))
    });
}

#[test]
fn a_repeated_key_is_refused() {
    refused("diagnostics.json", "appears twice", |b| {
        let text = String::from_utf8(b.to_vec()).unwrap();
        text.replacen("{\n", "{\n  \"row\": \"R0\",\n", 1).into_bytes()
    });
}

#[test]
fn diagnostics_of_another_row_are_refused() {
    refused("diagnostics.json", "row", |b| json_edit(b, |v| v["row"] = serde_json::json!("S1")));
}

#[test]
fn a_missing_or_wrong_kind_results_folder_is_bad_input_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("R.md"), "# notes\n").unwrap();
    std::fs::write(dir.path().join("a-file"), "not a folder").unwrap();
    for results in ["resluts", "a-file"] {
        let args = ["report", "--profile", "smoke", "--results", results, "--out", "R.md"];
        let output = run_in(dir.path(), &args);
        assert_exit(&output, 2);
        assert!(text(&output).contains(results), "{results}: {}", text(&output));
        assert_eq!(std::fs::read_to_string(dir.path().join("R.md")).unwrap(), "# notes\n");
    }
}

#[test]
fn a_section_that_shows_rows_is_not_emptied_unless_forced() {
    let dir = recorded();
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    std::fs::create_dir(dir.path().join("no-runs")).unwrap();
    let before = std::fs::read(dir.path().join("R.md")).unwrap();
    let args = ["report", "--profile", "smoke", "--results", "empty", "--out", "R.md"];
    let args = [&args[..], &["--runs", "no-runs", "--figures", "figures"]].concat();
    let output = run_in(dir.path(), &args);
    assert_exit(&output, 2);
    assert!(text(&output).contains("--force"), "{}", text(&output));
    assert_eq!(std::fs::read(dir.path().join("R.md")).unwrap(), before);
    let forced = [&args[..], &["--force"]].concat();
    assert_exit(&run_in(dir.path(), &forced), 0);
    assert!(std::fs::read_to_string(dir.path().join("R.md")).unwrap().contains("0 of 43 rows"));
}

#[test]
fn every_committed_record_verifies() {
    let results = crate::common::repo_root().join("results");
    let mut stack = vec![results];
    let mut verified = 0;
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if !path.is_dir() {
                continue;
            }
            let run = monodepth_repro::record::RunDir::new(&path);
            if run.config().is_file() {
                // Records of an older configuration are shown as such, not verified.
                let current = match run.kind() {
                    monodepth_repro::record::RunKind::Row => {
                        run.holds(monodepth_repro::record::Expected::Resolved).unwrap()
                    }
                    monodepth_repro::record::RunKind::WarmUp => true,
                };
                if current {
                    run.verify().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                    verified += 1;
                }
            } else {
                stack.push(path);
            }
        }
    }
    assert!(verified > 100, "only {verified} records verified");
}
