//! Runs one row's mini training step in a loop, for a sampling profiler (`perf record`):
//! the networks are built once, then `STEPS` steps of random frames (as the criterion bench
//! `train/step_*` does), so the profile is the step's and not the setup's.
//!
//! `cargo run --release --example step_profile -- S2 10 [STEP]`
//! (STEP: the optimiser step the loss sees; M3's motion map is on from its ramp's start).

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Tensor, TensorData};
use monodepth_repro::backend::autodiff_device;
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::train::loss::step_loss;
use monodepth_repro::train::model::Model;
use monodepth_repro::train::rows::find_rows;
use monodepth_repro::train::step::StepFrames;
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let id = args.first().map_or("S2", String::as_str);
    let steps: usize = args.get(1).map_or(Ok(10), |s| s.parse())?;
    let row = find_rows(&[id.to_string()])?.remove(0);
    let config = TrainConfig::resolve(&row, TrainProfile::Mini, 1)?;
    let step: u64 = args.get(2).map_or(Ok(0), |s| s.parse())?;
    let device = autodiff_device();
    let (w, h) = (config.resolution.0 as usize, config.resolution.1 as usize);
    let shape = [config.batch_size, 3, h, w];
    let color: Vec<Tensor<4>> = (0..3)
        .map(|i| {
            let values =
                uniform_vec(&mut rng(5, "bench/train", i), shape.iter().product(), 0.0, 1.0);
            Tensor::<4>::from_data(TensorData::new(values, shape), &device)
        })
        .collect();
    let frames = StepFrames { color_aug: color.clone(), color };
    let mut model = Model::new(&config, &device);
    let mut optim = AdamConfig::new().with_epsilon(1e-8).init();
    eprintln!("{id}: networks built; {steps} steps at step {step}");
    for i in 0..steps {
        let started = std::time::Instant::now();
        let loss = step_loss(&model, &config, &frames, step)?.total();
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        let before_adam = std::time::Instant::now();
        model = optim.step(1e-4, model, grads);
        eprintln!(
            "step {i}: {:.3} s (adam {:.3} s)",
            started.elapsed().as_secs_f64(),
            before_adam.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
