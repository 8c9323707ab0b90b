//! Replays a run from its latest checkpoint, step by step, and prints what the divergence
//! guard does not: each step's loss terms, the range of the target depth and of the
//! smoothness term's disparity at every scale, the motion map's, the gradient's largest entry
//! and every parameter whose gradient is not finite (the first such step ends the replay).
//! The steps are the run's own (same batches, augmentation and tie noise: all of them are
//! functions of the seed and the step), so a diverged run diverges again at its step.
//! Self-supervised runs (with the exact poses too); a supervised oracle's loss is not this.
//!
//! `cargo run --release --example replay -- RUN_DIR [STEPS]`
//! (RUN_DIR: a folder of `runs/` with `config.json` and a checkpoint; STEPS: at most this
//! many steps, 20 unless given; a finished run's last checkpoint gives the forward of its
//! last step's batch, with no step).

use std::path::PathBuf;

use anyhow::Context;
use burn::module::{Module, ModuleVisitor, Param, ParamId};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;
use monodepth_repro::data::split_files::SplitFiles;
use monodepth_repro::record::RunDir;
use monodepth_repro::train::TrainConfig;
use monodepth_repro::train::batches::{step_frames, triplets};
use monodepth_repro::train::checkpoint;
use monodepth_repro::train::config::TrainingSignal;
use monodepth_repro::train::data::prepare_data;
use monodepth_repro::train::loss::{LossInputs, loss};
use monodepth_repro::train::run::adam;
use monodepth_repro::train::step::forward;
use monodepth_repro::train::supervision::Supervision;

/// min, max and the number of non-finite entries.
fn range<const D: usize>(t: &Tensor<D>) -> (f32, f32, usize) {
    let values = t.to_data().try_to_vec::<f32>().expect("f32 tensor");
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) =
        finite.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    (lo, hi, values.iter().filter(|v| !v.is_finite()).count())
}

/// Per parameter (module path): its gradient's largest |entry| and non-finite entries.
struct GradScan<'a> {
    grads: &'a GradientsParams,
    path: Vec<String>,
    rows: Vec<(String, f32, usize)>,
}

impl GradScan<'_> {
    fn scan<const D: usize>(&mut self, id: ParamId) {
        if let Some(g) = self.grads.get::<D>(id) {
            let (lo, hi, bad) = range(&g);
            self.rows.push((self.path.join("."), lo.abs().max(hi.abs()), bad));
        }
    }
}

impl ModuleVisitor for GradScan<'_> {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }
    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.scan::<D>(param.id);
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = PathBuf::from(args.first().context("usage: replay RUN_DIR [STEPS]")?);
    let steps: u64 = args.get(1).map_or(Ok(20), |s| s.parse()).context("STEPS: a number")?;
    let config_path = RunDir::new(&dir).config();
    let bytes = std::fs::read(&config_path)
        .with_context(|| format!("reading {}", config_path.display()))?;
    let config: TrainConfig = serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: expected a run's config.json", config_path.display()))?;
    if config.signal == TrainingSignal::SupervisedDepth {
        anyhow::bail!(
            "{}: row {} trains on the true depth; replay computes the self-supervised loss",
            config_path.display(),
            config.row
        );
    }
    let root = prepare_data(&config, None, false)?;
    let train = triplets(&config, &root, &SplitFiles::of_root(&root).train)?;
    let supervision = Supervision::open(&config, &root)?;
    let device = config.device.device()?.autodiff();
    let ckpt = checkpoint::latest(&dir)
        .with_context(|| format!("{}: no checkpoint to replay from", dir.display()))?;
    let (mut model, mut optim, state) = checkpoint::load(&ckpt, &config, adam(&config), &device)?;
    // A finished run: the forward of its last step's batch with its final weights, no step.
    let finished = state.next_step == config.steps;
    let first = if finished { config.steps - 1 } else { state.next_step };
    let end = if finished { config.steps } else { (first + steps).min(config.steps) };
    println!(
        "{}: from step {} of {} ({})",
        config.row,
        state.next_step,
        config.steps,
        ckpt.display()
    );
    if finished {
        println!("finished: the forward of step {first}'s batch with the final weights");
    }
    for step in first..end {
        let (frames, oracle) = step_frames(&train, &supervision, &config, step, &device)?;
        let outputs = forward(&model, &config.plan, &frames, step, &oracle)?;
        let inputs = LossInputs::for_step(&config.plan, &frames, config.seed, step);
        let terms = loss(&config.plan, &outputs, &frames, &inputs, step)?.named();
        let values: Vec<String> = terms
            .iter()
            .map(|(name, t)| format!("{name} {:.6e}", t.clone().into_scalar::<f32>()))
            .collect();
        println!("step {step}: {}", values.join(", "));
        for (s, scale) in outputs.scales.iter().enumerate() {
            let depth = scale.depth[1].as_ref().expect("the target's depth");
            let (dlo, dhi, dbad) = range(depth);
            let (plo, phi, pbad) = range(&scale.disparity);
            println!(
                "  scale {s}: depth [{dlo:.4e}, {dhi:.4e}] ({dbad} non-finite), smoothness disparity [{plo:.4e}, {phi:.4e}] ({pbad} non-finite)"
            );
        }
        if let Some(motion) = &outputs.motion {
            let (lo, hi, bad) = range(motion);
            println!("  motion map [{lo:.4e}, {hi:.4e}] ({bad} non-finite)");
        }
        let total = terms.iter().map(|(_, t)| t.clone()).reduce(|a, b| a + b).expect("a term");
        if !total.clone().into_scalar::<f32>().is_finite() {
            println!("  the loss is not finite: the run diverges here");
            break;
        }
        if finished {
            break;
        }
        let grads = GradientsParams::from_grads(total.backward(), &model);
        let mut scan = GradScan { grads: &grads, path: Vec::new(), rows: Vec::new() };
        model.visit(&mut scan);
        let bad: Vec<_> = scan.rows.iter().filter(|(_, _, n)| *n > 0).collect();
        let mut largest = scan.rows.clone();
        largest.sort_by(|a, b| b.1.total_cmp(&a.1));
        let top: Vec<String> =
            largest.iter().take(3).map(|(p, m, _)| format!("{p} {m:.3e}")).collect();
        println!("  largest |gradient|: {}", top.join(", "));
        if !bad.is_empty() {
            println!("  {} of {} gradient tensors are not finite:", bad.len(), scan.rows.len());
            for (path, _, n) in bad.iter().take(20) {
                println!("    {path}: {n} entries");
            }
            // Which terms' backward alone overflows (the same forward again, one term each:
            // a backward frees the graph it ran).
            for (i, (name, _)) in terms.iter().enumerate() {
                let outputs = forward(&model, &config.plan, &frames, step, &oracle)?;
                let fresh = loss(&config.plan, &outputs, &frames, &inputs, step)?.named();
                let grads = GradientsParams::from_grads(fresh[i].1.backward(), &model);
                let mut scan = GradScan { grads: &grads, path: Vec::new(), rows: Vec::new() };
                model.visit(&mut scan);
                let bad = scan.rows.iter().filter(|(_, _, n)| *n > 0).count();
                println!(
                    "  {name} alone: {bad} of {} gradient tensors not finite",
                    scan.rows.len()
                );
            }
            break;
        }
        model = optim.step(config.optimizer.learning_rate_at(step), model, grads);
    }
    Ok(())
}
