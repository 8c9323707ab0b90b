//! Family `depth_repr` at the training shapes (batch 4, one channel, 64x224 and 192x640).

use burn::tensor::{Distribution, Tensor};
use criterion::{BenchmarkId, Criterion, criterion_group};
use monodepth_repro::backend::default_device;
use monodepth_repro::ops::depth_repr::*;

const SHAPES: [[usize; 4]; 2] = [[4, 1, 64, 224], [4, 1, 192, 640]];

fn bench(c: &mut Criterion) {
    let device = default_device();
    let mut group = c.benchmark_group("depth_repr");
    for shape in SHAPES {
        let label = format!("{}x{}", shape[2], shape[3]);
        let sigmoid = Tensor::<4>::random(shape, Distribution::Uniform(0.0, 1.0), &device);
        let x = Tensor::<4>::random(shape, Distribution::Uniform(-10.0, 10.0), &device);
        let depth = Tensor::<4>::random(shape, Distribution::Uniform(1.0, 80.0), &device);
        group.bench_function(BenchmarkId::new("scaled_disparity_to_depth", &label), |b| {
            b.iter(|| scaled_disparity_to_depth(sigmoid.clone(), 0.1, 100.0))
        });
        group.bench_function(BenchmarkId::new("disparity_to_depth", &label), |b| {
            b.iter(|| disparity_to_depth(depth.clone()))
        });
        group.bench_function(BenchmarkId::new("softplus_depth", &label), |b| {
            b.iter(|| softplus_depth(x.clone()))
        });
        group.bench_function(BenchmarkId::new("depth_variance_loss", &label), |b| {
            b.iter(|| depth_variance_loss(depth.clone()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
