//! Family `metrics` and the evaluation protocol on one KITTI-sized image (375x1242 ground
//! truth, 192x640 prediction).

use criterion::{Criterion, criterion_group};
use monodepth_repro::determinism;
use monodepth_repro::eval::{EvalConfig, evaluate_image, resize_bilinear};
use monodepth_repro::host::HostTensor;
use monodepth_repro::ops::metrics::*;

fn bench(c: &mut Criterion) {
    let (h, w) = (375, 1242);
    let mut rng = determinism::rng(0, "bench/metrics", 0);
    let gt = determinism::uniform_vec(&mut rng, h * w, 0.0, 90.0);
    let pred_disp = determinism::uniform_vec(&mut rng, 192 * 640, 0.01, 10.0);
    let pred_depth: Vec<f32> = gt.iter().map(|g| g.max(1.0) * 1.1).collect();
    let valid: Vec<f32> = gt.iter().map(|g| g.max(1.0)).collect();
    let mut group = c.benchmark_group("metrics");
    group.bench_function("eval_mask/375x1242", |b| {
        b.iter(|| eval_mask(&gt, h, w, Crop::Garg, EVAL_MIN_DEPTH, EVAL_MAX_DEPTH))
    });
    group.bench_function("median_scaling/465750", |b| {
        b.iter(|| median_scaling(&valid, &pred_depth, EVAL_MIN_DEPTH, EVAL_MAX_DEPTH))
    });
    group.bench_function("depth_errors/465750", |b| b.iter(|| depth_errors(&valid, &pred_depth)));
    group.bench_function("resize_bilinear/192x640-to-375x1242", |b| {
        b.iter(|| resize_bilinear(&pred_disp, (192, 640), (h, w)))
    });
    let (pred, gt) = (
        HostTensor::new(vec![192, 640], pred_disp.clone()),
        HostTensor::new(vec![h, w], gt.clone()),
    );
    let config = EvalConfig::default();
    group.bench_function("evaluate_image/375x1242", |b| {
        b.iter(|| evaluate_image(&pred, &gt, &config, "bench").unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
