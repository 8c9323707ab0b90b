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
use crate::data::io::write_atomic;
use crate::error::{Error, Result};
use crate::record::{RunDir, RunGroup};
use crate::results::figures::FigureKind;
use crate::results::preregistration::{Preregistration, decide_registered};
use crate::results::records::{RecordChange, record_runs};
use crate::results::rows::collect;
use crate::results::section::finished_rows_shown;
pub use crate::results::section::{Figure, begin_marker, end_marker, render};
use crate::results::section::{Registered, Section, loss_curves};
use crate::results::truth;
use crate::results::verdicts::collect_registered_diagnostics;
use crate::results::warmups::with_starters;
pub use crate::results::warmups::{WarmupResult, collect_warmups};
use crate::train::config::{TrainProfile, TrainingSignal};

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

/// Runs `report`: records the ended runs of `runs/` into `results/` ([`record`]), then
/// collects the section from `results/` ([`collect_section`]), draws its figures ([`draw`])
/// and writes its markdown ([`render`]).
///
/// # Errors
/// Unreadable run files, an unwritable record or output.
pub fn report(args: &ReportOptions) -> Result<ReportOutcome> {
    let scope = Scope::resolve(args)?;
    check_results_dir(&args.results, scope.runs.is_some())?;
    let text = existing_report(&args.out, args.force)?;
    for kind in FigureKind::ALL {
        check_plot_path(&figure_path(args, kind, &scope.name), args.force)?;
    }
    // Two reports into one results folder at once would interleave their records.
    let _lock = crate::data::io::lock_or_refuse(&args.results, "recording runs into")?;
    let records = record(&scope, &args.results)?;
    let section = collect_section(&scope, args)?;
    refuse_emptied_section(&section, &text, &args.out, args.force)?;
    let figures = draw(&section, args)?;
    let markdown = render(&section, &figures);
    write_atomic(&args.out, splice(&text, &scope.name, &markdown).as_bytes())?;
    Ok(ReportOutcome { out: args.out.clone(), records, figures })
}

/// What one `report` is about, resolved once from its options.
struct Scope {
    /// The group reported.
    group: RunGroup,
    /// Its folder name.
    name: String,
    /// Where the runs to record are, if anywhere.
    runs: Option<PathBuf>,
    /// The committed registration, when this group is its first seed's (the main section,
    /// which also decides the registered comparisons over the other seeds).
    registration: Option<Preregistration>,
    /// The profile's name (its warm-ups' folder is `<profile>/warmup`).
    profile: String,
}

impl Scope {
    /// # Errors
    /// A `--runs` that is not a directory.
    fn resolve(args: &ReportOptions) -> Result<Scope> {
        let group = RunGroup::of(args.profile, args.steps, args.seed).on(args.device);
        let name = group.to_string();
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
        let registration = Preregistration::committed();
        let registered = registration.profile == args.profile
            && registration.seeds.first().is_some_and(|&seed| registration.group(seed) == name);
        Ok(Scope {
            group,
            name,
            runs,
            registration: registered.then_some(registration),
            profile: args.profile.name().to_string(),
        })
    }

    /// The registered seeds after the first (whose group this is); none when unregistered.
    fn other_seeds(&self) -> Vec<RunGroup> {
        self.registration
            .iter()
            .flat_map(|r| r.seeds[1..].iter().map(|&seed| r.run_group(seed)))
            .collect()
    }

    /// The groups of the oracles beside the group: exact poses, supervised depth.
    fn oracle_groups(&self) -> [String; 2] {
        [TrainingSignal::ExactPoses, TrainingSignal::SupervisedDepth]
            .map(|signal| self.group.with_signal(signal).to_string())
    }
}

/// Records the ended runs of every group the section shows: the registered comparisons'
/// other seeds, the group, and its oracles.
///
/// # Errors
/// Unreadable run files or an unwritable record.
fn record(scope: &Scope, results: &Path) -> Result<Vec<RecordChange>> {
    let Some(runs) = &scope.runs else {
        return Ok(Vec::new());
    };
    let mut groups: Vec<String> = scope.other_seeds().iter().map(RunGroup::to_string).collect();
    groups.push(scope.name.clone());
    groups.extend(scope.oracle_groups());
    let mut records = Vec::new();
    for group in groups {
        records.extend(record_runs(runs, results, &group)?);
    }
    Ok(records)
}

/// Everything the section shows, read from the records of `--results`.
///
/// # Errors
/// A record that cannot be read or parsed (named).
fn collect_section(scope: &Scope, args: &ReportOptions) -> Result<Section> {
    let (dir, group) = (&args.results, &scope.name);
    let results = collect(dir, group)?;
    let diagnostics = truth::collect_diagnostics(dir, group, &results)?;
    let curves = truth::collect_curves(dir, group, &results)?;
    let mut oracles = truth::collect_oracles(dir, group)?;
    if scope.registration.is_some() {
        // The main section shows the other seeds' exact-pose oracles when it has none.
        let mut others = Vec::new();
        for other in scope.other_seeds() {
            others.extend(truth::collect_oracles(dir, &other.to_string())?);
        }
        oracles = truth::with_borrowed_exact_poses(oracles, others);
    }
    let registered = match &scope.registration {
        Some(registration) => Some(Registered {
            registration: registration.clone(),
            outcomes: decide_registered(registration, dir)?,
            per_seed: Vec::new(),
        }),
        None => None,
    };
    let loss_curves =
        [loss_curves(dir, group, &results, 2)?, loss_curves(dir, group, &results, 3)?];
    // The groups this section reports on: its seeds' rows and its oracles.
    let mut section_groups = match &scope.registration {
        Some(r) => r.seeds.iter().map(|&seed| r.group(seed)).collect(),
        None => vec![group.clone()],
    };
    section_groups.extend(scope.oracle_groups());
    // A warm-up also started the other seeds' oracles that the section borrows.
    let mut starters = section_groups.clone();
    if let Some(r) = &scope.registration {
        starters
            .extend(truth::borrowed_oracle_groups(&oracles, r.seeds[0], |seed| r.run_group(seed)));
    }
    let warmups = with_starters(collect_warmups(dir, &scope.profile)?, dir, &starters)?;
    let mut timed = section_groups;
    timed.push(format!("{}/{}", scope.profile, RunDir::WARMUPS));
    let times = crate::results::ledger::collect(dir, &timed)?;
    let registered = match registered {
        Some(r) => {
            let per_seed = collect_registered_diagnostics(&r.registration, dir)?;
            Some(Registered { per_seed, ..r })
        }
        None => None,
    };
    Ok(Section {
        group: group.clone(),
        results,
        diagnostics,
        curves,
        oracles,
        loss_curves,
        warmups,
        times,
        registered,
    })
}

/// `--figures/<name>.png` of `kind` for `group`.
fn figure_path(args: &ReportOptions, kind: FigureKind, group: &str) -> PathBuf {
    args.figures.join(format!("{}.png", kind.name(group)))
}

/// Draws every figure that has something to show into `--figures` and returns them with
/// their links relative to the folder of `--out`.
///
/// # Errors
/// A drawing failure or an unwritable figure.
fn draw(section: &Section, args: &ReportOptions) -> Result<Vec<Figure>> {
    let mut figures = Vec::new();
    for kind in FigureKind::ALL {
        let Some(png) = kind.draw(section)? else { continue };
        let path = figure_path(args, kind, &section.group);
        write_atomic(&path, &png)?;
        // The link is relative to the markdown file's folder, so it works wherever --out is.
        let base = args.out.parent().unwrap_or(Path::new(""));
        let link = path.strip_prefix(base).unwrap_or(&path).display().to_string();
        figures.push(Figure {
            path: path.display().to_string(),
            link,
            alt: kind.alt().to_string(),
        });
    }
    Ok(figures)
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

/// Checks `--results`: a directory, or a path that does not exist yet when there are runs
/// to record into it (a new records folder).
///
/// # Errors
/// A path of another kind, or a missing one with nothing to record: bad input, before
/// anything is written.
fn check_results_dir(results: &Path, recording: bool) -> Result<()> {
    match std::fs::metadata(results) {
        Ok(metadata) if metadata.is_dir() => Ok(()),
        Ok(metadata) => Err(Error::invalid(
            results.display().to_string(),
            format!(
                "--results: expected a directory of records, found {}",
                crate::data::io::entry_kind(&metadata)
            ),
        )),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound && recording => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(Error::invalid(
            results.display().to_string(),
            "--results: expected a directory of records, found nothing there and no runs to record into it (check the path, or pass --runs)",
        )),
        Err(e) => Err(Error::io(results, "reading the records folder", e)),
    }
}

/// Refuses to replace a results section that shows rows with one that shows none (a typo'd
/// `--results`, or records removed), unless `force`.
///
/// # Errors
/// [`Error::Invalid`] naming `--out` and the group.
fn refuse_emptied_section(section: &Section, text: &str, out: &Path, force: bool) -> Result<()> {
    let shows_rows = section.results.iter().any(|r| r.run.is_some() || r.diverged.is_some());
    let had_rows = finished_rows_shown(text, &section.group).is_some_and(|n| n > 0);
    if shows_rows || !had_rows || force {
        return Ok(());
    }
    Err(Error::invalid(
        out.display().to_string(),
        format!(
            "--out: its {} section shows results, and the records found show none (is --results right?); use --force to write the empty section",
            section.group
        ),
    ))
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
