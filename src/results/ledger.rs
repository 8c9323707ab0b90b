//! The time the recorded runs spent: per folder of records (a group, its other seeds, its
//! oracles, the warm-ups), summed from each finished run's `timing.json`. The campaign's wall
//! and CPU time is this table's total; time is not deterministic, so nothing here
//! is checksummed. Records of an older configuration (stale: their `config.json` is not what
//! their row resolves to now, or for a warm-up what a row's warm-up resolves to now) are
//! counted apart and their time is left out, so the sums are the time of the records the
//! report shows.

use std::path::Path;

use crate::error::Result;
use crate::record::{Expected, RunDir};
use crate::results::records::sorted_subdirs;

/// The time of the finished runs recorded in one folder of `results/`.
#[derive(Debug, Clone, PartialEq)]
pub struct FolderTime {
    /// The folder, relative to `results/` (`mini-500steps`, `mini/warmup`).
    pub folder: String,
    /// Finished runs (a `checksums.json`) of this code's configuration.
    pub finished: usize,
    /// Finished runs of an older configuration (or whose `config.json` is missing): counted,
    /// their time left out of every sum.
    pub older: usize,
    /// Of the finished runs, those whose whole time is recorded ([`Timing::spent`]).
    pub kept: usize,
    /// Their wall seconds, summed.
    pub wall_seconds: f64,
    /// Their CPU seconds, summed; `None` when one of them has none.
    pub cpu_seconds: Option<f64>,
    /// The invocations that trained them.
    pub invocations: u32,
    /// The other finished runs' wall seconds of their last invocation alone (training and
    /// evaluation; a lower bound of their time), summed; runs without `timing.json` add 0.
    pub last_invocation_seconds: f64,
}

/// The [`FolderTime`] of each folder in `folders` (relative to `results`) that holds a
/// finished run, in the order given.
///
/// # Errors
/// An unreadable folder, or a `timing.json` that does not parse.
pub fn collect(results: &Path, folders: &[String]) -> Result<Vec<FolderTime>> {
    let mut times = Vec::new();
    for folder in folders {
        let mut time = FolderTime {
            folder: folder.clone(),
            finished: 0,
            older: 0,
            kept: 0,
            wall_seconds: 0.0,
            cpu_seconds: Some(0.0),
            invocations: 0,
            last_invocation_seconds: 0.0,
        };
        for dir in sorted_subdirs(&results.join(folder))?.iter().map(RunDir::new) {
            if !dir.finished() {
                continue;
            }
            // A row's folder is judged as a row's, a warm-up's (under `warmup/`) as a warm-up's.
            if !dir.holds(Expected::Resolved)? {
                time.older += 1;
                continue;
            }
            time.finished += 1;
            let Some(timing) = dir.read_timing()? else {
                continue;
            };
            match timing.spent {
                Some(spent) => {
                    time.kept += 1;
                    time.wall_seconds += spent.wall_seconds;
                    time.cpu_seconds = time.cpu_seconds.zip(spent.cpu_seconds).map(|(a, b)| a + b);
                    time.invocations += spent.invocations;
                }
                None => time.last_invocation_seconds += timing.train_seconds + timing.eval_seconds,
            }
        }
        if time.finished + time.older > 0 {
            times.push(time);
        }
    }
    Ok(times)
}

/// The markdown table of `times`, with a total line when there are several; empty for none.
pub fn render(times: &[FolderTime]) -> String {
    if times.is_empty() {
        return String::new();
    }
    let hours = |s: f64| format!("{:.2}", s / 3600.0);
    let line = |name: &str, t: &FolderTime| {
        let (wall, cpu, invocations) = if t.kept == 0 {
            ("-".to_string(), "-".to_string(), "-".to_string())
        } else {
            (
                hours(t.wall_seconds),
                t.cpu_seconds.map(hours).unwrap_or_else(|| "not measured".to_string()),
                t.invocations.to_string(),
            )
        };
        let earlier = match t.finished - t.kept {
            0 => "-".to_string(),
            n => format!("{n}: {}", hours(t.last_invocation_seconds)),
        };
        let older = match t.older {
            0 => "-".to_string(),
            n => n.to_string(),
        };
        format!(
            "| {name} | {} | {} | {wall} | {cpu} | {invocations} | {earlier} | {older} |\n",
            t.finished, t.kept
        )
    };
    let mut out = String::from(
        "Time spent by the recorded runs (each finished run's `timing.json`: wall and CPU time, \
         user + system, of the steps it kept and its evaluation, summed over the invocations \
         that trained them; steps lost to an interruption and trained again count once). Runs \
         recorded before this was kept (2026-12-22) have only their last invocation's wall \
         time, a lower bound. Records of an older configuration (shown as stale, or not at \
         all) are counted in the last column and their time is left out:\n\n\
         | records | finished runs | with their whole time | wall h | CPU h | invocations | \
         without it: runs, wall h of the last invocation | older configuration: runs |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for t in times {
        out.push_str(&line(&format!("`{}`", t.folder), t));
    }
    if times.len() > 1 {
        let total = times.iter().skip(1).fold(times[0].clone(), |a, t| FolderTime {
            folder: String::new(),
            finished: a.finished + t.finished,
            older: a.older + t.older,
            kept: a.kept + t.kept,
            wall_seconds: a.wall_seconds + t.wall_seconds,
            cpu_seconds: a.cpu_seconds.zip(t.cpu_seconds).map(|(x, y)| x + y),
            invocations: a.invocations + t.invocations,
            last_invocation_seconds: a.last_invocation_seconds + t.last_invocation_seconds,
        });
        out.push_str(&line("all", &total));
    }
    out
}
