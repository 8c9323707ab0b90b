//! Family `photometric` at the training shapes (batch 4, 3 channels, 64x224 and 192x640).

use burn::tensor::{Distribution, Tensor};
use criterion::{BenchmarkId, Criterion, criterion_group};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::ops::photometric::*;
use monodepth_repro::ops::photometric_kernel::photometric_error_fused;

const SIZES: [[usize; 2]; 2] = [[64, 224], [192, 640]];

fn bench(c: &mut Criterion) {
    let device = default_device();
    let mut group = c.benchmark_group("photometric");
    group.sample_size(10);
    for [h, w] in SIZES {
        let label = format!("{h}x{w}");
        let image = || Tensor::<4>::random([4, 3, h, w], Distribution::Uniform(0.0, 1.0), &device);
        let map =
            |lo, hi| Tensor::<4>::random([4, 1, h, w], Distribution::Uniform(lo, hi), &device);
        let (x, y) = (image(), image());
        let (weight, disp) = (map(0.0, 1.0), map(0.01, 10.0));
        let (warped, sampled) = (map(1.0, 80.0), map(1.0, 80.0));
        let valid = map(0.0, 1.0).greater_elem(0.2).float();
        let a = Tensor::<4>::random([4, 1, 1, 1], Distribution::Uniform(0.9, 1.1), &device);
        let b = Tensor::<4>::random([4, 1, 1, 1], Distribution::Uniform(-0.1, 0.1), &device);
        group.bench_function(BenchmarkId::new("ssim_loss", &label), |bench| {
            bench.iter(|| ssim_loss(x.clone(), y.clone()))
        });
        group.bench_function(BenchmarkId::new("photometric_error", &label), |bench| {
            bench.iter(|| photometric_error(x.clone(), y.clone(), PhotometricMix::default()))
        });
        group.bench_function(BenchmarkId::new("brightness_affine", &label), |bench| {
            bench.iter(|| brightness_affine(x.clone(), a.clone(), b.clone()))
        });
        group.bench_function(BenchmarkId::new("weighted_ssim", &label), |bench| {
            bench.iter(|| {
                weighted_ssim(
                    x.clone(),
                    y.clone(),
                    weight.clone(),
                    WEIGHTED_SSIM_C2,
                    WEIGHT_EPSILON,
                )
            })
        });
        group.bench_function(BenchmarkId::new("depth_error_weight", &label), |bench| {
            bench.iter(|| depth_error_weight(warped.clone(), sampled.clone(), valid.clone()))
        });
        group.bench_function(BenchmarkId::new("mean_normalize", &label), |bench| {
            bench.iter(|| mean_normalize(disp.clone()))
        });
        group.bench_function(BenchmarkId::new("edge_aware_smoothness", &label), |bench| {
            bench.iter(|| edge_aware_smoothness(disp.clone(), x.clone()))
        });
    }
    group.finish();
    forward_backward(c);
}

/// A photometric error function.
type Kernel = fn(Tensor<4>, Tensor<4>, PhotometricMix) -> Tensor<4>;

/// The composed and the fused photometric error, forward and backward on autodiff (the
/// warped image tracked, the target not, as in training), at the S2 step's image size.
fn forward_backward(c: &mut Criterion) {
    let device = autodiff_device();
    let mut group = c.benchmark_group("photometric_backward");
    group.sample_size(10);
    let shape = [4, 3, 64, 224];
    let image = || Tensor::<4>::random(shape, Distribution::Uniform(0.0, 1.0), &device);
    let (pred, target) = (image(), image());
    let kernels: [(&str, Kernel); 2] =
        [("composed", photometric_error), ("fused", photometric_error_fused)];
    for (name, kernel) in kernels {
        group.bench_function(BenchmarkId::new(name, "64x224"), |bench| {
            bench.iter(|| {
                let pred = pred.clone().detach().require_grad();
                let out = kernel(pred.clone(), target.clone(), PhotometricMix::default());
                let grads = out.sum().backward();
                pred.grad(&grads).expect("a gradient")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
