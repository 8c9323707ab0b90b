//! The per-function conformance table printed by `goldens check` and `verify`.

use super::compare::CaseReport;
use super::registry::all_functions;
use super::verify::CaseRef;

/// One row: a function's totals.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionRow {
    /// Function id.
    pub function: String,
    /// Cases compared.
    pub cases: usize,
    /// Cases that failed.
    pub failed: usize,
    /// Reference cases not found in the candidate.
    pub missing: usize,
    /// Largest absolute error.
    pub max_abs: f64,
    /// Largest relative error where the relative tolerance applies ([`CaseReport::max_rel`]).
    pub max_rel: f64,
    /// Largest share of the tolerance an element uses ([`CaseReport::worst`]).
    pub worst: f64,
}

/// Totals per function, in registry order (functions with nothing to report are left out).
pub fn rows(cases: &[CaseReport], missing: &[CaseRef]) -> Vec<FunctionRow> {
    let mut ids: Vec<String> = all_functions().iter().map(|f| f.id.to_string()).collect();
    for extra in cases.iter().map(|c| &c.function).chain(missing.iter().map(|m| &m.function)) {
        if !ids.contains(extra) {
            ids.push(extra.clone());
        }
    }
    ids.into_iter()
        .filter_map(|function| {
            let mine: Vec<&CaseReport> = cases.iter().filter(|c| c.function == function).collect();
            let missing = missing.iter().filter(|m| m.function == function).count();
            (!mine.is_empty() || missing > 0).then(|| FunctionRow {
                cases: mine.len(),
                failed: mine.iter().filter(|c| !c.passed()).count(),
                missing,
                max_abs: mine.iter().map(|c| c.max_abs).fold(0.0, f64::max),
                max_rel: mine.iter().map(|c| c.max_rel).fold(0.0, f64::max),
                worst: mine.iter().map(|c| c.worst).fold(0.0, f64::max),
                function,
            })
        })
        .collect()
}

/// The table as text, with a totals line, then the failing, missing and unknown cases
/// (at most `detail_limit` of each, the rest counted).
pub fn render(
    cases: &[CaseReport],
    missing: &[CaseRef],
    unknown: &[CaseRef],
    detail_limit: usize,
) -> String {
    let rows = rows(cases, missing);
    let width = rows.iter().map(|r| r.function.len()).chain([8]).max().unwrap_or(8);
    let mut out = format!(
        "{:<width$}  {:>5}  {:>6}  {:>7}  {:>10}  {:>10}  {:>10}  result\n",
        "function", "cases", "failed", "missing", "max abs", "max rel", "worst/tol"
    );
    for r in &rows {
        let result = if r.failed == 0 && r.missing == 0 { "pass" } else { "FAIL" };
        out.push_str(&format!(
            "{:<width$}  {:>5}  {:>6}  {:>7}  {:>10.3e}  {:>10.3e}  {:>10.3e}  {result}\n",
            r.function, r.cases, r.failed, r.missing, r.max_abs, r.max_rel, r.worst
        ));
    }
    out.push_str(
        "(max rel: over the elements where the relative tolerance applies; worst/tol: the largest |actual - expected| / (abs + rel |expected|), at most 1 when a case passes)\n",
    );
    let failed: Vec<&CaseReport> = cases.iter().filter(|c| !c.passed()).collect();
    out.push_str(&format!(
        "{} cases compared, {} passed, {} failed, {} missing, {} unknown\n",
        cases.len(),
        cases.len() - failed.len(),
        failed.len(),
        missing.len(),
        unknown.len()
    ));
    detail(
        &mut out,
        "failed",
        failed.iter().map(|c| format!("{}: {}", c.id, c.problems.join("; "))),
        detail_limit,
    );
    detail(&mut out, "missing", missing.iter().map(|m| m.id.clone()), detail_limit);
    detail(
        &mut out,
        "unknown (not in the reference)",
        unknown.iter().map(|m| m.id.clone()),
        detail_limit,
    );
    out
}

fn detail(
    out: &mut String,
    title: &str,
    lines: impl ExactSizeIterator<Item = String>,
    limit: usize,
) {
    let total = lines.len();
    if total == 0 {
        return;
    }
    out.push_str(&format!("{title}:\n"));
    for line in lines.take(limit) {
        out.push_str(&format!("  {line}\n"));
    }
    if total > limit {
        out.push_str(&format!("  ... and {} more\n", total - limit));
    }
}
