//! Bad input gives a clear error naming the file, case and field, never a panic.

use std::path::{Path, PathBuf};

use monodepth_repro::backend;
use monodepth_repro::conformance::check;
use monodepth_repro::conformance::format::GoldenFile;
use monodepth_repro::conformance::verify::{self, Filter};
use serde_json::{Value, json};

use crate::common::goldens_dir;

/// The committed depth_repr goldens as a JSON value.
fn depth_repr() -> Value {
    serde_json::from_str(&std::fs::read_to_string(goldens_dir().join("depth_repr.json")).unwrap())
        .unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn read_error(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "depth_repr.json", text);
    let error = GoldenFile::read(&path).expect_err("the file must be rejected").to_string();
    assert!(error.contains("depth_repr.json"), "the message names the file: {error}");
    error
}

fn verify_error(value: &Value) -> String {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "depth_repr.json", &value.to_string());
    let error = verify::verify(dir.path(), &goldens_dir(), &Filter::default())
        .expect_err("must be rejected");
    error.to_string()
}

fn first_case_id(value: &Value) -> String {
    value["cases"][0]["id"].as_str().unwrap().to_string()
}

#[test]
fn malformed_json_names_file_and_position() {
    let error = read_error("{ \"schema\": ");
    assert!(error.contains("not valid JSON") && error.contains("line"), "{error}");
}

#[test]
fn a_wrong_schema_says_what_was_expected() {
    let mut value = depth_repr();
    value["schema"] = json!("something.else");
    let error = read_error(&value.to_string());
    assert!(
        error.contains("monodepth-repro.goldens.v1") && error.contains("something.else"),
        "{error}"
    );
}

#[test]
fn a_missing_field_names_case_and_field() {
    let mut value = depth_repr();
    let id = first_case_id(&value);
    value["cases"][0].as_object_mut().unwrap().remove("outputs");
    let error = read_error(&value.to_string());
    assert!(error.contains(&id) && error.contains("outputs"), "{error}");

    let mut value = depth_repr();
    value["cases"][0]["inputs"]["sigmoid"].as_object_mut().unwrap().remove("shape");
    let error = read_error(&value.to_string());
    assert!(
        error.contains(&id) && error.contains("inputs.sigmoid") && error.contains("shape"),
        "{error}"
    );
}

#[test]
fn data_that_does_not_fill_the_shape_is_rejected() {
    let mut value = depth_repr();
    value["cases"][0]["outputs"]["disp"]["data"].as_array_mut().unwrap().pop();
    let error = read_error(&value.to_string());
    assert!(
        error.contains("outputs.disp") && error.contains("needs 70 numbers, found 69"),
        "{error}"
    );
}

#[test]
fn non_finite_outputs_are_named_by_case_field_and_index() {
    for token in ["NaN", "Infinity", "-Infinity"] {
        let mut value = depth_repr();
        let id = first_case_id(&value);
        value["cases"][0]["outputs"]["depth"]["data"][3] = json!("PLACEHOLDER");
        let text = value.to_string().replace("\"PLACEHOLDER\"", token);
        let error = read_error(&text);
        assert!(
            error.contains(&id) && error.contains("outputs.depth.data[3]") && error.contains(token),
            "{error}"
        );
    }
}

#[test]
fn an_unknown_function_id_lists_the_known_ones() {
    let mut value = depth_repr();
    value["cases"][0]["function"] = json!("warp_drive");
    let error = verify_error(&value);
    assert!(error.contains("warp_drive") && error.contains("scaled_disparity_to_depth"), "{error}");

    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "depth_repr.json", &value.to_string());
    let file = GoldenFile::read(&path).unwrap();
    let error =
        check::check_file(&file, &path, &backend::default_device()).unwrap_err().to_string();
    assert!(error.contains("warp_drive") && error.contains(&first_case_id(&value)), "{error}");
}

#[test]
fn inputs_of_the_wrong_shape_or_unknown_params_are_errors_not_panics() {
    let device = backend::default_device();
    let dir = tempfile::tempdir().unwrap();
    let check = |value: &Value| {
        let path = write(dir.path(), "depth_repr.json", &value.to_string());
        let file = GoldenFile::read(&path).unwrap();
        check::check_file(&file, &path, &device).unwrap_err().to_string()
    };
    let mut value = depth_repr();
    value["cases"][0]["inputs"]["sigmoid"] = json!({"shape": [1, 2, 1, 1], "data": [0.5, 0.5]});
    let error = check(&value);
    assert!(error.contains("inputs.sigmoid.shape") && error.contains("[1, 2, 1, 1]"), "{error}");

    let mut value = depth_repr();
    value["cases"][0]["params"]["max_dpeth"] = json!(3);
    let error = check(&value);
    assert!(error.contains("max_dpeth") && error.contains("min_depth"), "{error}");

    let mut value = depth_repr();
    value["cases"][0]["params"]["min_depth"] = json!("small");
    let error = check(&value);
    assert!(error.contains("params.min_depth") && error.contains("number"), "{error}");
}

#[test]
fn an_output_of_the_wrong_shape_fails_its_case() {
    let mut value = depth_repr();
    let id = first_case_id(&value);
    value["cases"][0]["outputs"]["disp"] =
        json!({"shape": [70], "data": value["cases"][0]["outputs"]["disp"]["data"].clone()});
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "depth_repr.json", &value.to_string());
    let filter = Filter { family: Some("depth_repr".into()), function: None };
    let report = verify::verify(dir.path(), &goldens_dir(), &filter).unwrap();
    let case = report.cases.iter().find(|c| c.id == id).unwrap();
    assert!(
        !report.all_passed()
            && case.problems[0].contains("expected shape [2, 1, 5, 7], found [70]"),
        "{:?}",
        case.problems
    );
}

#[test]
fn empty_and_missing_directories_are_errors() {
    let empty = tempfile::tempdir().unwrap();
    let error =
        verify::verify(empty.path(), &goldens_dir(), &Filter::default()).unwrap_err().to_string();
    assert!(error.contains("no *.json file"), "{error}");
    let missing = empty.path().join("does-not-exist");
    let error =
        verify::verify(&missing, &goldens_dir(), &Filter::default()).unwrap_err().to_string();
    assert!(error.contains("does-not-exist"), "{error}");
    let error = check::check_dir(&missing, &["depth_repr"], &backend::default_device())
        .unwrap_err()
        .to_string();
    assert!(error.contains("does-not-exist"), "{error}");
}

#[test]
fn a_file_named_for_another_family_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "metrics.json", &depth_repr().to_string());
    let error =
        verify::verify(dir.path(), &goldens_dir(), &Filter::default()).unwrap_err().to_string();
    assert!(error.contains("metrics.json") && error.contains("depth_repr"), "{error}");
}
