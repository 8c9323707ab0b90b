//! The experiment rows: both paper tables load, with every row and the paper's numbers, and
//! bad rows are rejected with the row and field named.

use std::path::Path;

use monodepth_repro::experiment::{Table, TableRow, load_table, parse_table};

fn tables() -> (Table, Table) {
    let dir = crate::common::repo_root().join("fixtures/experiments");
    let table2 = load_table(&dir.join("table2.json"), None).unwrap();
    let table3 = load_table(&dir.join("table3.json"), Some(&table2)).unwrap();
    (table2, table3)
}

#[test]
fn the_tables_hold_all_43_rows_in_paper_order() {
    let (table2, table3) = tables();
    let ids: Vec<&str> = table2.rows.iter().map(|r| r.id.as_str()).collect();
    let expected: Vec<String> = ["R", "S", "L"]
        .iter()
        .flat_map(|p| (0..6).map(move |i| format!("{p}{i}")))
        .chain(["M", "D", "C"].iter().flat_map(|p| (0..5).map(move |i| format!("{p}{i}"))))
        .collect();
    assert_eq!(ids, expected);
    assert_eq!(table3.rows.len(), 10);
    let m3 = table2.rows.iter().find(|r| r.id == "M3").unwrap();
    for row in &table3.rows {
        assert_eq!(row.base.as_deref(), Some("M3"));
        assert_eq!(row.settings.motion_map, m3.settings.motion_map);
        assert_eq!(row.settings.auto_mask, m3.settings.auto_mask);
    }
    // Table 3's ResNet-18 row is M3 itself: the paper prints the same numbers.
    assert_eq!(table3.rows[0].paper, m3.paper);
    // Rows that repeat an earlier row's settings are that row's run; the paper prints the same
    // numbers for each such pair.
    let shared: Vec<(&str, &str)> = table2
        .rows
        .iter()
        .chain(&table3.rows)
        .filter(|row| row.run_id() != row.id)
        .map(|row| (row.id.as_str(), row.run_id()))
        .collect();
    assert_eq!(shared, [("M0", "L1"), ("M1", "L2"), ("ResNet-18", "M3")]);
    let all: Vec<&TableRow> = table2.rows.iter().chain(&table3.rows).collect();
    let find = |id: &str| *all.iter().find(|row| row.id == id).unwrap();
    for (row, run) in shared {
        let (row, run) = (find(row), find(run));
        assert_eq!(row.settings, run.settings);
        assert_eq!(row.paper, run.paper, "{}", row.id);
        assert_eq!(run.same_run_as, None);
    }
}

#[test]
fn snapshot_of_every_row() {
    let (table2, table3) = tables();
    crate::snapshot!("experiment_rows", serde_json::to_string_pretty(&[table2, table3]).unwrap());
}

fn parse_error(text: &str) -> String {
    let (table2, _) = tables();
    parse_table(text, Path::new("rows.json"), Some(&table2)).unwrap_err().to_string()
}

const ROW: &str = r#"{"id": "X1", "representation": "softplus", "brightness_transform": false, "dw_ssim": false,
  "occlusion": "min_reprojection", "auto_mask": true, "uncertainty": false, "motion_map": false,
  "depth_encoder": "resnet18", "paper": {"abs_rel": 0.1, "sq_rel": 0.8, "rmse": 4.7, "rmse_log": 0.19, "a1": 0.87, "a2": 0.96, "a3": 0.98}"#;

#[test]
fn unknown_fields_and_values_name_the_row_and_field() {
    let error =
        parse_error(&format!(r#"{{"table": 2, "title": "t", "rows": [{ROW}, "motion": true}}]}}"#));
    assert!(error.contains("row X1") && error.contains("motion"), "{error}");
    let error = parse_error(&format!(
        r#"{{"table": 2, "title": "t", "rows": [{}}}]}}"#,
        ROW.replace("softplus", "cubic")
    ));
    assert!(
        error.contains("row X1") && error.contains("representation") && error.contains("cubic"),
        "{error}"
    );
}

#[test]
fn impossible_combinations_and_duplicates_are_rejected() {
    let with_brightness =
        ROW.replace(r#""brightness_transform": false"#, r#""brightness_transform": true"#);
    let error =
        parse_error(&format!(r#"{{"table": 2, "title": "t", "rows": [{with_brightness}}}]}}"#));
    assert!(
        error.contains("row X1")
            && error.contains("auto_mask")
            && error.contains("brightness_transform"),
        "{error}"
    );
    let error =
        parse_error(&format!(r#"{{"table": 2, "title": "t", "rows": [{ROW}}}, {ROW}}}]}}"#));
    assert!(error.contains("twice"), "{error}");
    let error = parse_error(
        r#"{"table": 3, "title": "t", "rows": [{"id": "Y", "base": "Q9", "depth_encoder": "resnet50", "paper_epochs": "<20", "paper_fps": 1.0, "paper": {"abs_rel": 0.1, "sq_rel": 0.8, "rmse": 4.7, "rmse_log": 0.19, "a1": 0.87, "a2": 0.96, "a3": 0.98}}]}"#,
    );
    assert!(error.contains("row Y") && error.contains("Q9"), "{error}");
}
