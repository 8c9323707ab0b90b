//! Table 1 (placeholder while the counts are checked).
/// Table 1 text.
pub fn table1_report() -> String {
    String::new()
}
