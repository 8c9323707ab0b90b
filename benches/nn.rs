//! Network benches (issue 5): inference per encoder + depth decoder at 192x640 (batch 1, the
//! paper's Table 3 FPS column), one training step (forward, backward, Adam) at the mini
//! training resolution 64x224 with batch 4, and the deformable convolution kernels.
//!
//! Run: `cargo bench --bench main -- nn/ --warm-up-time 1 --measurement-time 5 --sample-size 10`

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::module::deform_conv2d;
use burn::tensor::ops::DeformConvOptions;
use burn::tensor::{Device, Tensor, TensorData};
use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, BenchmarkId, Criterion, SamplingMode};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::nn::deform_kernel::deform_conv2d_shared_corners;
use monodepth_repro::nn::deformable::deform_conv2d_composed;
use monodepth_repro::nn::init::SeededInit;
use monodepth_repro::nn::{
    DepthDecoder, DepthDecoderConfig, DepthEncoder, DepthHead, EncoderKind, ResNetConfig,
};

/// Encoder + decoder as one module for the optimizer.
#[derive(Module, Debug)]
struct DepthNet {
    encoder: DepthEncoder,
    decoder: DepthDecoder,
}

impl DepthNet {
    fn new(kind: EncoderKind, device: &Device) -> Self {
        let encoder = kind.init(device).init_seeded(1, "bench/encoder");
        let decoder = DepthDecoderConfig::new(encoder.num_ch_enc(), DepthHead::Sigmoid)
            .init(device)
            .init_seeded(1, "bench/decoder");
        DepthNet { encoder, decoder }
    }

    /// Mean of the four disparity maps: a cheap loss touching every output.
    fn loss(&self, images: Tensor<4>) -> Tensor<1> {
        let features = self.encoder.forward(images).expect("valid bench input");
        let out = self.decoder.forward(&features).expect("valid features");
        out.depth.into_iter().map(|d| d.mean()).reduce(|a, b| a + b).expect("four scales")
    }
}

fn random(shape: [usize; 4], stream: &str, device: &Device) -> Tensor<4> {
    let n = shape.iter().product();
    Tensor::from_data(
        TensorData::new(uniform_vec(&mut rng(3, stream, 0), n, 0.0, 1.0), shape),
        device,
    )
}

fn selected(filter: &str) -> Vec<EncoderKind> {
    EncoderKind::ALL.into_iter().filter(|k| filter.is_empty() || k.name() == filter).collect()
}

/// Inference: one forward pass of encoder + decoder at 192x640, batch 1, no autodiff.
fn inference(c: &mut Criterion) {
    let device = default_device();
    let images = random([1, 3, 192, 640], "inference", &device);
    let mut group = c.benchmark_group("nn/inference_192x640_b1");
    seconds_per_iteration(&mut group);
    for kind in selected("") {
        let net = DepthNet::new(kind, &device);
        group.bench_function(BenchmarkId::from_parameter(kind.name()), |b| {
            b.iter(|| {
                let features = net.encoder.forward(images.clone()).unwrap();
                let out = net.decoder.forward(&features).unwrap();
                out.depth[0].clone().into_data()
            })
        });
    }
    group.finish();
}

/// Training step: forward, backward and Adam at 64x224, batch 4.
fn training_step(c: &mut Criterion) {
    let device = autodiff_device();
    let images = random([4, 3, 64, 224], "train", &device);
    let mut group = c.benchmark_group("nn/train_step_64x224_b4");
    seconds_per_iteration(&mut group);
    for kind in selected("") {
        let mut net = Some(DepthNet::new(kind, &device));
        let mut optim = AdamConfig::new().with_epsilon(1e-8).init();
        group.bench_function(BenchmarkId::from_parameter(kind.name()), |b| {
            b.iter(|| {
                let model = net.take().expect("model");
                let loss = model.loss(images.clone());
                let grads = GradientsParams::from_grads(loss.backward(), &model);
                net = Some(optim.step(1e-4, model, grads));
            })
        });
    }
    group.finish();
}

/// One deformable layer (64 -> 64 channels, 3x3, layer1 of ResNet-18 at 64x224, batch 1):
/// forward + backward with burn's kernel, the composed kernel, and an ordinary convolution.
fn deformable_layer(c: &mut Criterion) {
    let device = autodiff_device();
    let x = random([1, 64, 16, 56], "x", &device);
    let offset = random([1, 18, 16, 56], "offset", &device).sub_scalar(0.5).mul_scalar(2.0);
    let weight = random([64, 64, 3, 3], "w", &device).sub_scalar(0.5).mul_scalar(0.1);
    let mut group = c.benchmark_group("nn/deform_layer_64ch_16x56_fwd_bwd");
    for name in ["burn_deform_conv2d", "composed", "shared_corners", "plain_conv2d"] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let (x, o, w) = (
                    x.clone().require_grad(),
                    offset.clone().require_grad(),
                    weight.clone().require_grad(),
                );
                let y = match name {
                    "burn_deform_conv2d" => deform_conv2d(
                        x.clone(),
                        o,
                        w,
                        None,
                        None,
                        DeformConvOptions::new([1, 1], [1, 1], [1, 1], 1, 1),
                    ),
                    "composed" => {
                        deform_conv2d_composed(x.clone(), o, w, None, [1, 1], [1, 1], [1, 1])
                    }
                    "shared_corners" => {
                        deform_conv2d_shared_corners(x.clone(), o, w, [1, 1], [1, 1], [1, 1])
                    }
                    _ => burn::tensor::module::conv2d(
                        x.clone(),
                        w,
                        None,
                        burn::tensor::ops::ConvOptions::new([1, 1], [1, 1], [1, 1], 1),
                    ),
                };
                let grads = y.sum().backward();
                x.grad(&grads).expect("grad").into_data()
            })
        });
    }
    group.finish();
}

/// A DeResNet-18 training step with burn's deformable kernel (the reason for the composed
/// kernel): encoder only, 64x224, batch 4.
fn deresnet_burn_kernel_step(c: &mut Criterion) {
    let device = autodiff_device();
    let images = random([4, 3, 64, 224], "train", &device);
    let mut group = c.benchmark_group("nn/encoder_step_64x224_b4");
    seconds_per_iteration(&mut group);
    for (name, cfg) in [
        ("ResNet-18", ResNetConfig::resnet18()),
        (
            "DeResNet-18 shared corners",
            ResNetConfig::resnet18()
                .deformable(monodepth_repro::nn::DeformableKernel::SharedCorners),
        ),
        (
            "DeResNet-18 composed",
            ResNetConfig::resnet18().deformable(monodepth_repro::nn::DeformableKernel::Composed),
        ),
        (
            "DeResNet-18 burn",
            ResNetConfig::resnet18().deformable(monodepth_repro::nn::DeformableKernel::Burn),
        ),
    ] {
        let encoder = cfg.init(&device).init_seeded(1, "bench");
        group.bench_function(name, |b| {
            b.iter(|| {
                let features = encoder.forward(images.clone());
                let loss = features.into_iter().map(|f| f.mean()).reduce(|a, b| a + b).unwrap();
                GradientsParams::from_grads(loss.backward(), &encoder)
            })
        });
    }
    group.finish();
}

/// Steps of seconds each: ten flat samples (criterion's minimum) instead of a hundred
/// linearly growing ones, so the whole group runs in minutes.
fn seconds_per_iteration(group: &mut BenchmarkGroup<'_, WallTime>) {
    group.sample_size(10).sampling_mode(SamplingMode::Flat);
}

/// All network benches.
pub fn benches(c: &mut Criterion) {
    deformable_layer(c);
    deresnet_burn_kernel_step(c);
    inference(c);
    training_step(c);
}
