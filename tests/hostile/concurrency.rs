//! Concurrent writers to one target are refused at once, by real processes, while the first
//! holds the target (the test holds its lock as the first writer does: no sleeps decide).

use monodepth_repro::data::io::lock_or_refuse;

use super::{assert_exit, run_in, text};

#[test]
fn a_second_data_generate_into_the_same_out_is_refused_and_touches_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("smoke");
    // The first writer: it holds the lock for the whole generation.
    let _first = lock_or_refuse(&out, "generating a dataset in").unwrap();
    let second = run_in(dir.path(), &["data", "generate", "--profile", "smoke", "--out", "smoke"]);
    assert_exit(&second, 2);
    assert!(text(&second).contains("another process is generating"), "{}", text(&second));
    let entries: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(entries, vec![".smoke.lock".to_string()], "no dataset, no partial folder");
}

#[test]
fn two_generations_into_the_same_out_one_after_the_other_leave_one_complete_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["data", "generate", "--profile", "smoke", "--out", "smoke"];
    assert_exit(&run_in(dir.path(), &args), 0);
    let second = run_in(dir.path(), &args);
    assert_exit(&second, 2);
    assert!(text(&second).contains("non-empty directory"), "{}", text(&second));
    assert_exit(&run_in(dir.path(), &["data", "verify", "smoke"]), 0);
}

#[test]
fn a_second_trainer_of_the_same_run_is_refused_before_it_writes() {
    let runs = tempfile::tempdir().unwrap();
    let run = runs.path().join("smoke").join("R0");
    let _first = lock_or_refuse(&run, "training a run in").unwrap();
    let data = crate::train::smoke_root();
    let second = run_in(
        runs.path(),
        &["reproduce", "R0", "--profile", "smoke", "--runs", ".", "--data", data.to_str().unwrap()],
    );
    assert_exit(&second, 2);
    assert!(text(&second).contains("another process is training"), "{}", text(&second));
    assert!(!run.exists(), "nothing written into the first trainer's run");
}

#[test]
fn a_second_report_into_the_same_results_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    std::fs::create_dir(&results).unwrap();
    let _first = lock_or_refuse(&results, "recording runs into").unwrap();
    let second = run_in(dir.path(), &["report", "--profile", "smoke", "--out", "R.md"]);
    assert_exit(&second, 2);
    assert!(text(&second).contains("another process is recording"), "{}", text(&second));
    assert!(!dir.path().join("R.md").exists());
}
