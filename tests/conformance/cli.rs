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

/// `data` as numpy's `.tolist()` writes it: lists nested as the shape is.
fn nest(data: &[Value], shape: &[usize]) -> Value {
    match shape {
        [] | [_] => Value::Array(data.to_vec()),
        [first, rest @ ..] => {
            let step = data.len() / first.max(&1);
            Value::Array((0..*first).map(|i| nest(&data[i * step..(i + 1) * step], rest)).collect())
        }
    }
}

/// Every output of every case of `family` in `dir` with its data nested as its shape.
fn nest_outputs(dir: &Path, family: &str) {
    let path = dir.join(format!("{family}.json"));
    let mut value: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for case in value["cases"].as_array_mut().unwrap() {
        for (_, tensor) in case["outputs"].as_object_mut().unwrap() {
            let shape: Vec<usize> = tensor["shape"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| d.as_u64().unwrap() as usize)
                .collect();
            let data = tensor["data"].as_array().unwrap().clone();
            tensor["data"] = nest(&data, &shape);
        }
    }
    std::fs::write(&path, value.to_string()).unwrap();
}

#[test]
fn nested_data_lists_as_numpy_writes_them_are_accepted() {
    let dir = tempfile::tempdir().unwrap();
    copy_goldens(dir.path());
    nest_outputs(dir.path(), "geometry");
    let output = run(&["verify", dir.path().to_str().unwrap(), "--family", "geometry"]);
    assert_eq!(output.status.code(), Some(0), "{}", text(&output));
}

#[test]
fn a_nested_data_list_that_does_not_follow_its_shape_is_named() {
    let dir = tempfile::tempdir().unwrap();
    copy_goldens(dir.path());
    let path = dir.path().join("geometry.json");
    let mut value: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let case = &mut value["cases"][0];
    let id = case["id"].as_str().unwrap().to_string();
    let (name, tensor) = case["outputs"].as_object_mut().unwrap().iter_mut().next().unwrap();
    let name = name.clone();
    let count = tensor["data"].as_array().unwrap().len();
    // Two rows of unequal length: no shape is followed.
    tensor["data"] = serde_json::json!([[1.0], vec![0.0; count]]);
    std::fs::write(&path, value.to_string()).unwrap();
    let output = run(&["verify", dir.path().to_str().unwrap(), "--family", "geometry"]);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    let message = text(&output);
    assert!(
        message.contains(&id)
            && message.contains(&format!("outputs.{name}.data"))
            && message.contains("must follow the shape"),
        "{message}"
    );
}

#[test]
fn verify_outside_the_repository_says_to_pass_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    copy_goldens(dir.path());
    let output = Command::new(env!("CARGO_BIN_EXE_monodepth-repro"))
        .args(["verify", dir.path().to_str().unwrap()])
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    assert!(text(&output).contains("--reference"), "{}", text(&output));
}

#[test]
fn a_passing_table_shows_the_share_of_the_tolerance_and_a_failure_the_worst_elements_index() {
    let passing = run(&["verify", goldens_dir().to_str().unwrap()]);
    let table = text(&passing);
    assert!(table.contains("worst/tol"), "{table}");
    for line in table.lines().filter(|l| l.ends_with(" pass")) {
        let numbers: Vec<f64> = line.split_whitespace().filter_map(|w| w.parse().ok()).collect();
        let worst = numbers[numbers.len() - 1];
        assert!(worst <= 1.0, "a passing row uses more than its tolerance: {line}");
    }
    let dir = tempfile::tempdir().unwrap();
    copy_goldens(dir.path());
    let path = dir.path().join("geometry.json");
    let mut value: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let case = value["cases"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|c| {
            c["outputs"]
                .as_object()
                .unwrap()
                .values()
                .any(|t| t["shape"].as_array().unwrap().len() >= 2)
        })
        .unwrap();
    let (name, tensor) = case["outputs"]
        .as_object_mut()
        .unwrap()
        .iter_mut()
        .find(|(_, t)| t["shape"].as_array().unwrap().len() >= 2)
        .unwrap();
    let name = name.clone();
    let last = tensor["data"].as_array().unwrap().len() - 1;
    let shape: Vec<usize> =
        tensor["shape"].as_array().unwrap().iter().map(|d| d.as_u64().unwrap() as usize).collect();
    let value_at = tensor["data"][last].as_f64().unwrap();
    tensor["data"][last] = serde_json::json!(value_at + 1000.0);
    std::fs::write(&path, value.to_string()).unwrap();
    let failing = run(&["verify", dir.path().to_str().unwrap(), "--family", "geometry"]);
    let index: Vec<String> = shape.iter().map(|d| (d - 1).to_string()).collect();
    let expected = format!("output `{name}`: 1 of");
    let at = format!("the worst at index [{}]", index.join(", "));
    assert!(
        text(&failing).contains(&expected) && text(&failing).contains(&at),
        "{}",
        text(&failing)
    );
}
