//! A finished mini row's test metrics evaluated two ways: with the batch norms' running
//! statistics (how `reproduce` evaluates) and with each test batch's own statistics. A large
//! gap says the running statistics do not describe the trained network: the diagnosis behind
//! DIFFERENCE(efficientnet-bn-momentum-mini) (EfficientNet's batch norm momentum on the mini
//! profile, `docs/differences.md`).
//!
//! ```text
//! cargo run --release --example bn_statistics -- ROW
//! ```
//! Reads `runs/mini/<ROW>/checkpoint/model.bpk` (the final weights of a finished run) and
//! the row's default data directory. Prints abs_rel and a1 for both.

use anyhow::{Context, Result, anyhow};
use burn::module::Module;
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::data::split_files::SplitFiles;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::data::default_data_dir;
use monodepth_repro::train::evaluate::{predict, run_metrics, test_set};
use monodepth_repro::train::model::Model;
use monodepth_repro::train::rows::find_rows;
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn main() -> Result<()> {
    let row = std::env::args().nth(1).context("usage: bn_statistics ROW")?;
    let row = find_rows(std::slice::from_ref(&row))?.remove(0);
    let config = TrainConfig::resolve(&row, TrainProfile::Mini, DEFAULT_RUN_SEED)?;
    let test = test_set(
        &default_data_dir(&config),
        &SplitFiles::of_root(&default_data_dir(&config)),
        &config,
    )?;
    let device = autodiff_device();
    let path = format!("runs/mini/{}/checkpoint/model.bpk", config.row);
    let model = Model::new(&config, &device)
        .try_load_file(&path)
        .map_err(|e| anyhow!("loading {path} (a finished mini run of {}): {e}", config.row))?;
    // valid(): inference mode, running statistics; the autodiff model normalises each
    // test batch of `eval_batch_size` images with its own mean and variance.
    let running = predict(&model.valid(), &config, &test, &default_device())?;
    let batch = predict(&model, &config, &test, &device)?;
    for (name, predictions) in [("running statistics", running), ("batch statistics", batch)] {
        let m = run_metrics(&config, &test, &predictions)?;
        println!("{} {name}: abs_rel {:.4} a1 {:.3}", config.row, m.metrics.abs_rel, m.metrics.a1);
    }
    Ok(())
}
