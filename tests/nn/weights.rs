//! Loading torchvision-style state dicts into the ResNet encoders.
//!
//! The fixtures are safetensors files written at test time in torchvision's layout
//! ([`crate::common::state_dict`]), for networks of reduced width.

use std::path::{Path, PathBuf};

use burn::tensor::Tensor;
use monodepth_repro::Error;
use monodepth_repro::backend::default_device;
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::nn::resnet::BlockKind;

use crate::common::state_dict::{Entry, torchvision_keys, write_safetensors};
use monodepth_repro::nn::weights::load_torchvision_resnet;
use monodepth_repro::nn::{DeformableKernel, ResNetConfig};

fn values(name: &str, count: usize) -> Vec<f32> {
    uniform_vec(&mut rng(11, name, 0), count, 0.1, 1.0)
}

fn fixture(name: &str, entries: &[Entry]) -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("nn-{name}.safetensors"));
    write_safetensors(&path, entries, &values);
    path
}

fn host(t: Tensor<4>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_into_vec::<f32>().unwrap()
}

fn host1(t: Tensor<1>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_into_vec::<f32>().unwrap()
}

#[test]
fn torchvision_basic_and_bottleneck_state_dicts_load_with_the_key_mapping() {
    let device = default_device();
    for (block, layers) in [(BlockKind::Basic, [2, 2, 2, 2]), (BlockKind::Bottleneck, [1, 2, 1, 1])]
    {
        let entries = torchvision_keys(block, layers, 4);
        let path = fixture(&format!("{block:?}"), &entries);
        let encoder = ResNetConfig::new(block, layers).with_base_width(4).init(&device);
        let (encoder, report) = load_torchvision_resnet(encoder, &path).expect("loads");
        // Every non-ignored key landed; fc and num_batches_tracked were ignored.
        let tensors = entries.iter().filter(|(n, _, int)| !int && !n.starts_with("fc.")).count();
        assert_eq!(report.applied.len(), tensors, "{block:?}");
        assert!(report.ignored.contains(&"fc.weight".to_string()));
        assert!(report.ignored.iter().any(|k| k.ends_with("bn1.num_batches_tracked")));
        assert!(report.kept.is_empty());
        assert_eq!(host(encoder.conv1.weight.val()), values("conv1.weight", 4 * 3 * 49));
        let block2 = &encoder.layer2[0];
        let down = block2.downsample.as_ref().expect("layer2.0 has a projection");
        let c = down.bn.gamma.val().dims()[0];
        assert_eq!(host1(down.bn.gamma.val()), values("layer2.0.downsample.1.weight", c));
        assert_eq!(host1(down.bn.beta.val()), values("layer2.0.downsample.1.bias", c));
        assert_eq!(host1(block2.bn1.running_var.value()), values("layer2.0.bn1.running_var", 8));
        assert_eq!(host1(block2.bn1.running_mean.value()), values("layer2.0.bn1.running_mean", 8));
    }
}

#[test]
fn multi_image_and_deformable_encoders_take_one_image_weights() {
    let device = default_device();
    let entries = torchvision_keys(BlockKind::Basic, [2, 2, 2, 2], 4);
    let path = fixture("multi", &entries);
    let cfg = ResNetConfig::resnet18().with_base_width(4);
    let (pose, _) =
        load_torchvision_resnet(cfg.clone().with_input_images(2).init(&device), &path).unwrap();
    let single = values("conv1.weight", 4 * 3 * 49);
    let loaded = host(pose.conv1.weight.val());
    assert_eq!(pose.conv1.weight.val().dims(), [4, 6, 7, 7]);
    // W'[o, 3j + c] = W[o, c] / 2
    for o in 0..4 {
        for j in 0..2 {
            for k in 0..3 * 49 {
                assert_eq!(loaded[o * 6 * 49 + j * 3 * 49 + k], single[o * 3 * 49 + k] / 2.0);
            }
        }
    }
    let deformable = cfg.deformable(DeformableKernel::Composed).init(&device);
    let (_, report) = load_torchvision_resnet(deformable, &path).unwrap();
    assert_eq!(report.kept.len(), 2 * 8 * 2, "two offset tensors per 3x3 conv, 16 convs");
    assert!(report.kept.iter().all(|k| k.contains("_offset.")));
}

fn load_error(entries: &[Entry], name: &str) -> String {
    let device = default_device();
    let path = fixture(name, entries);
    let encoder = ResNetConfig::resnet18().with_base_width(4).init(&device);
    match load_torchvision_resnet(encoder, &path) {
        Err(Error::Invalid { location, message }) => {
            assert!(location.contains(name), "location names the file: {location}");
            message
        }
        Err(other) => panic!("expected Error::Invalid, got {other}"),
        Ok(_) => panic!("{name}: expected an error"),
    }
}

#[test]
fn missing_unexpected_and_misshaped_keys_are_named() {
    let good = torchvision_keys(BlockKind::Basic, [2, 2, 2, 2], 4);
    let missing: Vec<Entry> =
        good.iter().filter(|e| e.0 != "layer3.1.bn2.running_var").cloned().collect();
    let message = load_error(&missing, "missing");
    assert!(message.contains("missing key layer3.1.bn2.running_var"), "{message}");

    let mut misshaped = good.clone();
    misshaped[0].1 = vec![4, 3, 5, 5];
    misshaped.push(("layer5.0.conv1.weight".to_string(), vec![1], false));
    let message = load_error(&misshaped, "misshaped");
    assert!(message.contains("conv1.weight"), "{message}");
    assert!(message.contains("unexpected key layer5.0.conv1.weight"), "{message}");

    // ResNet-50 weights into a ResNet-18: many problems, all listed.
    let wrong_depth = torchvision_keys(BlockKind::Bottleneck, [3, 4, 6, 3], 4);
    let message = load_error(&wrong_depth, "wrongdepth");
    assert!(message.contains("layer1.0.conv3.weight"), "{message}");

    let err = load_torchvision_resnet(
        ResNetConfig::resnet18().with_base_width(4).init(&default_device()),
        Path::new("no/such/file.safetensors"),
    )
    .unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err}");
}
