//! One ResNet-18 layer's convolution forward and backward (issue 15): the kernel of
//! `nn::conv_kernel` and burn's `Conv2d`, beside the machine's sgemm rate, which this bench
//! measures and prints with the layer's rate.
//!
//! Run: `cargo bench --bench main -- nn/conv_layer`
//!
//! The layer is `layer1`'s 3x3 convolution at the mini resolution: `[4, 64, 16, 56]`, 64
//! output channels, padding 1 (the depth encoder's batch of four 224x64 images after the stem
//! and the max pool). Its forward pass is `2 B C_out C_in 9 H W` = 0.264 GFLOP; the backward
//! pass (weight and input gradients) twice that.

use std::time::Instant;

use burn::nn::PaddingConfig2d;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::tensor::{Tensor, TensorData};
use criterion::{Criterion, SamplingMode};
use monodepth_repro::backend::autodiff_device;
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::nn::conv_kernel::conv2d;

const SHAPE: [usize; 4] = [4, 64, 16, 56];

/// Forward and backward FLOPs of the layer (three products of the forward's size).
fn layer_flops() -> f64 {
    let [b, c, h, w] = SHAPE;
    3.0 * 2.0 * (b * c * c * 9 * h * w) as f64
}

/// The sgemm rate of gemm (the crate burn and the kernel use) on all threads: the best of
/// five 1024^3 products, in GFLOP/s.
fn sgemm_rate() -> f64 {
    let n = 1024;
    let a = uniform_vec(&mut rng(3, "bench/sgemm", 0), n * n, -1.0, 1.0);
    let b = uniform_vec(&mut rng(3, "bench/sgemm", 1), n * n, -1.0, 1.0);
    let mut dst = vec![0.0f32; n * n];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let started = Instant::now();
        // SAFETY: three n x n row-major buffers (row stride n, column stride 1).
        unsafe {
            gemm::gemm(
                n,
                n,
                n,
                dst.as_mut_ptr(),
                1,
                n as isize,
                false,
                a.as_ptr(),
                1,
                n as isize,
                b.as_ptr(),
                1,
                n as isize,
                0.0f32,
                1.0f32,
                false,
                false,
                false,
                gemm::Parallelism::Rayon(0),
            );
        }
        best = best.min(started.elapsed().as_secs_f64());
    }
    std::hint::black_box(&dst);
    2.0 * (n * n * n) as f64 / best / 1e9
}

fn step(conv: &Conv2d, x: &Tensor<4>, ours: bool) {
    let y = if ours { conv2d(conv, x.clone()) } else { conv.forward(x.clone()) };
    let grads = y.sum().backward();
    std::hint::black_box(conv.weight.val().grad(&grads));
}

/// The layer's rate in GFLOP/s: the best of five forward and backward passes.
fn layer_rate(conv: &Conv2d, x: &Tensor<4>, ours: bool) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let started = Instant::now();
        step(conv, x, ours);
        best = best.min(started.elapsed().as_secs_f64());
    }
    layer_flops() / best / 1e9
}

/// The layer bench and the printed rates.
pub fn benches(c: &mut Criterion) {
    let device = autodiff_device();
    let values = uniform_vec(&mut rng(3, "bench/conv", 0), SHAPE.iter().product(), -1.0, 1.0);
    let x = Tensor::<4>::from_data(TensorData::new(values, SHAPE), &device).require_grad();
    let conv = Conv2dConfig::new([64, 64], [3, 3])
        .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
        .with_bias(false)
        .init(&device);
    let mut group = c.benchmark_group("nn/conv_layer_64ch_16x56_b4_fwd_bwd");
    group.sample_size(20).sampling_mode(SamplingMode::Flat);
    group.bench_function("conv_kernel", |b| b.iter(|| step(&conv, &x, true)));
    group.bench_function("burn", |b| b.iter(|| step(&conv, &x, false)));
    group.finish();
    let sgemm = sgemm_rate();
    let (ours, burns) = (layer_rate(&conv, &x, true), layer_rate(&conv, &x, false));
    println!(
        "sgemm rate (gemm, 1024^3, {} threads): {sgemm:.1} GFLOP/s; layer forward+backward \
         ({:.3} GFLOP): conv_kernel {ours:.1} GFLOP/s = {:.0}% of sgemm, burn {burns:.1} \
         GFLOP/s = {:.0}%",
        rayon::current_num_threads(),
        layer_flops() / 1e9,
        100.0 * ours / sgemm,
        100.0 * burns / sgemm
    );
}
