//! The `goldens` and `verify` commands end to end, through the binary.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

use crate::common::goldens_dir;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_monodepth-repro"))
        .args(args)
        .current_dir(crate::common::repo_root())
        .output()
        .expect("the binary runs")
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

fn copy_goldens(to: &Path) {
    for entry in std::fs::read_dir(goldens_dir()).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, to.join(path.file_name().unwrap())).unwrap();
    }
}

#[test]
fn verify_passes_on_our_own_goldens() {
    let output = run(&["verify", goldens_dir().to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output));
    assert!(text(&output).contains("0 failed, 0 missing, 0 unknown"), "{}", text(&output));
}

#[test]
fn editing_one_number_makes_verify_fail_and_name_the_case() {
    let dir = tempfile::tempdir().unwrap();
    copy_goldens(dir.path());
    let path = dir.path().join("metrics.json");
    let mut value: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let case = value["cases"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|c| c["function"] == "depth_errors")
        .unwrap();
    let id = case["id"].as_str().unwrap().to_string();
    let first = case["outputs"]["errors"]["data"][0].as_f64().unwrap();
    case["outputs"]["errors"]["data"][0] = serde_json::json!(first + 0.01);
    std::fs::write(&path, value.to_string()).unwrap();

    let output = run(&["verify", dir.path().to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains(&id) && text(&output).contains("FAIL"), "{}", text(&output));
}

#[test]
fn missing_cases_make_verify_fail_unless_filtered_out() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(goldens_dir().join("metrics.json"), dir.path().join("metrics.json")).unwrap();
    let output = run(&["verify", dir.path().to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(
        text(&output).contains("missing:") && text(&output).contains("depth_repr/"),
        "{}",
        text(&output)
    );
    let output = run(&["verify", dir.path().to_str().unwrap(), "--family", "metrics"]);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output));
}

#[test]
fn bad_paths_exit_with_2_and_a_message() {
    let output = run(&["verify", "no/such/dir"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(text(&output).contains("no/such/dir"), "{}", text(&output));
    let output = run(&["goldens", "check", "--family", "nonsense"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(text(&output).contains("unknown family `nonsense`"), "{}", text(&output));
}

#[test]
fn goldens_write_twice_gives_identical_files_and_check_passes() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for dir in [&a, &b] {
        let output = run(&["goldens", "write", "--dir", dir.path().to_str().unwrap()]);
        assert_eq!(output.status.code(), Some(0), "{}", text(&output));
    }
    for family in ["depth_repr", "metrics"] {
        let read = |dir: &tempfile::TempDir| {
            std::fs::read(dir.path().join(format!("{family}.json"))).unwrap()
        };
        assert_eq!(read(&a), read(&b), "{family}");
    }
    let output = run(&["goldens", "check", "--dir", a.path().to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output));
}
