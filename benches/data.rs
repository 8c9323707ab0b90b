//! Family `data`: rendering one mini-profile frame, colour jitter and the area resize of one
//! 640x192 image.

use criterion::{Criterion, criterion_group};
use monodepth_repro::data::augment::{ColorJitter, JitterOp, apply_jitter};
use monodepth_repro::data::camera::exposure;
use monodepth_repro::data::image::RgbImage;
use monodepth_repro::data::profile::{DEFAULT_SEED, Profile};
use monodepth_repro::data::render::render_frame;
use monodepth_repro::data::resize::resize;
use monodepth_repro::data::scene::build_scene;

fn bench(c: &mut Criterion) {
    let spec = Profile::Mini.spec(DEFAULT_SEED, None).expect("the mini profile is valid");
    let seq = &spec.sequences[0];
    let scene = build_scene(spec.seed, seq);
    let mut group = c.benchmark_group("data");
    group.sample_size(20);
    group.bench_function("build_scene/mini-drive", |b| b.iter(|| build_scene(spec.seed, seq)));
    group.bench_function("render_frame/224x64+gt448x128", |b| {
        b.iter(|| render_frame(&scene, 50, spec.width, spec.height, exposure(spec.seed, seq, 50)))
    });
    let bytes: Vec<u8> = (0..3 * 640 * 192).map(|i| (i * 7 % 251) as u8).collect();
    let image = RgbImage::from_rgb8(640, 192, &bytes);
    let jitter = ColorJitter {
        brightness: 1.1,
        contrast: 0.9,
        saturation: 1.2,
        hue: 0.05,
        order: [JitterOp::Hue, JitterOp::Brightness, JitterOp::Saturation, JitterOp::Contrast],
    };
    group.bench_function("apply_jitter/640x192", |b| b.iter(|| apply_jitter(&image, &jitter)));
    group.bench_function("resize_area/640x192-to-416x128", |b| b.iter(|| resize(&image, 416, 128)));
    group.finish();
}

criterion_group!(benches, bench);
