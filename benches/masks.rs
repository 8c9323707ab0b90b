//! Family `masks` at the training shapes (batch 4, 64x224 and 192x640): two sources (four
//! channels with auto-masking), one-channel depth and sigma maps, three-channel motion.

use burn::tensor::{Distribution, Tensor};
use criterion::{BenchmarkId, Criterion, criterion_group};
use monodepth_repro::backend::default_device;
use monodepth_repro::ops::masks::*;

const SIZES: [(usize, usize); 2] = [(64, 224), (192, 640)];
const BATCH: usize = 4;
const SOURCES: usize = 2;

fn bench(c: &mut Criterion) {
    let device = default_device();
    let uniform = |shape: [usize; 4], lo: f64, hi: f64| {
        Tensor::<4>::random(shape, Distribution::Uniform(lo, hi), &device)
    };
    let mut group = c.benchmark_group("masks");
    for (h, w) in SIZES {
        let label = format!("{h}x{w}");
        let errors = uniform([BATCH, SOURCES, h, w], 0.0, 1.0);
        let identity = uniform([BATCH, SOURCES, h, w], 0.0, 1.0);
        let noise =
            Tensor::<4>::random([BATCH, SOURCES, h, w], Distribution::Normal(0.0, 1e-5), &device);
        let warped = uniform([BATCH, 1, h, w], 0.1, 80.0);
        let sampled = uniform([BATCH, 1, h, w], 0.1, 80.0);
        let valid = uniform([BATCH, 1, h, w], 0.0, 1.0).lower_elem(0.8);
        let map = uniform([BATCH, 1, h, w], 0.0, 1.0);
        let sigma = uniform([BATCH, 1, h, w], 0.1, 10.1);
        let motion = uniform([BATCH, 3, h, w], -1.0, 1.0);
        group.bench_function(BenchmarkId::new("min_reprojection", &label), |b| {
            b.iter(|| min_reprojection(errors.clone()))
        });
        group.bench_function(BenchmarkId::new("auto_mask", &label), |b| {
            b.iter(|| auto_mask(errors.clone(), identity.clone(), noise.clone()))
        });
        group.bench_function(BenchmarkId::new("depth_consistency_mask", &label), |b| {
            b.iter(|| depth_consistency_mask(warped.clone(), sampled.clone(), valid.clone()))
        });
        group.bench_function(BenchmarkId::new("uncertainty_loss", &label), |b| {
            b.iter(|| uncertainty_loss(map.clone(), sigma.clone()))
        });
        group.bench_function(BenchmarkId::new("sqrt_sparsity", &label), |b| {
            b.iter(|| sqrt_sparsity(motion.clone()))
        });
        for (name, boundary) in
            [("motion_smoothness", Boundary::Crop), ("motion_smoothness_wrap", Boundary::Wrap)]
        {
            group.bench_function(BenchmarkId::new(name, &label), |b| {
                b.iter(|| motion_smoothness(motion.clone(), boundary))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
