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

/// `(step, total)` of every line of a run's `loss.csv` (`step,learning_rate,total,...`).
///
/// # Errors
/// An unreadable file, or a line whose step or total does not parse (named with its line).
pub fn loss_totals(path: &Path) -> Result<Vec<(u64, f64)>> {
    let text = crate::data::io::read_text(path)?;
    text.lines()
        .enumerate()
        .skip(1)
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| {
            let mut fields = line.split(',');
            let step = fields.next().and_then(|f| f.parse::<u64>().ok());
            let total = fields.nth(1).and_then(|f| f.parse::<f64>().ok());
            match (step, total) {
                (Some(step), Some(total)) => Ok((step, total)),
                _ => Err(Error::parse(
                    path,
                    format!(
                        "line {}: expected `step,learning_rate,total,...`, found {line:?}",
                        i + 1
                    ),
                )),
            }
        })
        .collect()
}
