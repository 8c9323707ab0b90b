//! The paper's experiment rows, embedded in the binary from `fixtures/experiments/`.

use std::path::Path;

use crate::error::{Error, Result};
use crate::experiment::{Table, TableRow, parse_table};

const TABLE2: &str = include_str!("../../fixtures/experiments/table2.json");
const TABLE3: &str = include_str!("../../fixtures/experiments/table3.json");

/// Tables 2 and 3 as committed.
///
/// # Panics
/// Never for the committed files (a test parses them).
pub fn paper_tables() -> (Table, Table) {
    let table2 = parse_table(TABLE2, Path::new("fixtures/experiments/table2.json"), None)
        .expect("the committed Table 2 parses");
    let table3 = parse_table(TABLE3, Path::new("fixtures/experiments/table3.json"), Some(&table2))
        .expect("the committed Table 3 parses");
    (table2, table3)
}

/// Every row of Tables 2 and 3, in paper order.
pub fn all_rows() -> Vec<TableRow> {
    let (t2, t3) = paper_tables();
    t2.rows.into_iter().chain(t3.rows).collect()
}

/// The rows of table 2 or 3.
///
/// # Errors
/// Any other table number.
pub fn table_rows(table: u32) -> Result<Vec<TableRow>> {
    let (t2, t3) = paper_tables();
    match table {
        2 => Ok(t2.rows),
        3 => Ok(t3.rows),
        other => Err(Error::invalid(
            "--table",
            format!("expected 2 (learning approaches) or 3 (architectures), found {other}"),
        )),
    }
}

/// Looks rows up by id (case-insensitive).
///
/// # Errors
/// An unknown id; the message lists every valid id.
pub fn find_rows(ids: &[String]) -> Result<Vec<TableRow>> {
    let rows = all_rows();
    ids.iter()
        .map(|id| {
            rows.iter().find(|r| r.id.eq_ignore_ascii_case(id)).cloned().ok_or_else(|| {
                let valid: Vec<&str> = rows.iter().map(|r| r.id.as_str()).collect();
                Error::invalid(
                    "row id",
                    format!("expected one of {}, found {id:?}", valid.join(", ")),
                )
            })
        })
        .collect()
}
