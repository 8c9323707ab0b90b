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
    /// Largest `|actual - expected| / |expected|` over the elements where the relative term
    /// of the tolerance is the larger one (`rel * |expected| > abs`): elsewhere a relative
    /// error says nothing (an expected 1e-9 against an actual 0 is a relative error of 1, and
    /// within tolerance).
    pub max_rel: f64,
    /// Largest `|actual - expected| / (abs + rel * |expected|)`: the share of the tolerance
    /// the worst element uses (at most 1 in a passing case; infinite for a non-finite actual).
    pub worst: f64,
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
            worst: 0.0,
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
        worst: 0.0,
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
        // The element that uses the most of its tolerance: (share, index, expected, actual).
        let mut worst: Option<(f64, usize, f32, f32)> = None;
        for (index, (&e, &a)) in want.data.iter().zip(&got.data).enumerate() {
            let abs = if a.is_finite() { ((a as f64) - (e as f64)).abs() } else { f64::INFINITY };
            report.max_abs = report.max_abs.max(abs);
            let relative_bound = tolerance.rel * (e as f64).abs();
            if relative_bound > tolerance.abs {
                report.max_rel = report.max_rel.max(abs / (e as f64).abs());
            }
            // An exact match uses none of a tolerance, even of an exact one (abs = rel = 0).
            let share = if abs == 0.0 { 0.0 } else { abs / (tolerance.abs + relative_bound) };
            report.worst = report.worst.max(share);
            if !tolerance.accepts(e, a) {
                failures += 1;
                if worst.is_none_or(|(w, ..)| share > w) {
                    worst = Some((share, index, e, a));
                }
            }
        }
        if let Some((share, index, e, a)) = worst {
            report.problems.push(format!(
                "output `{name}`: {failures} of {} elements outside tolerance (abs {}, rel {}); the worst at index {} of shape {:?}: expected {e}, found {a} ({share:.3e} times the tolerance)",
                want.data.len(),
                tolerance.abs,
                tolerance.rel,
                multi_index(index, &want.shape),
                want.shape
            ));
        }
    }
    for name in actual.keys().filter(|name| !expected.contains_key(*name)) {
        report.problems.push(format!("unexpected output `{name}`"));
    }
    report
}

/// The row-major multi-index `[i0, i1, ...]` of flat `index` in `shape`, as text.
fn multi_index(index: usize, shape: &[usize]) -> String {
    let mut rest = index;
    let mut parts = vec![0usize; shape.len()];
    for (axis, &size) in shape.iter().enumerate().rev() {
        if size > 0 {
            parts[axis] = rest % size;
            rest /= size;
        }
    }
    let parts: Vec<String> = parts.iter().map(usize::to_string).collect();
    format!("[{}]", parts.join(", "))
}
