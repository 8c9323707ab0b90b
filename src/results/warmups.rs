//! The warm-ups of a profile in a report section: each finished warm-up
//! ([`crate::train::warmup`]) with its metrics, and the records of the section's groups that
//! started from it, read from those records' own `config.json`.

use std::path::Path;

use crate::error::Result;
use crate::record::{Expected, RunChecksums, RunDir, RunMetrics};
use crate::results::records::sorted_subdirs;
use crate::train::config::TrainConfig;
use crate::train::warmup_config::{warmup_config, warmup_dir};

/// A finished warm-up ([`crate::train::warmup`]) of the profile.
#[derive(Debug, Clone)]
pub struct WarmupResult {
    /// Its folder name under `results/<profile>/warmup/`
    /// (`<row>[-<encoder>]-<steps>steps-seed<seed>`).
    pub name: String,
    /// Its metrics.
    pub metrics: RunMetrics,
    /// Its checksums.
    pub checksums: RunChecksums,
    /// The records that started from it, per group (in the order of the groups given to
    /// [`with_starters`]): the group and its run folders, sorted. Empty until
    /// [`with_starters`] fills it.
    pub started: Vec<(String, Vec<String>)>,
}

/// The finished warm-ups in `results/<profile>/warmup/`, by folder name.
///
/// # Errors
/// A finished warm-up whose files do not parse, or an unreadable folder.
pub fn collect_warmups(results: &Path, profile: &str) -> Result<Vec<WarmupResult>> {
    sorted_subdirs(&results.join(profile).join(RunDir::WARMUPS))?
        .iter()
        .map(RunDir::new)
        .filter(RunDir::finished)
        .map(|dir| {
            Ok(WarmupResult {
                name: dir.name(),
                metrics: dir.read_metrics()?,
                checksums: dir.read_checksums()?,
                started: Vec::new(),
            })
        })
        .collect()
}

/// The folder name of the warm-up that the run configured by `config` starts from, if any
/// ([`warmup_config`], [`warmup_dir`]).
///
/// # Errors
/// If the configuration names an unknown warm-up row.
pub fn warmup_name(config: &TrainConfig) -> Result<Option<String>> {
    Ok(warmup_config(config)?.map(|warmup| {
        warmup_dir(Path::new(""), &warmup)
            .file_name()
            .expect("a warm-up folder has a name")
            .to_string_lossy()
            .into_owned()
    }))
}

/// `warmups` with [`WarmupResult::started`] filled from the finished records of
/// `results/<group>/` for each of `groups`: a record started from the warm-up that its
/// `config.json` resolves to. Stale, unfinished and diverged records are left out; a group
/// without a folder adds nothing.
///
/// # Errors
/// A finished record whose `config.json` does not parse, or an unreadable folder.
pub fn with_starters(
    mut warmups: Vec<WarmupResult>,
    results: &Path,
    groups: &[String],
) -> Result<Vec<WarmupResult>> {
    for group in groups {
        for dir in sorted_subdirs(&results.join(group))? {
            let run = RunDir::new(&dir);
            let finished = run.finished() && run.holds(Expected::Resolved)?;
            if run.name() == RunDir::WARMUPS || !finished {
                continue;
            }
            let config: TrainConfig = run.read_config()?;
            let Some(name) = warmup_name(&config)? else { continue };
            let Some(warmup) = warmups.iter_mut().find(|w| w.name == name) else { continue };
            let folder = dir.file_name().expect("a folder").to_string_lossy().into_owned();
            match warmup.started.iter_mut().find(|(g, _)| g == group) {
                Some((_, folders)) => folders.push(folder),
                None => warmup.started.push((group.clone(), vec![folder])),
            }
        }
    }
    Ok(warmups)
}

/// The warm-up table of a section (empty for no warm-ups): metrics, weights and the records
/// that started from each, as `group: row, row; group: row` ("none here" for none).
pub fn render_warmups(warmups: &[WarmupResult]) -> String {
    if warmups.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "\nWarm-ups (the runs whose pose nets and depth encoders the rows start from; \
         `results/<profile>/warmup/<name>/`), with the records of this section that started \
         from each:\n\n| warm-up | abs_rel | a1 | ratio med / std | steps | weights | started |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for w in warmups {
        let m = &w.metrics;
        let started = w
            .started
            .iter()
            .map(|(group, folders)| format!("`{group}`: {}", folders.join(", ")))
            .collect::<Vec<_>>()
            .join("; ");
        let started = if started.is_empty() { "none here".to_string() } else { started };
        out.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.3} / {:.3} | {} | `{}` | {} |\n",
            w.name,
            m.metrics.abs_rel,
            m.metrics.a1,
            m.ratio_median,
            m.ratio_std,
            m.steps,
            &w.checksums.weights[..12],
            started
        ));
    }
    out
}
