//! One report section: everything it shows, collected from the records once ([`Section`]),
//! and its markdown ([`render`]), made from that data alone.

use std::path::Path;

use crate::error::Result;
use crate::plots::loss_curves::Curve;
use crate::record::{CurvePoint, RunDiagnostics, RunDir};
use crate::results::ledger::FolderTime;
use crate::results::preregistration::{Preregistration, RegisteredOutcome};
use crate::results::rows::RowResult;
use crate::results::truth::{self, OracleRun};
use crate::results::warmups::{WarmupResult, render_warmups};

/// The first line of the generated section of `group`.
pub fn begin_marker(group: &str) -> String {
    format!("<!-- results:begin {group} (written by `monodepth-repro report`; do not edit) -->")
}

/// How the rows table's count line of `group`'s section starts, before the number of
/// finished rows.
fn count_line_start(group: &str) -> String {
    format!("Runs `{group}`: ")
}

/// The number of finished rows the section of `group` in `text` shows (its count line, as
/// [`render`] writes it); `None` when `text` has no such section.
pub fn finished_rows_shown(text: &str, group: &str) -> Option<usize> {
    let section = &text[text.find(&begin_marker(group))?..];
    let start = count_line_start(group);
    let rest = &section[section.find(&start)? + start.len()..];
    rest.split(' ').next()?.parse().ok()
}

/// The last line of the generated section of `group`.
pub fn end_marker(group: &str) -> String {
    format!("<!-- results:end {group} -->")
}

/// What the section of the registered group adds: the pre-registered comparisons, decided,
/// and each registered seed's diagnostics.
#[derive(Debug, Clone)]
pub struct Registered {
    /// The committed registration.
    pub registration: Preregistration,
    /// Its comparisons, decided over its seeds.
    pub outcomes: Vec<RegisteredOutcome>,
    /// Each registered seed's diagnostics, in seed order.
    pub per_seed: Vec<Vec<RunDiagnostics>>,
}

/// Everything one section shows, read from the records.
#[derive(Debug, Clone)]
pub struct Section {
    /// The group's folder name.
    pub group: String,
    /// Every row's result ([`crate::results::rows::collect`]).
    pub results: Vec<RowResult>,
    /// The finished rows' diagnostics, in table order.
    pub diagnostics: Vec<RunDiagnostics>,
    /// The learning curves (label, points).
    pub curves: Vec<(String, Vec<CurvePoint>)>,
    /// The oracle reference runs (and those borrowed from other seeds).
    pub oracles: Vec<OracleRun>,
    /// The loss curves of the Table 2 rows and of the Table 3 rows.
    pub loss_curves: [Vec<Curve>; 2],
    /// The warm-ups with the records that started from each.
    pub warmups: Vec<WarmupResult>,
    /// The time the section's records spent.
    pub times: Vec<FolderTime>,
    /// The pre-registered comparisons, when this is the registered group's section.
    pub registered: Option<Registered>,
}

impl Section {
    /// A section of `results` alone: no diagnostics, curves, oracles, warm-ups or times.
    pub fn of_rows(group: &str, results: Vec<RowResult>) -> Section {
        Section {
            group: group.to_string(),
            results,
            diagnostics: Vec::new(),
            curves: Vec::new(),
            oracles: Vec::new(),
            loss_curves: [Vec::new(), Vec::new()],
            warmups: Vec::new(),
            times: Vec::new(),
            registered: None,
        }
    }
}

/// The loss curves of the rows of paper table `table` from their records in
/// `results/<group>/<row>/loss.csv` (empty for a row without one).
///
/// # Errors
/// A loss.csv that cannot be read or parsed (named).
pub fn loss_curves(
    results_dir: &Path,
    group: &str,
    results: &[RowResult],
    table: u32,
) -> Result<Vec<Curve>> {
    results
        .iter()
        .filter(|r| (table == 3) == r.row.base.is_some())
        .map(|r| {
            let run = RunDir::new(results_dir.join(group).join(r.row.run_id()));
            let curve = if r.run.is_some() && run.loss().is_file() {
                run.read_loss_totals()?
            } else {
                Vec::new()
            };
            Ok((r.row.id.clone(), curve))
        })
        .collect()
}

/// A figure the section links to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Figure {
    /// Where it was written (relative to where `report` ran).
    pub path: String,
    /// Its path as the markdown links it: relative to the folder of `--out` when the figure
    /// lies below it, else [`Figure::path`].
    pub link: String,
    /// Its alternative text.
    pub alt: String,
}

/// The markdown section of `section` (between [`begin_marker`] and [`end_marker`]): the
/// verdict table first when the group is registered, the rows beside the paper's, the
/// ablations, the warm-ups, the truth diagnostics, the registered comparisons and the time
/// spent, then `figures`.
pub fn render(section: &Section, figures: &[Figure]) -> String {
    let group = &section.group;
    let mut out = format!("{}\n\n", begin_marker(group));
    if let Some(r) = &section.registered {
        let verdicts = crate::results::verdicts::render(&r.registration, &r.outcomes, &r.per_seed);
        if !verdicts.is_empty() {
            out.push_str(verdicts.trim_end());
            out.push_str("\n\n");
        }
    }
    out.push_str(&render_rows(&section.results, group));
    let comparisons = crate::results::comparisons::render(&section.results);
    if !comparisons.is_empty() {
        out.push('\n');
        out.push_str(&comparisons);
    }
    out.push_str(&render_warmups(&section.warmups));
    let truth = render_truth(section);
    let truth = truth.trim();
    if !truth.is_empty() {
        out.push('\n');
        out.push_str(truth.trim_end());
        out.push('\n');
    }
    for figure in figures {
        out.push_str(&format!("\n![{}]({})\n", figure.alt, figure.link));
    }
    out.push_str(&format!("\n{}\n", end_marker(group)));
    out
}

/// The parts beyond the paper's metrics, in order: reference points, saturation, truth
/// regions, components, masks, learning curves, the registered comparisons, the time spent.
fn render_truth(section: &Section) -> String {
    let diagnostics = &section.diagnostics;
    [
        truth::render_references(&section.results, diagnostics, &section.oracles),
        truth::render_saturation(diagnostics),
        truth::render_regions(diagnostics),
        crate::results::component_table::render_components(diagnostics),
        crate::results::mask_table::render_masks(diagnostics),
        truth::render_curves(&section.curves),
        match &section.registered {
            Some(r) => crate::results::preregistration::render(&r.registration, &r.outcomes),
            None => String::new(),
        },
        crate::results::ledger::render(&section.times),
    ]
    .into_iter()
    .filter(|part| !part.is_empty())
    .collect::<Vec<_>>()
    .join("\n")
}

/// The table of every row: the paper's metrics and ours, ratios, steps, time per step and
/// checksums, with the constant-depth baseline's line.
pub fn render_rows(results: &[RowResult], group: &str) -> String {
    let mut out = String::new();
    let finished = results.iter().filter(|r| r.run.is_some()).count();
    let stale = match results.iter().filter(|r| r.stale).count() {
        0 => String::new(),
        n => format!(" ({n} more have a run of an older configuration, not shown)"),
    };
    out.push_str(&format!(
        "{}{finished} of {} rows finished{stale}. Each row: the paper's metrics (P) and ours \
         (O; `O, constant depth`: our metrics equal the baseline's, the row's depth is \
         constant); `const` is the constant-depth baseline on the same test images; checksums are the \
         first 12 hex digits of sha256 (full values in `results/{}/<row>/checksums.json`).\n\n",
        count_line_start(group),
        results.len(),
        group
    ));
    out.push_str("| # | row | | abs_rel | sq_rel | rmse | rmse_log | a1 | a2 | a3 | ratio med / std | steps | s/step | weights | predictions |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (i, r) in results.iter().enumerate() {
        let p = r.row.paper;
        out.push_str(&format!(
            "| {} | {} | P | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | | | | | |\n",
            i + 1,
            r.row.id,
            p.abs_rel,
            p.sq_rel,
            p.rmse,
            p.rmse_log,
            p.a1,
            p.a2,
            p.a3
        ));
        match &r.run {
            Some((m, c, t)) => {
                let e = m.metrics;
                let per_step = t.map(|t| format!("{:.2}", t.seconds_per_step)).unwrap_or_default();
                let label = if r.constant_depth() { "O, constant depth" } else { "O" };
                out.push_str(&format!(
                    "| | | {label} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} / {:.3} | {} | {} | `{}` | `{}` |\n",
                    e.abs_rel, e.sq_rel, e.rmse, e.rmse_log, e.a1, e.a2, e.a3,
                    m.ratio_median, m.ratio_std, m.steps, per_step, &c.weights[..12], &c.predictions[..12]
                ));
            }
            None => match &r.diverged {
                Some(d) => out.push_str(&format!(
                    "| | | O | diverged at step {}: `{}` = {} | | | | | | | | | | | |\n",
                    d.step, d.term, d.value
                )),
                None if r.stale => out.push_str(
                    "| | | O | stale: run with an older configuration, not shown | | | | | | | | | | | |\n",
                ),
                None => out.push_str("| | | O | not run | | | | | | | | | | | |\n"),
            },
        }
    }
    if let Some((m, _, _)) = results.iter().find_map(|r| r.run.as_ref()) {
        let b = m.constant_depth_baseline;
        out.push_str(&format!(
            "| | const | | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | | | | | |\n",
            b.abs_rel, b.sq_rel, b.rmse, b.rmse_log, b.a1, b.a2, b.a3
        ));
    }
    out
}
