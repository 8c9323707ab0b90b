//! The time the recorded runs spent, summed per folder of records from their `timing.json`.

use std::path::Path;

use monodepth_repro::results::ledger::{FolderTime, collect, render};

fn run(folder: &Path, name: &str, finished: bool, timing: Option<&str>) {
    let dir = folder.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    if finished {
        std::fs::write(dir.join("checksums.json"), "{}").unwrap();
    }
    if let Some(timing) = timing {
        std::fs::write(dir.join("timing.json"), timing).unwrap();
    }
}

const KEPT: &str = r#"{"steps_run": 200, "train_seconds": 1000.0, "seconds_per_step": 5.0,
  "eval_seconds": 20.0, "spent": {"wall_seconds": 2700.0, "cpu_seconds": 1800.0, "invocations": 2}}"#;
const BEFORE: &str =
    r#"{"steps_run": 500, "train_seconds": 860.0, "seconds_per_step": 1.72, "eval_seconds": 40.0}"#;

#[test]
fn the_ledger_sums_whole_times_and_names_the_runs_with_their_last_invocation_only() {
    let results = tempfile::tempdir().unwrap();
    let group = results.path().join("mini-500steps");
    run(&group, "M3", true, Some(KEPT));
    run(&group, "S2", true, Some(BEFORE));
    run(&group, "S3", false, Some(KEPT)); // unfinished: not counted
    run(&group, "R2", true, None); // finished without timing.json: counted, adds no time
    let warmups = results.path().join("mini").join("warmup");
    run(&warmups, "S1-100steps-seed2021", true, Some(KEPT));
    let folders = ["mini-500steps", "mini-500steps-supervised", "mini/warmup"].map(str::to_string);

    let times = collect(results.path(), &folders).unwrap();
    assert_eq!(
        times[0],
        FolderTime {
            folder: "mini-500steps".into(),
            finished: 3,
            kept: 1,
            wall_seconds: 2700.0,
            cpu_seconds: Some(1800.0),
            invocations: 2,
            last_invocation_seconds: 900.0,
        }
    );
    assert_eq!(times.len(), 2, "a folder without finished runs has no line: {times:?}");
    assert_eq!(times[1].folder, "mini/warmup");

    let table = render(&times);
    assert!(table.contains("| `mini-500steps` | 3 | 1 | 0.75 | 0.50 | 2 | 2: 0.25 |"), "{table}");
    assert!(table.contains("| `mini/warmup` | 1 | 1 | 0.75 | 0.50 | 2 | - |"), "{table}");
    assert!(table.contains("| all | 4 | 2 | 1.50 | 1.00 | 4 | 2: 0.25 |"), "{table}");
    assert_eq!(render(&[]), "");
}

#[test]
fn a_timing_file_that_does_not_parse_is_named() {
    let results = tempfile::tempdir().unwrap();
    run(&results.path().join("g"), "M3", true, Some("{\"steps_run\": \"many\"}"));
    let error = collect(results.path(), &["g".to_string()]).unwrap_err().to_string();
    assert!(error.contains("timing.json") && error.contains("expected a run's timing"), "{error}");
}
