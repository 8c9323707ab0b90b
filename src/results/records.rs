//! `results/<group>/<row>/`: the committed record of each run, the input of `report`.
//!
//! A run's folder in `runs/` holds its weights and checkpoints (hundreds of MB, not
//! committed) beside a few small files. `report` copies those small files of every run of
//! this code ([`RunDir::RECORD_FILES`]) into `results/`, which is under version control, and renders
//! the tables from `results/` alone: a table completed over several invocations, machines or
//! sessions survives a fresh clone, and re-running a row that was recorded must leave
//! `git status` clean except for `timing.json` (wall times are the one non-deterministic file).
//!
//! A row's run of another configuration than this code resolves (an older version) is not
//! recorded; a record is replaced only by a current run of the same row. Warm-ups are
//! recorded as found: the rows that use one check its configuration and weights
//! ([`crate::train::warmup`]). A record is never replaced by a run computed on another kind
//! of CPU (`cpu` in `checksums.json`): a seed's rows start from its warm-ups and are compared
//! only on one kind, so such a replacement would leave the seed's other records of another
//! lineage; removing the record is the way to replace it on purpose.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::record::{Expected, RunChecksums, RunDir};

/// What recording one run folder did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RecordChange {
    /// No record existed.
    New(PathBuf),
    /// The record's checksums differ from the run's: (record, old weights, new weights).
    Replaced(PathBuf, String, String),
    /// A current run, recorded before with the same files (but for `timing.json`).
    Same(PathBuf),
    /// A run still training whose learning curve was recorded (again): (record, the last
    /// step its curve has, if any).
    Training(PathBuf, Option<u64>),
    /// The run folder holds a run of another configuration: not recorded.
    Stale(PathBuf),
    /// The run folder is named after a row that repeats another row's settings and is now
    /// that row's run ([`crate::experiment::TableRow::same_run_as`]): (folder, row, run row).
    /// Not recorded.
    SharedRun(PathBuf, String, String),
    /// The run was computed on another kind of CPU than its record: (run folder, record,
    /// the record's CPU, the run's CPU). Not recorded.
    OtherCpu(PathBuf, PathBuf, String, String),
}

/// The row of the run folder `dir` (its name) and the row whose run it now is, when the two
/// differ: a folder left by a version that trained such rows under their own id.
fn shared_run(dir: &Path) -> Option<(String, String)> {
    let name = dir.file_name()?.to_str()?.to_string();
    let row = crate::train::rows::find_rows(std::slice::from_ref(&name)).ok()?.remove(0);
    let run = row.run_id().to_string();
    (run != row.id).then_some((row.id, run))
}

fn checksums_of(dir: &Path) -> Option<RunChecksums> {
    RunDir::new(dir).read_checksums().ok()
}

fn weights_of(dir: &Path) -> Option<String> {
    checksums_of(dir).map(|c| c.weights)
}

/// The CPUs of `record` and of `run` when both name one and they differ.
fn other_cpu(run: &Path, record: &Path) -> Option<(String, String)> {
    let (was, now) = (checksums_of(record)?.cpu, checksums_of(run)?.cpu);
    (was != now).then_some((was, now))
}

/// The step of the last point of the learning curve recorded in `record`, if it has one.
fn last_curve_step(record: &Path) -> Option<u64> {
    RunDir::new(record).read_curve().ok()?.last().map(|p| p.step)
}

/// The folders directly in `root`, sorted by name (none when `root` does not exist); hidden
/// ones (a `--force` run's `.<row>.replacing`, a dataset's `.<name>.partial`) are not runs
/// and are left out.
///
/// # Errors
/// An unreadable `root`.
pub fn sorted_subdirs(root: &Path) -> Result<Vec<PathBuf>> {
    if !root.is_dir() {
        return Ok(Vec::new());
    }
    let mut dirs = Vec::new();
    for entry in std::fs::read_dir(root).map_err(|e| Error::io(root, "listing", e))? {
        let path = entry.map_err(|e| Error::io(root, "listing", e))?.path();
        let hidden = path.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if path.is_dir() && !hidden {
            dirs.push(path);
        }
    }
    dirs.sort();
    Ok(dirs)
}

/// Copies the record files of the ended run in `run` into `record` (removing record files
/// the run does not have, such as a divergence a later run cleared).
fn sync(run: &Path, record: &Path) -> Result<RecordChange> {
    let before = weights_of(record);
    let (run_dir, record_dir) = (RunDir::new(run), RunDir::new(record));
    let existed = record_dir.config().is_file();
    let unchanged = existed && run_dir.same_results_as(&record_dir);
    run_dir.copy_record_to(&record_dir)?;
    let record = record.to_path_buf();
    if !RunDir::new(run).ended() {
        return Ok(RecordChange::Training(record.clone(), last_curve_step(&record)));
    }
    Ok(match (existed, unchanged) {
        (false, _) => RecordChange::New(record),
        (true, true) => RecordChange::Same(record),
        (true, false) => RecordChange::Replaced(
            record.clone(),
            before.unwrap_or_else(|| "none".to_string()),
            weights_of(&record).unwrap_or_else(|| "none".to_string()),
        ),
    })
}

/// Records every ended run of `runs/<group>/` (rows and, under `warmup/`, the pose
/// warm-ups), and every run still training that records a learning curve, into
/// `results/<group>/`, in folder-name order.
///
/// # Errors
/// Unreadable run files or an unwritable record.
pub fn record_runs(runs: &Path, results: &Path, group: &str) -> Result<Vec<RecordChange>> {
    let mut folders = Vec::new();
    for dir in sorted_subdirs(&runs.join(group))? {
        if dir.file_name().is_some_and(|n| n == RunDir::WARMUPS) {
            for warmup in sorted_subdirs(&dir)? {
                folders.push((warmup.clone(), results.join(group).join(RunDir::WARMUPS), true));
            }
        } else {
            folders.push((dir, results.join(group), false));
        }
    }
    // What each folder gets, decided (and every run to record verified) before any record is
    // written: a corrupt run refuses the whole report and leaves results/ as it was.
    enum Step {
        Decided(RecordChange),
        Sync(PathBuf, PathBuf),
    }
    let mut plan = Vec::new();
    for (dir, parent, warmup) in folders {
        let run = RunDir::new(&dir);
        // A run still training is recorded for its learning curve (it has no outcome yet).
        if !(run.ended() || run.curve().is_file()) || !run.config().is_file() {
            continue;
        }
        let record = parent.join(dir.file_name().expect("a folder"));
        plan.push(if let Some((row, run)) = shared_run(&dir).filter(|_| !warmup) {
            Step::Decided(RecordChange::SharedRun(dir, row, run))
        } else if !warmup && !run.holds(Expected::Resolved)? {
            Step::Decided(RecordChange::Stale(dir))
        } else if let Some((was, now)) = other_cpu(&dir, &record) {
            Step::Decided(RecordChange::OtherCpu(dir, record, was, now))
        } else {
            run.verify()?;
            Step::Sync(dir, record)
        });
    }
    plan.into_iter()
        .map(|step| match step {
            Step::Decided(change) => Ok(change),
            Step::Sync(dir, record) => sync(&dir, &record),
        })
        .collect()
}

impl std::fmt::Display for RecordChange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RecordChange::New(record) => write!(f, "recorded {} (new)", record.display()),
            RecordChange::Replaced(record, old, new) => write!(
                f,
                "recorded {}, replacing a record of other results (weights sha256 {old} -> {new}; `git diff` shows what changed)",
                record.display()
            ),
            RecordChange::Same(record) => {
                write!(
                    f,
                    "recorded {} (the same results as its record; only timing.json can differ)",
                    record.display()
                )
            }
            RecordChange::Training(record, step) => match step {
                Some(step) => write!(
                    f,
                    "recorded {} (still training: its learning curve to step {step})",
                    record.display()
                ),
                None => write!(
                    f,
                    "recorded {} (still training: no point of its learning curve yet)",
                    record.display()
                ),
            },
            RecordChange::Stale(run) => write!(
                f,
                "not recorded: {} holds a run of an older configuration (retrain it with --force)",
                run.display()
            ),
            RecordChange::SharedRun(dir, row, run) => write!(
                f,
                "not recorded: {} is a run of {row} under its own name; {row} repeats {run}'s settings and is now {run}'s run, recorded as {run} (the folder can be removed)",
                dir.display()
            ),
            RecordChange::OtherCpu(run, record, was, now) => write!(
                f,
                "not recorded: {} was computed on another kind of CPU ({now}) than its record {} ({was}); a seed's rows start from its warm-ups and are compared only on one kind, so train the seed's rows on one kind, or remove the record to replace it",
                run.display(),
                record.display()
            ),
        }
    }
}
