//! Training-step benches (issue 6): one full step (loss, backward, Adam) of M3 at the mini
//! resolution and batch for every Table 3 encoder, S2's step, and where an M3 step's time
//! goes. `benches/compare.sh` times S2's and M3's beside PyTorch's (`benches/torch_step.py`).
//!
//! Run: `cargo bench --bench main -- train/` (ten flat samples per row)

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};
use criterion::{BenchmarkId, Criterion, SamplingMode};
use monodepth_repro::backend::autodiff_device;
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::train::loss::step_loss;
use monodepth_repro::train::model::Model;
use monodepth_repro::train::rows::{find_rows, table_rows};
use monodepth_repro::train::step::StepFrames;
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn frames(config: &TrainConfig, device: &Device) -> StepFrames {
    let (w, h) = (config.resolution.0 as usize, config.resolution.1 as usize);
    let shape = [config.batch_size, 3, h, w];
    let image = |i: u64| {
        let n = shape.iter().product();
        let values = uniform_vec(&mut rng(5, "bench/train", i), n, 0.0, 1.0);
        Tensor::<4>::from_data(TensorData::new(values, shape), device)
    };
    let color: Vec<Tensor<4>> = (0..3).map(image).collect();
    StepFrames { color_aug: color.clone(), color }
}

fn config(id: &str) -> TrainConfig {
    let row = find_rows(&[id.to_string()]).expect("a paper row").remove(0);
    TrainConfig::resolve(&row, TrainProfile::Mini, 1).expect("a valid row")
}

/// One optimiser step of `config` at `step` (the motion map is on from the ramp's start).
/// The networks are built on the bench's first call, so a filter that skips this bench
/// skips building them too (Table 3's ten models with motion nets take most of a minute).
fn step_bench(c: &mut Criterion, group: &str, id: &str, config: &TrainConfig, step: u64) {
    let device = autodiff_device();
    let mut inputs: Option<StepFrames> = None;
    let mut model: Option<Model> = None;
    let mut optim = AdamConfig::new().with_epsilon(1e-8).init();
    let mut group = c.benchmark_group(group);
    group.sample_size(10).sampling_mode(SamplingMode::Flat);
    group.bench_function(BenchmarkId::from_parameter(id), |b| {
        let frames = inputs.get_or_insert_with(|| frames(config, &device)).clone();
        if model.is_none() {
            model = Some(Model::new(config, &device));
        }
        b.iter(|| {
            let m = model.take().expect("model");
            let loss = step_loss(&m, config, &frames, step).expect("valid input").total();
            let grads = GradientsParams::from_grads(loss.backward(), &m);
            model = Some(optim.step(1e-4, m, grads));
        })
    });
    group.finish();
}

/// M3's step for every Table 3 encoder, motion map on.
fn table3_steps(c: &mut Criterion) {
    for row in table_rows(3).expect("table 3") {
        let config = TrainConfig::resolve(&row, TrainProfile::Mini, 1).expect("a valid row");
        step_bench(c, "train/step_m3_224x64_b4", &row.id, &config, config.steps);
    }
}

/// Where an M3 step goes: the same step before the motion map starts, the networks' forward
/// passes alone, and the loss without backward.
fn m3_parts(c: &mut Criterion) {
    let config = config("M3");
    step_bench(c, "train/m3_parts_224x64_b4", "step_before_motion", &config, 0);
    let device = autodiff_device();
    let frames = frames(&config, &device);
    // Built on first use, so that a filter skipping these benches does not build it.
    let lazy = std::cell::OnceCell::new();
    let model = || lazy.get_or_init(|| Model::new(&config, &device));
    let mut group = c.benchmark_group("train/m3_parts_224x64_b4");
    group.sample_size(10).sampling_mode(SamplingMode::Flat);
    let three = Tensor::cat(frames.color_aug.clone(), 0);
    group.bench_function("depth_forward_3_frames", |b| {
        b.iter(|| model().depth(three.clone()).expect("valid").depth[0].clone().into_data())
    });
    group.bench_function("depth_forward_backward_3_frames", |b| {
        let model = model();
        b.iter(|| {
            let out = model.depth(three.clone()).expect("valid");
            let loss = out.depth.into_iter().map(|d| d.mean()).reduce(|a, b| a + b).expect("4");
            GradientsParams::from_grads(loss.backward(), model)
        })
    });
    group.bench_function("pose_forward_2_pairs", |b| {
        let model = model();
        b.iter(|| {
            let p = model.pose.forward(frames.color_aug[0].clone(), frames.color_aug[1].clone());
            let q = model.pose.forward(frames.color_aug[1].clone(), frames.color_aug[2].clone());
            (p.expect("valid").translation.into_data(), q.expect("valid").translation.into_data())
        })
    });
    let pair = Tensor::cat(vec![frames.color_aug[1].clone(), frames.color_aug[0].clone()], 0);
    let [b2, _, h, w] = pair.dims();
    let depth = Tensor::<4>::ones([b2, 1, h, w], &device);
    group.bench_function("motion_forward_2_pairs", |b| {
        let motion = model().motion.as_ref().expect("M3 has a motion net");
        b.iter(|| {
            motion
                .forward(pair.clone(), depth.clone(), pair.clone(), depth.clone())
                .expect("valid")
                .residual_translation
                .into_data()
        })
    });
    group.bench_function("loss_forward_motion_on", |b| {
        let model = model();
        b.iter(|| {
            step_loss(model, &config, &frames, config.steps).expect("valid").total().into_data()
        })
    });
    group.finish();
}

/// S2's step (monodepth2's configuration: scaled disparity, min reprojection, auto-mask) at
/// step 0: the row that `benches/torch_step.py --row S2` mirrors (`benches/compare.sh`).
fn s2_step(c: &mut Criterion) {
    let config = config("S2");
    step_bench(c, "train/step_s2_224x64_b4", "S2", &config, 0);
}

/// All training benches.
pub fn benches(c: &mut Criterion) {
    m3_parts(c);
    s2_step(c);
    table3_steps(c);
}
