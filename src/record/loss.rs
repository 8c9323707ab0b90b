//! `loss.csv`: a run's loss per optimiser step, `step,learning_rate,total,<terms>`: written
//! by the training loop ([`loss_csv`]) and read by the report ([`loss_totals`]), side by side.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// One row of the loss curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LossRow {
    /// 0-based optimiser step.
    pub step: u64,
    /// Learning rate used.
    pub learning_rate: f64,
    /// The loss.
    pub total: f64,
    /// The terms, in [`crate::train::loss::LossTerms::names`] order.
    pub terms: Vec<f64>,
}

/// `step,learning_rate,total,<terms>` lines.
pub fn loss_csv(names: &[&str], rows: &[LossRow]) -> String {
    let mut out = format!("step,learning_rate,total,{}\n", names.join(","));
    for row in rows {
        let terms: Vec<String> = row.terms.iter().map(|v| format!("{v:e}")).collect();
        out.push_str(&format!(
            "{},{:e},{:e},{}\n",
            row.step,
            row.learning_rate,
            row.total,
            terms.join(",")
        ));
    }
    out
}

/// The first columns of every `loss.csv`, before the terms.
const LOSS_COLUMNS: [&str; 3] = ["step", "learning_rate", "total"];

/// Parses a run's `loss.csv` read from `path` ([`loss_csv`]'s layout): the term names of its
/// header and its rows. Strict, as a record must be: the header starts with
/// `step,learning_rate,total`; every line ends with a newline and has the header's number of
/// fields, its steps run
/// 0, 1, 2, ... and every number is finite.
///
/// # Errors
/// The first line that breaks a rule, named with its line number and what was expected.
pub fn parse_loss_csv(path: &Path, text: &str) -> Result<(Vec<String>, Vec<LossRow>)> {
    // Every line the writer writes ends with a newline: a file without one is cut short.
    if !text.is_empty() && !text.ends_with('\n') {
        return Err(Error::parse(
            path,
            format!(
                "line {}: expected every line to end with a newline, found the last one cut short",
                text.lines().count()
            ),
        ));
    }
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    if header.len() < LOSS_COLUMNS.len() + 1 || header[..3] != LOSS_COLUMNS {
        return Err(Error::parse(
            path,
            format!(
                "line 1: expected the header `step,learning_rate,total,<terms>`, found {:?}",
                header.join(",")
            ),
        ));
    }
    let names: Vec<String> = header[3..].iter().map(|n| n.to_string()).collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let bad = |what: String| Error::parse(path, format!("line {}: {what}", i + 2));
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != header.len() {
            return Err(bad(format!(
                "expected {} comma-separated fields as the header has, found {} in {line:?}",
                header.len(),
                fields.len()
            )));
        }
        let step = fields[0]
            .parse::<u64>()
            .map_err(|_| bad(format!("expected a step number, found {:?}", fields[0])))?;
        if step != rows.len() as u64 {
            return Err(bad(format!("expected step {}, found step {step}", rows.len())));
        }
        let mut numbers = Vec::with_capacity(fields.len() - 1);
        for (k, field) in fields.iter().enumerate().skip(1) {
            match field.parse::<f64>() {
                Ok(value) if value.is_finite() => numbers.push(value),
                _ => {
                    return Err(bad(format!(
                        "expected a finite number in column {}, found {field:?}",
                        header[k]
                    )));
                }
            }
        }
        rows.push(LossRow {
            step,
            learning_rate: numbers[0],
            total: numbers[1],
            terms: numbers[2..].to_vec(),
        });
    }
    Ok((names, rows))
}

/// `(step, total)` of every line of a run's `loss.csv` ([`parse_loss_csv`]).
///
/// # Errors
/// An unreadable file, or one that [`parse_loss_csv`] refuses.
pub fn loss_totals(path: &Path) -> Result<Vec<(u64, f64)>> {
    let text = crate::data::io::read_text(path)?;
    let (_, rows) = parse_loss_csv(path, &text)?;
    Ok(rows.iter().map(|row| (row.step, row.total)).collect())
}
