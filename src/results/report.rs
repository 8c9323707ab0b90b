//! `monodepth-repro report`: the results of every run of a profile beside the paper's
//! numbers and the paper's ablations ([`crate::results::comparisons`]), written into
//! REPRODUCING.md between two markers, and the scale-ratio plot (the paper's Fig. 4) as a PNG.
//! It first records the runs in `runs/` into `results/` ([`crate::results::records`]) and
//! then reads `results/` only, so the tables need no weights and survive a fresh clone.
//!
//! The figures ([`crate::plots`]: Fig. 4's scale ratios, the loss curves of each table, the
//! ablations paper vs ours) are drawn from the same records into `--figures` and linked
//! from the section.

use std::path::{Path, PathBuf};

use crate::backend::ComputeDevice;
use crate::data::io::{read_json, write_atomic};
use crate::error::{Error, Result};
use crate::experiment::TableRow;
use crate::results::records::{RecordChange, record_runs};
use crate::results::truth;
pub use crate::results::warmups::{WarmupResult, collect_warmups};
use crate::results::warmups::{render_warmups, with_starters};
use crate::train::config::{
    TrainProfile, TrainingSignal, device_suffix, group_name, signal_suffix,
};
use crate::train::evaluate::RunMetrics;
use crate::train::rows::all_rows;
use crate::train::run::{Divergence, RunChecksums, Timing};
use crate::train::run_dir::{RunDir, RunState};

/// The first line of the generated section of `group`.
pub fn begin_marker(group: &str) -> String {
    format!("<!-- results:begin {group} (written by `monodepth-repro report`; do not edit) -->")
}

/// The last line of the generated section of `group`.
pub fn end_marker(group: &str) -> String {
    format!("<!-- results:end {group} -->")
}

/// One row's results, if its run finished.
#[derive(Debug, Clone)]
pub struct RowResult {
    /// The paper row.
    pub row: TableRow,
    /// Metrics, checksums and timing of a finished run.
    pub run: Option<(RunMetrics, RunChecksums, Option<Timing>)>,
    /// Where an unfinished run stopped on a non-finite loss.
    pub diverged: Option<Divergence>,
    /// The row's folder holds a run of another configuration than this code resolves (an
    /// older version): neither its metrics nor its divergence are shown.
    pub stale: bool,
}

impl RowResult {
    /// Whether the finished run's seven metrics equal the constant-depth baseline's: its
    /// test predictions are constant per image (median scaling turns any constant into each
    /// image's median ground truth), so the row learnt nothing the metrics can see.
    pub fn constant_depth(&self) -> bool {
        self.run.as_ref().is_some_and(|(m, _, _)| m.metrics == m.constant_depth_baseline)
    }
}

/// The options of `report`, as the command line gives them.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// Which runs to report.
    pub profile: TrainProfile,
    /// Where the runs are (their small files are recorded into `--results` first); default
    /// `runs` when it exists, else the report is made from the records alone. A folder
    /// given here must exist.
    pub runs: Option<PathBuf>,
    /// Where the committed records of the runs are kept and read from.
    pub results: PathBuf,
    /// Report the runs made with `reproduce --steps N` (runs/<profile>-<N>steps/).
    pub steps: Option<u64>,
    /// Report the runs of this seed (another seed than the default's are in
    /// runs/<profile>-seed<N>/).
    pub seed: u64,
    /// The markdown file whose results section is replaced.
    pub out: PathBuf,
    /// Where the scale-ratio plot is written.
    pub figures: PathBuf,
    /// Write `--out` and the plot even when they hold something `report` did not write (a
    /// file without a results section is given one; a file that is not text is replaced).
    pub force: bool,
    /// Report the runs trained on this device (`reproduce --device`; a GPU's are in
    /// runs/<profile>-<device>/).
    pub device: ComputeDevice,
}

/// Reads every row's record in `results/<group>/` (a profile name, or
/// `<profile>-<N>steps`; the same layout as `runs/`): the record of its run's row
/// ([`TableRow::run_id`]; Table 3's ResNet-18 is M3's record).
///
/// # Errors
/// A finished run whose files do not parse.
pub fn collect(results: &Path, group: &str) -> Result<Vec<RowResult>> {
    all_rows()
        .into_iter()
        .map(|row| {
            let dir = RunDir::new(results.join(group).join(row.run_id()));
            let (mut run, mut diverged) = (None, None);
            match dir.state()? {
                RunState::Stale => {
                    return Ok(RowResult { row, run, diverged, stale: true });
                }
                RunState::Finished => {
                    let timing_path = dir.timing();
                    let timing =
                        if timing_path.is_file() { Some(read_json(&timing_path)?) } else { None };
                    run = Some((
                        read_json(&dir.metrics())?,
                        RunChecksums::read(&dir.checksums())?,
                        timing,
                    ));
                }
                RunState::Diverged => diverged = Some(read_json(&dir.diverged())?),
                RunState::Empty | RunState::Unfinished => {}
            }
            Ok(RowResult { row, run, diverged, stale: false })
        })
        .collect()
}

/// The markdown section (between [`begin_marker`] and [`end_marker`]).
/// `verdicts` is the verdict table ([`crate::results::verdicts`]), placed first; `truth` is
/// the markdown of [`crate::results::truth`] (saturation, learning curves), placed after the
/// warm-ups; empty for none.
pub fn render(
    results: &[RowResult],
    warmups: &[WarmupResult],
    verdicts: &str,
    truth: &str,
    group: &str,
    figures: &[Figure],
) -> String {
    let mut out = format!("{}\n\n", begin_marker(group));
    if !verdicts.is_empty() {
        out.push_str(verdicts.trim_end());
        out.push_str("\n\n");
    }
    let finished = results.iter().filter(|r| r.run.is_some()).count();
    let stale = match results.iter().filter(|r| r.stale).count() {
        0 => String::new(),
        n => format!(" ({n} more have a run of an older configuration, not shown)"),
    };
    out.push_str(&format!(
        "Runs `{}`: {finished} of {} rows finished{stale}. Each row: the paper's metrics (P) and ours \
         (O; `O, constant depth`: our metrics equal the baseline's, the row's depth is \
         constant); `const` is the constant-depth baseline on the same test images; checksums are the \
         first 12 hex digits of sha256 (full values in `results/{}/<row>/checksums.json`).\n\n",
        group,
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
    let comparisons = crate::results::comparisons::render(results);
    if !comparisons.is_empty() {
        out.push('\n');
        out.push_str(&comparisons);
    }
    out.push_str(&render_warmups(warmups));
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

/// Replaces (or appends) the results section of `group` in `text`.
pub fn splice(text: &str, group: &str, section: &str) -> String {
    let (begin_text, end_text) = (begin_marker(group), end_marker(group));
    match (text.find(&begin_text), text.find(&end_text)) {
        (Some(begin), Some(end)) if end > begin => {
            let after = &text[end + end_text.len()..];
            format!("{}{}{}", &text[..begin], section.trim_end(), after)
        }
        _ => format!("{}\n{}", text.trim_end_matches('\n').to_string() + "\n", section),
    }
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

/// The loss curves of the rows of paper table `table` from their records in
/// `results/<group>/<row>/loss.csv` (empty for a row without one).
///
/// # Errors
/// A loss.csv that cannot be read or parsed (named).
fn loss_curves(
    results_dir: &Path,
    group: &str,
    results: &[RowResult],
    table: u32,
) -> Result<Vec<crate::plots::loss_curves::Curve>> {
    results
        .iter()
        .filter(|r| (table == 3) == r.row.base.is_some())
        .map(|r| {
            let path = RunDir::new(results_dir.join(group).join(r.row.run_id())).loss();
            let curve = if r.run.is_some() && path.is_file() {
                crate::results::records::loss_totals(&path)?
            } else {
                Vec::new()
            };
            Ok((r.row.id.clone(), curve))
        })
        .collect()
}

/// What [`report`] did.
#[derive(Debug, Clone)]
pub struct ReportOutcome {
    /// The markdown file written.
    pub out: PathBuf,
    /// Every ended run found in `runs/` and what recording it did.
    pub records: Vec<RecordChange>,
    /// The figures written (none for a group without finished rows).
    pub figures: Vec<Figure>,
}

/// Runs `report`: records the ended runs of `runs/` into `results/`, then writes the
/// section and the plot from `results/`.
///
/// # Errors
/// Unreadable run files, an unwritable record or output.
pub fn report(args: &ReportOptions) -> Result<ReportOutcome> {
    let standard = crate::train::config::TrainConfig::resolve_steps(args.profile);
    let group = group_name(args.profile, args.steps.filter(|&s| s != standard), args.seed)
        + &device_suffix(args.device);
    let runs = match &args.runs {
        Some(runs) if !runs.is_dir() => {
            return Err(Error::invalid(
                runs.display().to_string(),
                "--runs: expected a directory of runs made by `reproduce`, found none (leave --runs out to report from the records in --results alone)",
            ));
        }
        Some(runs) => Some(runs.clone()),
        None => Some(PathBuf::from("runs")).filter(|runs| runs.is_dir()),
    };
    let text = existing_report(&args.out, args.force)?;
    let figure_path = |name: &str| args.figures.join(format!("{name}.png"));
    let names = [
        format!("scale_ratios_{group}"),
        format!("loss_curves_{group}_table2"),
        format!("loss_curves_{group}_table3"),
        format!("ablations_{group}"),
        format!("learning_curves_{group}"),
        format!("forest_{group}"),
    ];
    for name in &names {
        check_plot_path(&figure_path(name), args.force)?;
    }
    // Two reports into one results folder at once would interleave their records.
    let _lock = crate::data::io::lock_or_refuse(&args.results, "recording runs into")?;
    let registration = crate::results::preregistration::Preregistration::committed();
    let registered = registration.profile == args.profile
        && registration.seeds.first().is_some_and(|&seed| registration.group(seed) == group);
    let mut records = Vec::new();
    if let (Some(runs), true) = (&runs, registered) {
        // The other seeds of the pre-registered comparisons, decided in this group's section.
        for &seed in &registration.seeds[1..] {
            records.extend(record_runs(runs, &args.results, &registration.group(seed))?);
        }
    }
    if let Some(runs) = &runs {
        // The group, and the oracle reference runs beside it.
        for signal in [
            TrainingSignal::SelfSupervised,
            TrainingSignal::ExactPoses,
            TrainingSignal::SupervisedDepth,
        ] {
            let group = format!("{group}{}", signal_suffix(signal));
            records.extend(record_runs(runs, &args.results, &group)?);
        }
    }
    let results = collect(&args.results, &group)?;
    let diagnostics = truth::collect_diagnostics(&args.results, &group, &results)?;
    let curves = truth::collect_curves(&args.results, &group, &results)?;
    let mut oracles = truth::collect_oracles(&args.results, &group)?;
    if registered {
        // The main section shows the other seeds' exact-pose oracles when it has none.
        let mut others = Vec::new();
        for &seed in &registration.seeds[1..] {
            others.extend(truth::collect_oracles(&args.results, &registration.group(seed))?);
        }
        oracles = truth::with_borrowed_exact_poses(oracles, others);
    }
    let abs_rel_curves: Vec<crate::plots::loss_curves::Curve> = curves
        .iter()
        .map(|(row, points)| {
            (row.clone(), points.iter().map(|p| (p.step, p.abs_rel as f64)).collect())
        })
        .collect();
    let outcomes = if registered {
        crate::results::preregistration::decide_registered(&registration, &args.results)?
    } else {
        Vec::new()
    };
    let drawn = [
        (
            crate::plots::scale_ratios::figure(
                &results,
                &format!("Scale ratios per row, runs `{group}` (the paper's Fig. 4)"),
            )?,
            "Scale ratios per row (the paper's Fig. 4): median and spread of the per-image ratio, ours beside the paper's per-representation values",
        ),
        (
            crate::plots::loss_curves::figure(
                &loss_curves(&args.results, &group, &results, 2)?,
                &format!(
                    "Table 2 rows, runs `{group}`: total loss (y) per training step (x), each panel on its own y scale"
                ),
            )?,
            "Loss curves of the Table 2 rows",
        ),
        (
            crate::plots::loss_curves::figure(
                &loss_curves(&args.results, &group, &results, 3)?,
                &format!(
                    "Table 3 rows, runs `{group}`: total loss (y) per training step (x), each panel on its own y scale"
                ),
            )?,
            "Loss curves of the Table 3 rows",
        ),
        (
            crate::plots::ablations::figure(
                &crate::results::comparisons::differences(&results),
                &format!("The paper's ablations, runs `{group}`: paper vs ours"),
            )?,
            "The paper's ablations: change of abs_rel, paper vs ours",
        ),
        (
            crate::plots::loss_curves::figure(
                &abs_rel_curves,
                &format!(
                    "Learning curves, runs `{group}`: validation abs_rel (y) per training step (x), each panel on its own y scale"
                ),
            )?,
            "Learning curves: validation abs_rel per training step",
        ),
        (
            crate::plots::forest::figure(
                &crate::results::preregistration::forest_rows(&outcomes),
                registration.margin,
                &format!(
                    "Pre-registered comparisons, runs `{group}` and its other seeds: paired differences over seeds"
                ),
            )?,
            "The pre-registered comparisons: our paired differences with intervals beside the paper's",
        ),
    ];
    let mut figures = Vec::new();
    for (name, (png, alt)) in names.iter().zip(drawn) {
        if let Some(png) = png {
            let path = figure_path(name);
            write_atomic(&path, &png)?;
            // The link is relative to the markdown file's folder, so it works wherever --out is.
            let base = args.out.parent().unwrap_or(Path::new(""));
            let link = path.strip_prefix(base).unwrap_or(&path).display().to_string();
            figures.push(Figure { path: path.display().to_string(), link, alt: alt.to_string() });
        }
    }
    // The groups this section reports on: its seeds' rows and its oracles.
    let mut section_groups: Vec<String> = if registered {
        registration.seeds.iter().map(|&seed| registration.group(seed)).collect()
    } else {
        vec![group.clone()]
    };
    section_groups.extend(
        [TrainingSignal::ExactPoses, TrainingSignal::SupervisedDepth]
            .map(|signal| format!("{group}{}", signal_suffix(signal))),
    );
    // A warm-up also started the other seeds' oracles that the section borrows.
    let mut starters = section_groups.clone();
    if registered {
        starters.extend(truth::borrowed_oracle_groups(&oracles, registration.seeds[0], |seed| {
            registration.group(seed)
        }));
    }
    let warmups = with_starters(
        collect_warmups(&args.results, args.profile.name())?,
        &args.results,
        &starters,
    )?;
    let mut timed = section_groups;
    timed.push(format!("{}/warmup", args.profile.name()));
    let time =
        crate::results::ledger::render(&crate::results::ledger::collect(&args.results, &timed)?);
    let truth = [
        truth::render_references(&results, &diagnostics, &oracles),
        truth::render_saturation(&diagnostics),
        truth::render_regions(&diagnostics),
        crate::results::components::render_components(&diagnostics),
        crate::results::masks::render_masks(&diagnostics),
        truth::render_curves(&curves),
        if registered {
            crate::results::preregistration::render(&registration, &outcomes)
        } else {
            String::new()
        },
        time,
    ]
    .into_iter()
    .filter(|part| !part.is_empty())
    .collect::<Vec<_>>()
    .join("\n");
    let verdicts = if registered {
        let per_seed =
            crate::results::verdicts::collect_registered_diagnostics(&registration, &args.results)?;
        crate::results::verdicts::render(&registration, &outcomes, &per_seed)
    } else {
        String::new()
    };
    let section = render(&results, &warmups, &verdicts, truth.trim(), &group, &figures);
    write_atomic(&args.out, splice(&text, &group, &section).as_bytes())?;
    Ok(ReportOutcome { out: args.out.clone(), records, figures })
}

/// The text of the markdown file `out` that `report` splices its section into: empty for a
/// new path. A file that holds no results section (so `report` did not write it), or is not
/// UTF-8 text, is refused unless `force`.
fn existing_report(out: &Path, force: bool) -> Result<String> {
    if std::fs::symlink_metadata(out).is_err() {
        return Ok(String::new());
    }
    let bytes = crate::data::io::read(out)?;
    let refuse = |found: &str| {
        Err(Error::invalid(
            out.display().to_string(),
            format!(
                "--out: expected a markdown file with a results section written by `report` (or a new path), found {found}; use --force to write it anyway"
            ),
        ))
    };
    match String::from_utf8(bytes) {
        Ok(text) if text.contains("<!-- results:begin ") || text.trim().is_empty() || force => {
            Ok(text)
        }
        Ok(_) => refuse("a text file without one"),
        Err(_) if force => Ok(String::new()),
        Err(_) => refuse("a file that is not UTF-8 text"),
    }
}

/// Refuses to overwrite a plot path that holds something other than a PNG, unless `force`.
fn check_plot_path(path: &Path, force: bool) -> Result<()> {
    if force || std::fs::symlink_metadata(path).is_err() {
        return Ok(());
    }
    let bytes = crate::data::io::read(path)?;
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Ok(())
    } else {
        Err(Error::invalid(
            path.display().to_string(),
            "--figures: expected a PNG written by `report` (or no file) at the plot's path, found another file; use --force to replace it",
        ))
    }
}
