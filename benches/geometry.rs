//! Family `geometry` at the training shapes (batch 4, 3 channels, 64x224 and 192x640).

use burn::tensor::{Distribution, Tensor, TensorData};
use criterion::{BenchmarkId, Criterion, criterion_group};
use monodepth_repro::backend::default_device;
use monodepth_repro::ops::geometry::*;

fn bench(c: &mut Criterion) {
    let device = default_device();
    let b = 4;
    let mut group = c.benchmark_group("geometry");
    let axisangle = Tensor::<3>::random([b, 1, 3], Distribution::Uniform(-0.05, 0.05), &device);
    let translation = Tensor::<3>::random([b, 1, 3], Distribution::Uniform(-0.5, 0.5), &device);
    group.bench_function("rot_from_axisangle/b4", |bench| {
        bench.iter(|| rot_from_axisangle(axisangle.clone()))
    });
    group.bench_function("transformation_from_parameters/b4", |bench| {
        bench.iter(|| transformation_from_parameters(axisangle.clone(), translation.clone(), true))
    });
    let transform = transformation_from_parameters(axisangle, translation, false);
    for (h, w) in [(64, 224), (192, 640)] {
        let label = format!("{h}x{w}");
        let (k, inv) = kitti_intrinsics(w, h);
        let k = Tensor::<3>::from_data(TensorData::new(k.repeat(b), [b, 4, 4]), &device);
        let inv_k = Tensor::<3>::from_data(TensorData::new(inv.repeat(b), [b, 4, 4]), &device);
        let depth = Tensor::<4>::random([b, 1, h, w], Distribution::Uniform(1.0, 80.0), &device);
        let source = Tensor::<4>::random([b, 3, h, w], Distribution::Uniform(0.0, 1.0), &device);
        let motion = Tensor::<3>::random([b, 3, h * w], Distribution::Uniform(-0.1, 0.1), &device);
        let cam_points = backproject_depth(depth.clone(), inv_k.clone());
        let (grid, _) = project_3d(cam_points.clone(), k.clone(), transform.clone(), h, w);
        group.bench_function(BenchmarkId::new("backproject_depth", &label), |bench| {
            bench.iter(|| backproject_depth(depth.clone(), inv_k.clone()))
        });
        group.bench_function(BenchmarkId::new("transform_points", &label), |bench| {
            bench.iter(|| {
                transform_points(cam_points.clone(), transform.clone(), Some(motion.clone()))
            })
        });
        group.bench_function(BenchmarkId::new("project_3d", &label), |bench| {
            bench.iter(|| project_3d(cam_points.clone(), k.clone(), transform.clone(), h, w))
        });
        group.bench_function(BenchmarkId::new("bilinear_sample", &label), |bench| {
            bench.iter(|| {
                bilinear_sample(
                    source.clone(),
                    grid.clone(),
                    CornerAlignment::Aligned,
                    Padding::Border,
                )
            })
        });
        group.bench_function(BenchmarkId::new("inverse_warp", &label), |bench| {
            bench.iter(|| {
                inverse_warp(
                    source.clone(),
                    depth.clone(),
                    transform.clone(),
                    k.clone(),
                    inv_k.clone(),
                    CornerAlignment::Aligned,
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
