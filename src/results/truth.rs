//! The parts of the report that go beyond the paper's metrics: where each row's
//! depth lies against its representation's bounds (`diagnostics.json`) and the learning
//! curves (`curve.csv`), read from the records in `results/<group>/<row>/`.

use std::path::Path;

use crate::diagnostics::RegionErrors;
use crate::error::Result;
use crate::ops::metrics::DepthErrors;
use crate::record::{CurvePoint, Expected, RunDiagnostics, RunDir, RunGroup, RunMetrics, RunState};
use crate::results::rows::RowResult;
use crate::train::config::TrainingSignal;

/// The diagnostics of every finished row that has them, in table order, each under its table
/// row's id (M1's are those of L2's record, [`crate::experiment::TableRow::run_id`]).
///
/// # Errors
/// A `diagnostics.json` that cannot be read or parsed (named).
pub fn collect_diagnostics(
    results_dir: &Path,
    group: &str,
    results: &[RowResult],
) -> Result<Vec<RunDiagnostics>> {
    let mut out = Vec::new();
    for r in results.iter().filter(|r| r.run.is_some()) {
        let run = RunDir::new(results_dir.join(group).join(r.row.run_id()));
        if let Some(mut diagnostics) = run.read_diagnostics()? {
            diagnostics.row = r.row.id.clone();
            out.push(diagnostics);
        }
    }
    Ok(out)
}

/// The learning curve of every run whose record has one (finished or still training), in
/// table order; a record of an older configuration (stale) is left out. A run that several
/// rows share ([`crate::experiment::TableRow::run_id`]: Table 3's ResNet-18 is M3's run) is
/// one curve, labelled with each of its rows (`M3 = ResNet-18`), not one copy per row.
///
/// # Errors
/// A `curve.csv` that cannot be read or parsed (named with its line).
pub fn collect_curves(
    results_dir: &Path,
    group: &str,
    results: &[RowResult],
) -> Result<Vec<(String, Vec<CurvePoint>)>> {
    let mut out: Vec<(String, String, Vec<CurvePoint>)> = Vec::new();
    // A record of an older configuration is not shown: its curve is of other settings, and
    // beside the current curves it would read as one of them.
    for r in results.iter().filter(|r| !r.stale) {
        let run = r.row.run_id();
        if let Some((_, label, _)) = out.iter_mut().find(|(id, _, _)| id == run) {
            *label = format!("{label} = {}", r.row.id);
            continue;
        }
        let dir = RunDir::new(results_dir.join(group).join(run));
        if dir.curve().is_file() {
            out.push((run.to_string(), r.row.id.clone(), dir.read_curve()?));
        }
    }
    Ok(out.into_iter().map(|(_, label, points)| (label, points)).collect())
}

/// The markdown table of where each row's test depth lies against its bounds (empty when
/// no row has diagnostics).
pub fn render_saturation(diagnostics: &[RunDiagnostics]) -> String {
    if diagnostics.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "Depth against the representation's bounds (test predictions, raw network units; \
         `at bound`: share of pixels within 5% of a bound; issue 17 asks that no row's median \
         lie within 2x of its floor):\n\n| row | floor | ceiling | median depth | median / floor | at bound |\n|---|---|---|---|---|---|\n",
    );
    let bound = |b: Option<f32>| b.map_or_else(|| "none".to_string(), |v| format!("{v}"));
    for d in diagnostics {
        let s = &d.saturation;
        let over = s.median_over_floor.map_or_else(|| "-".to_string(), |r| format!("{r:.2}"));
        let flag = if s.median_over_floor.is_some_and(|r| r < 2.0) { " (within 2x)" } else { "" };
        out.push_str(&format!(
            "| {} | {} | {} | {:.3} | {over}{flag} | {:.1}% |\n",
            d.row,
            bound(d.bounds.floor),
            bound(d.bounds.ceiling),
            s.median_depth,
            100.0 * s.bound_share
        ));
    }
    out
}

/// The markdown table of the truth diagnostics (empty when no row has them): abs_rel on
/// moving objects against static pixels and near true depth edges against the rest.
pub fn render_regions(diagnostics: &[RunDiagnostics]) -> String {
    let with: Vec<_> = diagnostics.iter().filter_map(|d| Some((&d.row, d.regions?))).collect();
    if with.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "Truth diagnostics (test pixels pooled over images, each image median-scaled as scored): \
         abs_rel on moving objects vs static pixels, within one pixel of a true depth edge \
         (ratio > 1.1, where occlusions happen) vs elsewhere, on the images whose frame triplet \
         has an exposure change vs the others, and on the images where the camera stands still \
         (it moves < 1 mm from t-1 to t+1) vs the others; pixel counts in brackets (`-`: none, \
         or a run recorded before that diagnostic):\n\n\
         | row | moving | static | at depth edges | elsewhere | exposure change | none | camera still | camera moving |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    let cell = |e: Option<DepthErrors>, n: usize| {
        e.map_or_else(|| format!("- ({n})"), |e| format!("{:.3} ({n})", e.abs_rel))
    };
    let pair = |r: Option<RegionErrors>| match r {
        Some(r) => {
            format!("{} | {}", cell(r.inside, r.inside_pixels), cell(r.outside, r.outside_pixels))
        }
        None => "- | -".to_string(),
    };
    for (row, r) in with {
        out.push_str(&format!(
            "| {row} | {} | {} | {} | {} | {} | {} |\n",
            cell(r.moving.inside, r.moving.inside_pixels),
            cell(r.moving.outside, r.moving.outside_pixels),
            cell(r.depth_edges.inside, r.depth_edges.inside_pixels),
            cell(r.depth_edges.outside, r.depth_edges.outside_pixels),
            pair(r.exposure_change),
            pair(r.camera_still)
        ));
    }
    out
}

/// The markdown table of the learning curves (empty when there are none): per row, each
/// evaluation on the validation split.
pub fn render_curves(curves: &[(String, Vec<CurvePoint>)]) -> String {
    if curves.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "Learning curves (validation split, evaluated while training; `results/<group>/<row>/curve.csv`):\n\n| row | step | abs_rel | a1 | rmse | const abs_rel | ratio med | median depth | at bound |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for (row, points) in curves {
        for p in points {
            out.push_str(&format!(
                "| {row} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.3} | {:.1}% |\n",
                p.step,
                p.abs_rel,
                p.a1,
                p.rmse,
                p.baseline_abs_rel,
                p.ratio_median,
                p.median_depth,
                100.0 * p.bound_share
            ));
        }
    }
    out
}

/// A finished oracle run recorded beside a group.
#[derive(Debug, Clone, PartialEq)]
pub struct OracleRun {
    /// Which oracle.
    pub signal: TrainingSignal,
    /// Its row.
    pub row: String,
    /// Its metrics.
    pub metrics: RunMetrics,
    /// Its diagnostics (they hold the layout prior too), when recorded.
    pub diagnostics: Option<RunDiagnostics>,
    /// Its `config.json` is not what its row, profile and choices resolve to now (a run of an
    /// older configuration): listed, but not used as a reference.
    pub stale: bool,
}

/// The oracle runs recorded beside a group: `results/<group>-exact-poses/<row>/` and
/// `results/<group>-supervised/<row>/` that finished, in signal then folder order, each
/// marked stale when it is of an older configuration.
///
/// # Errors
/// A `group` that is not a group's folder name, or a finished oracle run whose
/// `metrics.json` or `diagnostics.json` does not parse.
pub fn collect_oracles(results_dir: &Path, group: &str) -> Result<Vec<OracleRun>> {
    let group: RunGroup = group.parse()?;
    let mut out = Vec::new();
    for signal in [TrainingSignal::ExactPoses, TrainingSignal::SupervisedDepth] {
        let dir = results_dir.join(group.with_signal(signal).to_string());
        for run in crate::results::records::sorted_subdirs(&dir)? {
            let run = RunDir::new(run);
            if !run.finished() {
                continue;
            }
            let stale = run.state(Expected::Resolved)? == RunState::Stale;
            let metrics = run.read_metrics()?;
            let diagnostics = run.read_diagnostics()?;
            out.push(OracleRun { signal, row: metrics.row.clone(), metrics, diagnostics, stale });
        }
    }
    Ok(out)
}

/// The exact-pose oracles of other run seeds that a group's section shows when it has none
/// of its own: `own` unchanged when it holds a current exact-pose oracle, else `own` followed
/// by the current exact-pose oracles of `others` (the oracles of the other seeds' groups, in
/// seed order). The test images are the same for every run seed (the dataset seed is fixed),
/// so such an oracle is a reference point on this section's images; [`render_references`]
/// names its seed. Supervised oracles are never borrowed: the gap each row closes is
/// measured to its own seed's.
///
/// DIFFERENCE(exact-pose-oracle-other-seed): the main section's seed has no exact-pose oracle
/// of its own; another seed's stands in, labelled.
pub fn with_borrowed_exact_poses(own: Vec<OracleRun>, others: Vec<OracleRun>) -> Vec<OracleRun> {
    if own.iter().any(is_current_exact_poses) {
        return own;
    }
    own.into_iter().chain(others.into_iter().filter(is_current_exact_poses)).collect()
}

/// The record folders of the oracles in `oracles` that another run seed than `own_seed`
/// trained (those a section borrows): `group_of(seed)` and the oracle's folder suffix, in
/// order, each once.
pub fn borrowed_oracle_groups(
    oracles: &[OracleRun],
    own_seed: u64,
    group_of: impl Fn(u64) -> RunGroup,
) -> Vec<String> {
    let mut folders: Vec<String> = Vec::new();
    for o in oracles.iter().filter(|o| o.metrics.seed != own_seed) {
        let folder = group_of(o.metrics.seed).with_signal(o.signal).to_string();
        if !folders.contains(&folder) {
            folders.push(folder);
        }
    }
    folders
}

/// An exact-pose oracle of the current configuration.
fn is_current_exact_poses(o: &OracleRun) -> bool {
    o.signal == TrainingSignal::ExactPoses && !o.stale
}

/// The supervised oracle the gap is measured to: M3's when recorded, else the first (of the
/// current configuration: stale runs are never a reference).
pub fn gap_reference(oracles: &[OracleRun]) -> Option<&RunMetrics> {
    let supervised =
        || oracles.iter().filter(|o| o.signal == TrainingSignal::SupervisedDepth && !o.stale);
    supervised().find(|o| o.row == "M3").or_else(|| supervised().next()).map(|o| &o.metrics)
}

/// The share of the gap from the constant-depth baseline to the supervised oracle that a
/// row's abs_rel closes: `(constant - row) / (constant - oracle)`; `None` when the oracle
/// is no better than the constant (there is no gap to close).
pub fn gap_closed(constant: f32, row: f32, oracle: f32) -> Option<f32> {
    let gap = constant - oracle;
    (gap > 0.0).then(|| (constant - row) / gap)
}

/// The markdown of the reference points (empty without any): the constant baseline, the
/// layout prior, the oracles, and per finished row the share of the constant-to-supervised
/// gap it closes.
pub fn render_references(
    results: &[RowResult],
    diagnostics: &[RunDiagnostics],
    oracles: &[OracleRun],
) -> String {
    let Some((constant, _, _)) = results.iter().find_map(|r| r.run.as_ref()) else {
        return String::new();
    };
    let seed = constant.seed;
    let constant = constant.constant_depth_baseline;
    let mut out = String::from(
        "Reference points on the same test images (abs_rel and a1):\n\n| reference | abs_rel | a1 |\n|---|---|---|\n",
    );
    let line =
        |name: &str, e: &DepthErrors| format!("| {name} | {:.3} | {:.3} |\n", e.abs_rel, e.a1);
    out.push_str(&line("constant depth", &constant));
    let current = || oracles.iter().filter(|o| !o.stale);
    let layout = diagnostics.iter().chain(current().filter_map(|o| o.diagnostics.as_ref()));
    if let Some(d) = layout.into_iter().next() {
        out.push_str(&line(
            "layout prior (per-pixel mean of the training ground truth)",
            &d.layout_prior,
        ));
    }
    for OracleRun { signal, row, metrics: m, stale, .. } in oracles {
        let what = match signal {
            TrainingSignal::ExactPoses => "exact-pose oracle",
            TrainingSignal::SupervisedDepth => "supervised oracle",
            TrainingSignal::SelfSupervised => continue,
        };
        if *stale {
            out.push_str(&format!(
                "| {what} ({row}): stale, run with an older configuration, not shown | | |\n"
            ));
        } else if m.seed != seed {
            out.push_str(&line(
                &format!(
                    "{what} ({row}, {} steps, run seed {}: not this section's)",
                    m.steps, m.seed
                ),
                &m.metrics,
            ));
        } else {
            out.push_str(&line(&format!("{what} ({row}, {} steps)", m.steps), &m.metrics));
        }
    }
    if let Some(other) =
        oracles.iter().find(|o| is_current_exact_poses(o) && o.metrics.seed != seed)
    {
        out.push_str(&format!(
            "\nThe exact-pose oracle of run seed {} stands in for this section's own (run seed {seed}), which is not recorded: the test images are the same (the dataset seed is fixed), but its initialisation, warm-up and batch order are its seed's, so compare it with that seed's rows for a paired view.\n",
            other.metrics.seed
        ));
    }
    match gap_reference(oracles) {
        None => out.push_str(
            "\nNo supervised oracle of this configuration is recorded yet (`reproduce M3 \
             --reference supervised`), so the share of the constant-to-oracle gap that each \
             row closes is not shown.\n",
        ),
        Some(oracle) => {
            out.push_str(&format!(
                "\nShare of the gap from the constant baseline ({:.3}) to the supervised oracle ({}, {:.3}) that each row's abs_rel closes:\n\n| row | abs_rel | gap closed |\n|---|---|---|\n",
                constant.abs_rel, oracle.row, oracle.metrics.abs_rel
            ));
            for r in results {
                if let Some((m, _, _)) = &r.run {
                    let closed =
                        gap_closed(constant.abs_rel, m.metrics.abs_rel, oracle.metrics.abs_rel)
                            .map_or_else(|| "-".to_string(), |g| format!("{:.0}%", 100.0 * g));
                    out.push_str(&format!(
                        "| {} | {:.3} | {closed} |\n",
                        r.row.id, m.metrics.abs_rel
                    ));
                }
            }
        }
    }
    out
}
