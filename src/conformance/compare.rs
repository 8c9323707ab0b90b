//! The tolerance rule applied to whole cases.

use super::format::Tolerance;
use super::registry::Outputs;

/// The outcome of one case: the largest errors seen and every problem found. A case passes
/// when it has no problem.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseReport {
    /// The case id.
    pub id: String,
    /// Its function id.
    pub function: String,
    /// Largest `|actual - expected|` over all outputs (infinite for a non-finite actual).
    pub max_abs: f64,
    /// Largest `|actual - expected| / |expected|` over elements with `expected != 0`.
    pub max_rel: f64,
    /// What failed, one line each; empty when the case passes.
    pub problems: Vec<String>,
}

impl CaseReport {
    /// Whether the case passed.
    pub fn passed(&self) -> bool {
        self.problems.is_empty()
    }

    /// A failed case with one problem and no measured error (for cases that could not run).
    pub fn failed(id: &str, function: &str, problem: String) -> Self {
        CaseReport {
            id: id.into(),
            function: function.into(),
            max_abs: 0.0,
            max_rel: 0.0,
            problems: vec![problem],
        }
    }
}

/// Compares `actual` outputs with `expected` ones element by element: an element passes when
/// `|actual - expected| <= abs + rel * |expected|`; a NaN or infinite actual never does. Shapes
/// must match exactly, and the output names must be the same.
pub fn compare_outputs(
    id: &str,
    function: &str,
    expected: &Outputs,
    actual: &Outputs,
    tolerance: Tolerance,
) -> CaseReport {
    let mut report = CaseReport {
        id: id.into(),
        function: function.into(),
        max_abs: 0.0,
        max_rel: 0.0,
        problems: Vec::new(),
    };
    for (name, want) in expected {
        let Some(got) = actual.get(name) else {
            report.problems.push(format!("output `{name}` is missing"));
            continue;
        };
        if got.shape != want.shape {
            report.problems.push(format!(
                "output `{name}`: expected shape {:?}, found {:?}",
                want.shape, got.shape
            ));
            continue;
        }
        let mut failures = 0usize;
        let mut first = None;
        for (index, (&e, &a)) in want.data.iter().zip(&got.data).enumerate() {
            let abs = if a.is_finite() { ((a as f64) - (e as f64)).abs() } else { f64::INFINITY };
            report.max_abs = report.max_abs.max(abs);
            if e != 0.0 {
                report.max_rel = report.max_rel.max(abs / (e as f64).abs());
            }
            if !tolerance.accepts(e, a) {
                failures += 1;
                first.get_or_insert((index, e, a));
            }
        }
        if let Some((index, e, a)) = first {
            report.problems.push(format!(
                "output `{name}`: {failures} of {} elements outside tolerance (abs {}, rel {}); first at flat index {index}: expected {e}, found {a}",
                want.data.len(),
                tolerance.abs,
                tolerance.rel
            ));
        }
    }
    for name in actual.keys().filter(|name| !expected.contains_key(*name)) {
        report.problems.push(format!("unexpected output `{name}`"));
    }
    report
}
