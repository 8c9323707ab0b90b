//! `goldens check`'s summary: one column per backend, one row per function.

use super::compare::CaseReport;
use super::table::rows;

/// What one backend's check gave: its reports, or why it did not run on this machine.
pub type BackendOutcome<'a> = (&'a str, Result<&'a [CaseReport], &'a str>);

/// Whether every backend ran and every case passed on it.
pub fn all_passed(outcomes: &[BackendOutcome]) -> bool {
    outcomes.iter().all(|(_, o)| o.is_ok_and(|reports| reports.iter().all(CaseReport::passed)))
}

/// The table: per function, `passed/cases` on each backend (`FAIL` marks a failure, `not run`
/// a backend without a device here), then one line per backend that did not run, with why.
pub fn render(outcomes: &[BackendOutcome]) -> String {
    let all: Vec<CaseReport> =
        outcomes.iter().filter_map(|(_, o)| o.ok()).flatten().cloned().collect();
    let functions: Vec<String> = rows(&all, &[]).into_iter().map(|r| r.function).collect();
    let width = functions.iter().map(String::len).chain([8]).max().unwrap_or(8);
    let column = outcomes.iter().map(|(name, _)| name.len()).chain([12]).max().unwrap_or(12);
    let mut out = format!("{:<width$}", "function");
    for (name, _) in outcomes {
        out += &format!("  {name:>column$}");
    }
    out.push('\n');
    for function in &functions {
        out += &format!("{function:<width$}");
        for (_, outcome) in outcomes {
            let cell = match outcome {
                Ok(reports) => {
                    let mine: Vec<&CaseReport> =
                        reports.iter().filter(|c| &c.function == function).collect();
                    let passed = mine.iter().filter(|c| c.passed()).count();
                    let mark = if passed == mine.len() { "" } else { "FAIL " };
                    format!("{mark}{passed}/{}", mine.len())
                }
                Err(_) => "not run".to_string(),
            };
            out += &format!("  {cell:>column$}");
        }
        out.push('\n');
    }
    for (name, outcome) in outcomes {
        if let Err(why) = outcome {
            out += &format!("{name}: not run: {why}\n");
        }
    }
    out
}
