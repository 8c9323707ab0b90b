//! Trains a row on the mini profile with ground truth in place of one network (the oracle
//! of `train::oracle`), evaluating every few steps: the diagnostic of `docs/notes.md`
//! ("Before the warm-up") behind the findings of REPRODUCING.md.
//!
//! ```text
//! cargo run --release --example oracle_training -- ROW STEPS poses|depth|none [SCALE] [EVERY]
//! ```
//! `poses`: the pose net's transforms are replaced by the true ones (translation x SCALE);
//! `depth`: the depth net's target depth by the true depth (x SCALE); `none`: plain training
//! (the same loop as `reproduce`, without checkpoints). Every network starts from its seed:
//! the mini profile's pose warm-up (`train::warmup`) is deliberately not used, since this is
//! the diagnostic of learning from scratch. SCALE defaults to 0.01 (the range of
//! the networks' outputs: monodepth2's depth 0.1-100 and 0.01-scaled pose), EVERY to 50.
//! Prints the loss terms, the test metrics every EVERY steps and the pose net's translation
//! for the batch's first sample. Data: `data/mini-224x64-seed2021`, generated when missing.

use anyhow::{Context, Result, bail};
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::data::layout::split_path;
use monodepth_repro::data::loader::{
    AugmentMode, FrameSet, ImageFormat, KittiDataset, LoaderOptions, epoch_batches,
};
use monodepth_repro::data::split_files::SplitFiles;
use monodepth_repro::host::HostTensor;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::data::prepare_data;
use monodepth_repro::train::evaluate::{predict, run_metrics, test_set};
use monodepth_repro::train::loss::{LossInputs, loss};
use monodepth_repro::train::model::Model;
use monodepth_repro::train::oracle::{GroundTruth, OracleParts};
use monodepth_repro::train::rows::find_rows;
use monodepth_repro::train::step::{Oracle, StepFrames, forward};
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [row, steps, parts, rest @ ..] = args.as_slice() else {
        bail!("usage: oracle_training ROW STEPS poses|depth|none [SCALE] [EVERY]");
    };
    let parts = match parts.as_str() {
        "poses" => Some(OracleParts::Poses),
        "depth" => Some(OracleParts::Depth),
        "none" => None,
        other => bail!("expected poses, depth or none, found {other}"),
    };
    let steps: u64 = steps.parse().context("STEPS")?;
    let scale: f64 = rest.first().map_or(Ok(0.01), |s| s.parse()).context("SCALE")?;
    let every: u64 = rest.get(1).map_or(Ok(50), |s| s.parse()).context("EVERY")?;
    let row = find_rows(std::slice::from_ref(row))?.remove(0);
    let config =
        TrainConfig::resolve(&row, TrainProfile::Mini, DEFAULT_RUN_SEED)?.with_steps(steps);
    let root = prepare_data(&config, None, true)?;
    let (width, height) = config.resolution;
    let options =
        LoaderOptions { width, height, frames: FrameSet::Triplet, images: ImageFormat::Png };
    let train = KittiDataset::open(&root, &split_path(&root, "train"), options)?;
    let test = test_set(&root, &SplitFiles::of_root(&root), &config)?;
    let truth = GroundTruth::open(&root)?;
    let device = autodiff_device();
    let o = config.optimizer;
    let mut optim = AdamConfig::new()
        .with_beta_1(o.betas.0)
        .with_beta_2(o.betas.1)
        .with_epsilon(o.epsilon)
        .init();
    let mut model = Model::new(&config, &device);
    let per_epoch = (train.len() / config.batch_size) as u64;
    for step in 0..steps {
        let epoch = step / per_epoch;
        let batches = epoch_batches(config.seed, epoch, train.len(), config.batch_size);
        let indices = &batches[(step % per_epoch) as usize];
        let batch = train.batch(indices, config.seed, epoch, AugmentMode::Train, &device)?;
        let oracle = match parts {
            Some(parts) => truth.oracle(&train, &batch, parts, scale, &device)?,
            None => Oracle::default(),
        };
        let frames = StepFrames { color: batch.color.clone(), color_aug: batch.color_aug.clone() };
        let outputs = forward(&model, &config.plan, &frames, step, &oracle)?;
        let inputs = LossInputs::for_step(&config.plan, &frames, config.seed, step);
        let terms = loss(&config.plan, &outputs, &frames, &inputs, step)?;
        if step % 10 == 0 {
            let values: Vec<String> = terms
                .named()
                .iter()
                .map(|(n, t)| format!("{n} {:.4e}", t.clone().into_scalar::<f32>()))
                .collect();
            let pose =
                model.pose.forward(frames.color_aug[1].clone(), frames.color_aug[2].clone())?;
            let t = HostTensor::from_tensor(pose.translation);
            println!(
                "step {step}: {} | pose net t(0->+1) [{:+.4} {:+.4} {:+.4}] flip {}",
                values.join(", "),
                t.data[0],
                t.data[1],
                t.data[2],
                batch.samples[0].augmentation.flip
            );
        }
        let grads = GradientsParams::from_grads(terms.total().backward(), &model);
        model = optim.step(config.optimizer.learning_rate_at(step), model, grads);
        if (step + 1) % every == 0 || step + 1 == steps {
            let predictions = predict(&model.valid(), &config, &test, &default_device())?;
            let m = run_metrics(&config, &test, &predictions)?;
            println!(
                "eval after {} steps: abs_rel {:.3} a1 {:.3} (constant depth {:.3}), scale ratio median {:.2} std {:.3}",
                step + 1,
                m.metrics.abs_rel,
                m.metrics.a1,
                m.constant_depth_baseline.abs_rel,
                m.ratio_median,
                m.ratio_std
            );
        }
    }
    Ok(())
}
