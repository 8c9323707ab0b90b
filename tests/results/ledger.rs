//! The time the recorded runs spent, summed per folder of records from their `timing.json`.

use std::path::Path;

use monodepth_repro::results::ledger::{FolderTime, collect, render};
use monodepth_repro::train::config::{DEFAULT_RUN_SEED, PoseInit};
use monodepth_repro::train::warmup_config::warmup_config;
use monodepth_repro::train::{TrainConfig, TrainProfile};

/// What row `id` resolves to now on the smoke profile.
fn resolve(id: &str) -> TrainConfig {
    TrainConfig::resolve(&crate::train::row(id), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap()
}

/// A run folder named after its row, with this code's `config.json` of that row.
fn run(folder: &Path, name: &str, finished: bool, timing: Option<&str>) {
    let row = name.split('-').next().unwrap();
    run_of(folder, name, &resolve(row), finished, timing);
}

fn run_of(folder: &Path, name: &str, config: &TrainConfig, finished: bool, timing: Option<&str>) {
    let dir = folder.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("config.json"), serde_json::to_vec_pretty(config).unwrap()).unwrap();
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
fn the_ledger_sums_whole_times_names_last_invocations_and_counts_older_records_apart() {
    let results = tempfile::tempdir().unwrap();
    let group = results.path().join("mini-500steps");
    run(&group, "M3", true, Some(KEPT));
    run(&group, "S2", true, Some(BEFORE));
    run(&group, "S3", false, Some(KEPT)); // unfinished: not counted
    run(&group, "R2", true, None); // finished without timing.json: counted, adds no time
    // S0 with a pose warm-up this code does not resolve for the smoke profile: a record of an
    // older configuration, counted apart, its time left out.
    let mut older = resolve("S0");
    older.pose_init = PoseInit::WarmUp { row: "S1".to_string(), steps: 2 };
    run_of(&group, "S0", &older, true, Some(KEPT));
    // A warm-up that rows of the mini profile start from: current, though its config.json is
    // not what its row (S1) resolves to as a row. One of other steps is of no row: older.
    let warmups = results.path().join("mini").join("warmup");
    let mini_s2 =
        TrainConfig::resolve(&crate::train::row("S2"), TrainProfile::Mini, DEFAULT_RUN_SEED);
    let warmup = warmup_config(&mini_s2.unwrap()).unwrap().expect("mini rows start from a warm-up");
    run_of(&warmups, "S1-100steps-seed2021", &warmup, true, Some(KEPT));
    run_of(&warmups, "S1-7steps-seed2021", &warmup.clone().with_steps(7), true, Some(KEPT));
    let folders = ["mini-500steps", "mini-500steps-supervised", "mini/warmup"].map(str::to_string);

    let times = collect(results.path(), &folders).unwrap();
    assert_eq!(
        times[0],
        FolderTime {
            folder: "mini-500steps".into(),
            finished: 3,
            older: 1,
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
    assert!(
        table.contains("| `mini-500steps` | 3 | 1 | 0.75 | 0.50 | 2 | 2: 0.25 | 1 |"),
        "{table}"
    );
    assert!(table.contains("| `mini/warmup` | 1 | 1 | 0.75 | 0.50 | 2 | - | 1 |"), "{table}");
    assert!(table.contains("| all | 4 | 2 | 1.50 | 1.00 | 4 | 2: 0.25 | 2 |"), "{table}");
    assert_eq!(render(&[]), "");
}

#[test]
fn a_timing_file_that_does_not_parse_is_named() {
    let results = tempfile::tempdir().unwrap();
    run(&results.path().join("g"), "M3", true, Some("{\"steps_run\": \"many\"}"));
    let error = collect(results.path(), &["g".to_string()]).unwrap_err().to_string();
    assert!(error.contains("timing.json") && error.contains("expected a run's timing"), "{error}");
}
