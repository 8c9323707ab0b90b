//! Seeded initialisation: the same seed gives bit-identical parameters whatever burn's global
//! RNG holds, another seed does not, and the draws follow the reference distributions.

use monodepth_repro::backend::default_device;
use monodepth_repro::determinism::ChecksumManifest;
use monodepth_repro::nn::init::{SeededInit, parameter_checksums};
use monodepth_repro::nn::{
    BrightnessHead, DepthDecoderConfig, DepthHead, EncoderKind, PoseNetConfig, ResNetConfig,
};

fn build(seed: u64, burn_seed: u64) -> ChecksumManifest {
    let device = default_device();
    // burn's global RNG state must not matter (other tests draw from it concurrently).
    device.seed(burn_seed);
    let encoder = ResNetConfig::resnet18().init(&device).init_seeded(seed, "depth_encoder");
    let decoder = DepthDecoderConfig::new(encoder.num_ch_enc, DepthHead::Sigmoid)
        .init(&device)
        .init_seeded(seed, "depth_decoder");
    let mut manifest = parameter_checksums(&encoder);
    for (k, v) in parameter_checksums(&decoder).entries {
        manifest.insert(format!("decoder.{k}"), v);
    }
    manifest
}

#[test]
fn same_seed_same_parameters_whatever_the_backend_rng() {
    let _guard = super::rng_lock();
    let a = build(7, 1);
    let b = build(7, 2);
    assert!(a.entries.len() > 100, "every tensor is listed ({})", a.entries.len());
    assert_eq!(a, b);
    let differing = a.differences(&build(8, 1));
    // Everything random differs; batch norm (ones and zeros) does not.
    assert!(differing.iter().any(|k| k == "layer1.0.conv1.weight"));
    assert!(differing.iter().any(|k| k == "decoder.dispconv.0.bias"));
    assert!(!differing.iter().any(|k| k.ends_with("bn1.gamma")));
}

#[test]
fn seeded_draws_follow_the_reference_distributions() {
    let device = default_device();
    let encoder = ResNetConfig::resnet18().init(&device).init_seeded(3, "e");
    // torchvision: std = sqrt(2 / fan_out), fan_out = 512 * 3 * 3 for layer4 convs.
    let w = encoder.layer4[1].conv2.weight.val().flatten::<1>(0, 3);
    let std = w.clone().powi_scalar(2).mean().sqrt().into_scalar::<f32>();
    let expected = (2.0f32 / (512.0 * 9.0)).sqrt();
    assert!((std / expected - 1.0).abs() < 0.01, "std {std} vs {expected}");
    // PyTorch default: |w| <= 1 / sqrt(fan_in).
    let decoder = DepthDecoderConfig::new(encoder.num_ch_enc, DepthHead::Raw)
        .init(&device)
        .init_seeded(3, "d");
    let w = decoder.upconv_0[4].conv.weight.val().flatten::<1>(0, 3);
    let bound = 1.0 / ((512.0f32 * 9.0).sqrt());
    assert!(w.abs().max().into_scalar::<f32>() <= bound);
    // Zero-initialised parts stay zero: deformable offsets, brightness head.
    let de = EncoderKind::DeResNet18.init(&device).init_seeded(3, "de");
    let manifest = parameter_checksums(&de);
    let zero = parameter_checksums(&EncoderKind::DeResNet18.init(&device).init_seeded(4, "de"));
    assert_eq!(
        manifest.get("ResNet.layer2.0.conv1_offset.conv.weight"),
        zero.get("ResNet.layer2.0.conv1_offset.conv.weight")
    );
    let pose = PoseNetConfig::new(BrightnessHead::Affine).init(&device).init_seeded(3, "pose");
    let b = pose.decoder.brightness.as_ref().unwrap().weight.val().abs().max().into_scalar::<f32>();
    assert_eq!(b, 0.0);
}
