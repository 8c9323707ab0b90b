//! Through the binary: filters that select nothing, outputs that are not ours, sizes over
//! the limits, values the formats do not have, and one OS message per error.

use super::{assert_exit, run_in, text};

fn repo() -> std::path::PathBuf {
    crate::common::repo_root()
}

#[test]
fn verify_with_an_unknown_function_is_bad_input_and_lists_the_ids() {
    let goldens = crate::common::goldens_dir();
    let output = run_in(&repo(), &["verify", goldens.to_str().unwrap(), "--function", "ssim_typo"]);
    assert_exit(&output, 2);
    assert!(text(&output).contains("known ids:") && text(&output).contains("depth_errors"));
}

#[test]
fn verify_with_a_function_of_another_family_is_bad_input() {
    let goldens = crate::common::goldens_dir();
    let output = run_in(
        &repo(),
        &[
            "verify",
            goldens.to_str().unwrap(),
            "--family",
            "photometric",
            "--function",
            "depth_errors",
        ],
    );
    assert_exit(&output, 2);
    assert!(text(&output).contains("selects nothing"), "{}", text(&output));
}

#[test]
fn verify_still_passes_with_a_matching_family_and_function() {
    let goldens = crate::common::goldens_dir();
    let output = run_in(
        &repo(),
        &["verify", goldens.to_str().unwrap(), "--family", "metrics", "--function", "depth_errors"],
    );
    assert_exit(&output, 0);
}

#[test]
fn a_directory_or_a_link_loop_named_like_a_golden_file_is_an_error_not_a_missing_family() {
    for make in ["dir", "loop"] {
        let dir = tempfile::tempdir().unwrap();
        for entry in std::fs::read_dir(crate::common::goldens_dir()).unwrap() {
            let path = entry.unwrap().path();
            std::fs::copy(&path, dir.path().join(path.file_name().unwrap())).unwrap();
        }
        let target = dir.path().join("depth_repr.json");
        std::fs::remove_file(&target).unwrap();
        match make {
            "dir" => std::fs::create_dir(&target).unwrap(),
            _ => std::os::unix::fs::symlink(&target, &target).unwrap(),
        }
        let output = run_in(&repo(), &["verify", dir.path().to_str().unwrap()]);
        assert_ne!(output.status.code(), Some(0), "{make}: {}", text(&output));
        assert!(text(&output).contains("depth_repr.json"), "{make}: {}", text(&output));
        assert!(!text(&output).contains("missing"), "{make}: {}", text(&output));
    }
}

#[test]
fn report_refuses_an_out_file_it_did_not_write_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("r")).unwrap();
    let out = dir.path().join("photo.bin");
    let binary = [0u8, 159, 146, 150, 255, 1, 2];
    std::fs::write(&out, binary).unwrap();
    let args = ["report", "--profile", "smoke", "--out", "photo.bin", "--results", "r"];
    let refused = run_in(dir.path(), &args);
    assert_exit(&refused, 2);
    assert!(text(&refused).contains("--force"), "{}", text(&refused));
    assert_eq!(std::fs::read(&out).unwrap(), binary, "left untouched");
    std::fs::write(dir.path().join("notes.md"), "# my notes\n").unwrap();
    let args = ["report", "--profile", "smoke", "--out", "notes.md", "--results", "r"];
    assert_exit(&run_in(dir.path(), &args), 2);
    let forced = [&args[..], &["--force"]].concat();
    assert_exit(&run_in(dir.path(), &forced), 0);
    let text = std::fs::read_to_string(dir.path().join("notes.md")).unwrap();
    assert!(text.starts_with("# my notes\n") && text.contains("<!-- results:begin smoke"));
}

#[test]
fn report_with_a_missing_runs_directory_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let output =
        run_in(dir.path(), &["report", "--profile", "smoke", "--runs", "nowhere", "--out", "R.md"]);
    assert_exit(&output, 2);
    assert!(text(&output).contains("nowhere"), "{}", text(&output));
    assert!(!dir.path().join("R.md").exists());
}

#[test]
fn a_record_with_a_short_checksum_is_named_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let runs = tempfile::tempdir().unwrap();
    let options = crate::train::options(runs.path(), monodepth_repro::train::run::Checkpoints::Off);
    let config = monodepth_repro::train::TrainConfig::resolve(
        &crate::train::row("R0"),
        monodepth_repro::train::TrainProfile::Smoke,
        monodepth_repro::train::config::DEFAULT_RUN_SEED,
    )
    .unwrap();
    crate::train::finished(&config, &options);
    let record = dir.path().join("results/smoke/R0");
    std::fs::create_dir_all(&record).unwrap();
    for file in ["config.json", "metrics.json", "checksums.json"] {
        std::fs::copy(runs.path().join("smoke/R0").join(file), record.join(file)).unwrap();
    }
    let path = record.join("checksums.json");
    let mut value: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    value["weights"] = serde_json::json!("abc");
    std::fs::write(&path, value.to_string()).unwrap();
    let output = run_in(dir.path(), &["report", "--profile", "smoke", "--out", "R.md"]);
    assert_exit(&output, 2);
    assert!(text(&output).contains("checksums.json") && text(&output).contains("sha256"));
}

#[test]
fn resolutions_beyond_the_limits_are_refused_before_anything_is_allocated_or_created() {
    for resolution in ["2147483648x32", "32000x32000", "0x32", "100x32"] {
        let dir = tempfile::tempdir().unwrap();
        let output = run_in(
            dir.path(),
            &["data", "generate", "--profile", "smoke", "--out", "d", "--resolution", resolution],
        );
        assert_exit(&output, 2);
        assert!(text(&output).contains("--resolution"), "{resolution}: {}", text(&output));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "{resolution}: nothing left");
    }
}

#[test]
fn zero_steps_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let output = run_in(dir.path(), &["reproduce", "R0", "--profile", "smoke", "--steps", "0"]);
    assert_exit(&output, 2);
    assert!(!dir.path().join("runs").exists());
}

#[test]
fn a_preview_frame_past_the_drives_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let output = run_in(
        dir.path(),
        &["data", "preview", "--profile", "smoke", "--out", "p", "--frame", "999"],
    );
    assert_exit(&output, 2);
    assert!(text(&output).contains("--frame") && text(&output).contains("999"));
    assert!(!dir.path().join("p").exists());
}

#[test]
fn a_fifo_inside_a_dataset_is_named_instead_of_hanging_verify() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("smoke");
    crate::common::copy_dir(&crate::train::smoke_root(), &data);
    let fifo = data.join("stray");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let output = run_in(dir.path(), &["data", "verify", "smoke"]);
    assert_ne!(output.status.code(), Some(0), "{}", text(&output));
    assert!(text(&output).contains("stray") && text(&output).contains("FIFO"), "{}", text(&output));
}

#[test]
fn an_os_error_is_printed_once_and_a_missing_input_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let output = run_in(dir.path(), &["data", "verify", "no-such-dataset"]);
    assert_exit(&output, 2);
    assert_eq!(text(&output).matches("os error 2").count(), 1, "{}", text(&output));
    assert!(text(&output).contains("no-such-dataset"));
}
