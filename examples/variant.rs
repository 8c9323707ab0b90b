//! Trains a mini row with one named change to its resolved configuration, into its own
//! folder: the experiments behind the findings (REPRODUCING.md, `docs/notes.md`) that test a
//! choice of `docs/differences.md` before it becomes the rows' configuration.
//!
//! ```text
//! cargo run --release --example variant -- ROW VARIANT
//! ```
//! VARIANT: `depth-clamp=MIN` (softplus or plain-disparity depth clamped to `[MIN, 100]`;
//! `depth-clamp=0.1` is the softplus rows' configuration before
//! DIFFERENCE(softplus-unclamped) dropped it) or
//! `no-depth-clamp` (plain disparity's sigmoid unclamped; softplus as configured). The run goes to
//! `runs/mini-variant-<VARIANT>/<ROW>/` with the usual outputs (metrics, checksums, loss
//! curve) and uses the row's shared pose warm-up from `runs/mini/warmup/` (trained when
//! missing); `--resume` is implied, so an interrupted variant continues.

use anyhow::{Context, Result, bail};
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::plan::{DepthRange, DepthRepresentation};
use monodepth_repro::train::prerequisites::prepare;
use monodepth_repro::train::rows::find_rows;
use monodepth_repro::train::run::{Checkpoints, RunOptions, RunStatus, run_row_in};
use monodepth_repro::train::{TrainConfig, TrainProfile};
use std::path::PathBuf;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [row, variant] = args.as_slice() else {
        bail!("usage: variant ROW depth-clamp=MIN|no-depth-clamp");
    };
    let row = find_rows(std::slice::from_ref(row))?.remove(0);
    let mut config = TrainConfig::resolve(&row, TrainProfile::Mini, DEFAULT_RUN_SEED)?;
    let max = 100.0;
    let clamp = match variant.split_once('=') {
        Some(("depth-clamp", min)) => {
            let min: f64 = min.parse().with_context(|| format!("MIN in {variant}"))?;
            if !(min > 0.0 && min < max) {
                bail!("expected 0 < MIN < {max}, found {min}");
            }
            Some(DepthRange { min, max })
        }
        None if variant == "no-depth-clamp" => None,
        _ => bail!("expected depth-clamp=MIN or no-depth-clamp, found {variant}"),
    };
    config.plan.representation = match config.plan.representation {
        DepthRepresentation::Disparity { .. } => DepthRepresentation::Disparity { clamp },
        DepthRepresentation::Softplus { .. } => DepthRepresentation::Softplus { clamp },
        DepthRepresentation::ScaledDisparity { .. } => bail!(
            "row {} uses scaled disparity, bounded by construction: no clamp to change",
            row.id
        ),
    };
    let runs_dir = PathBuf::from("runs");
    let dir = runs_dir.join(format!("mini-variant-{variant}")).join(&config.row);
    let options = RunOptions {
        data_dir: None,
        splits: None,
        runs_dir,
        resume: true,
        force: false,
        stop_after: None,
        progress: true,
        checkpoints: Checkpoints::Periodic,
        curve: monodepth_repro::train::LearningCurve::Off,
    };
    let start = prepare(&config, &options)?;
    match run_row_in(&config, &options, &dir, &start)? {
        RunStatus::Finished { dir, metrics, .. } => println!(
            "{} ({variant}): abs_rel {:.3} a1 {:.3} (constant depth {:.3}), scale ratio median {:.2}; {}",
            config.row,
            metrics.metrics.abs_rel,
            metrics.metrics.a1,
            metrics.constant_depth_baseline.abs_rel,
            metrics.ratio_median,
            dir.display()
        ),
        RunStatus::Stopped { steps } => println!("{}: stopped after {steps} steps", config.row),
    }
    Ok(())
}
