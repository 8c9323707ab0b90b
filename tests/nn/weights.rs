//! Loading torchvision-style state dicts into the ResNet encoders.
//!
//! The fixtures are safetensors files written here, at test time, with the key names and
//! shapes of torchvision's `ResNet.state_dict()` (restated below from torchvision's layout,
//! independently of our module), for networks of reduced width.

use std::path::{Path, PathBuf};

use burn::tensor::Tensor;
use monodepth_repro::Error;
use monodepth_repro::backend::default_device;
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::nn::resnet::BlockKind;
use monodepth_repro::nn::weights::load_torchvision_resnet;
use monodepth_repro::nn::{DeformableKernel, ResNetConfig};

/// One state-dict entry: name, shape, and whether it is torch's int64 `num_batches_tracked`.
type Entry = (String, Vec<usize>, bool);

fn bn_entries(prefix: &str, c: usize, out: &mut Vec<Entry>) {
    for leaf in ["weight", "bias", "running_mean", "running_var"] {
        out.push((format!("{prefix}.{leaf}"), vec![c], false));
    }
    out.push((format!("{prefix}.num_batches_tracked"), vec![], true));
}

/// torchvision `ResNet(block, layers, width_per_group=64)` state dict with base width `w`.
fn torchvision_keys(block: BlockKind, layers: [usize; 4], w: usize) -> Vec<Entry> {
    let mut out = vec![("conv1.weight".to_string(), vec![w, 3, 7, 7], false)];
    bn_entries("bn1", w, &mut out);
    let expansion = if block == BlockKind::Basic { 1 } else { 4 };
    let mut inplanes = w;
    for (s, &n) in layers.iter().enumerate() {
        let planes = w << s;
        for i in 0..n {
            let p = format!("layer{}.{i}", s + 1);
            let stride = if s > 0 && i == 0 { 2 } else { 1 };
            match block {
                BlockKind::Basic => {
                    out.push((format!("{p}.conv1.weight"), vec![planes, inplanes, 3, 3], false));
                    bn_entries(&format!("{p}.bn1"), planes, &mut out);
                    out.push((format!("{p}.conv2.weight"), vec![planes, planes, 3, 3], false));
                    bn_entries(&format!("{p}.bn2"), planes, &mut out);
                }
                BlockKind::Bottleneck => {
                    out.push((format!("{p}.conv1.weight"), vec![planes, inplanes, 1, 1], false));
                    bn_entries(&format!("{p}.bn1"), planes, &mut out);
                    out.push((format!("{p}.conv2.weight"), vec![planes, planes, 3, 3], false));
                    bn_entries(&format!("{p}.bn2"), planes, &mut out);
                    out.push((format!("{p}.conv3.weight"), vec![planes * 4, planes, 1, 1], false));
                    bn_entries(&format!("{p}.bn3"), planes * 4, &mut out);
                }
            }
            if stride != 1 || inplanes != planes * expansion {
                out.push((
                    format!("{p}.downsample.0.weight"),
                    vec![planes * expansion, inplanes, 1, 1],
                    false,
                ));
                bn_entries(&format!("{p}.downsample.1"), planes * expansion, &mut out);
            }
            inplanes = planes * expansion;
        }
    }
    out.push(("fc.weight".to_string(), vec![1000, inplanes], false));
    out.push(("fc.bias".to_string(), vec![1000], false));
    out
}

fn values(name: &str, count: usize) -> Vec<f32> {
    uniform_vec(&mut rng(11, name, 0), count, 0.1, 1.0)
}

/// Writes a safetensors file (8-byte little-endian header length, JSON header, raw data).
fn write_safetensors(path: &Path, entries: &[Entry]) {
    let mut header = serde_json::Map::new();
    let mut data = Vec::new();
    for (name, shape, is_int) in entries {
        let count: usize = shape.iter().product();
        let begin = data.len();
        if *is_int {
            data.extend_from_slice(&1000i64.to_le_bytes());
        } else {
            for v in values(name, count) {
                data.extend_from_slice(&v.to_le_bytes());
            }
        }
        header.insert(
            name.clone(),
            serde_json::json!({"dtype": if *is_int {"I64"} else {"F32"}, "shape": shape, "data_offsets": [begin, data.len()]}),
        );
    }
    let mut json = serde_json::to_string(&header).unwrap().into_bytes();
    while !json.len().is_multiple_of(8) {
        json.push(b' ');
    }
    let mut bytes = (json.len() as u64).to_le_bytes().to_vec();
    bytes.extend(json);
    bytes.extend(data);
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).unwrap();
    std::fs::rename(tmp, path).unwrap();
}

fn fixture(name: &str, entries: &[Entry]) -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("nn-{name}.safetensors"));
    write_safetensors(&path, entries);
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
