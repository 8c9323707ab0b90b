//! `.pth` files written by real PyTorch (`fixtures/weights/`, made by its
//! `make_fixtures.py`): torchvision's ResNet-18 layout in the zip and the legacy format and
//! efficientnet_pytorch's EfficientNet-B0 layout, at reduced width. Loaded into our encoders,
//! they must give the features PyTorch computed from the same weights on the same input
//! (`features.json`).
//!
//! Tolerance: every sampled value within `1e-5 * (1 + |torch|)`, and each map's sum within
//! `1e-6` of its absolute sum. Both sides compute in float32 with different summation orders;
//! measured on 2026-12-18 (AMD EPYC, flex; torch 2.15 CPU): largest sample error 4.1e-7
//! (ResNet-18), 6.0e-8 (EfficientNet-B0); largest sum error 4.0e-8 (printed by each test).

use std::path::{Path, PathBuf};

use burn::tensor::{Tensor, TensorData};
use monodepth_repro::Error;
use monodepth_repro::backend::default_device;
use monodepth_repro::nn::weights::{load_efficientnet_pytorch, load_torchvision_resnet};
use monodepth_repro::nn::{EfficientNetConfig, ResNetConfig};
use serde::Deserialize;

#[derive(Deserialize)]
struct Feature {
    name: String,
    shape: Vec<usize>,
    sum: f64,
    abs_sum: f64,
    sample_stride: usize,
    sample: Vec<f64>,
}

#[derive(Deserialize)]
struct Features {
    models: std::collections::BTreeMap<String, Vec<Feature>>,
}

fn weights_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/weights")
}

fn reference(model: &str) -> Vec<Feature> {
    let text = std::fs::read_to_string(weights_dir().join("features.json")).unwrap();
    let mut features: Features = serde_json::from_str(&text).unwrap();
    features.models.remove(model).unwrap_or_else(|| panic!("{model} in features.json"))
}

/// `x[b, c, h, w] = 0.5 + 0.4 sin(0.37 h + 0.23 w + 1.1 c + 0.7 b)`, computed in f64 and cast,
/// as the script does; shape `[2, 3, 64, 96]`.
fn input() -> Tensor<4> {
    let (b, c, h, w) = (2, 3, 64, 96);
    let mut data = Vec::with_capacity(b * c * h * w);
    for bi in 0..b {
        for ci in 0..c {
            for hi in 0..h {
                for wi in 0..w {
                    let v = 0.5
                        + 0.4
                            * (0.37 * hi as f64
                                + 0.23 * wi as f64
                                + 1.1 * ci as f64
                                + 0.7 * bi as f64)
                                .sin();
                    data.push(v as f32);
                }
            }
        }
    }
    Tensor::from_data(TensorData::new(data, [b, c, h, w]), &default_device())
}

/// Compares our feature maps with PyTorch's and prints the largest errors.
fn compare(model: &str, ours: Vec<Tensor<4>>) {
    let expected = reference(model);
    assert_eq!(ours.len(), expected.len(), "{model}: number of feature maps");
    let mut worst = 0.0f64;
    let mut worst_sum = 0.0f64;
    for (map, reference) in ours.into_iter().zip(&expected) {
        let what = format!("{model} {}", reference.name);
        assert_eq!(map.dims().to_vec(), reference.shape, "{what}: shape");
        let values = map.into_data().convert::<f32>().try_to_vec::<f32>().unwrap();
        let sum: f64 = values.iter().map(|&v| v as f64).sum();
        worst_sum = worst_sum.max((sum - reference.sum).abs() / reference.abs_sum);
        assert!(
            (sum - reference.sum).abs() <= 1e-6 * reference.abs_sum,
            "{what}: sum {sum} vs PyTorch's {} (abs sum {})",
            reference.sum,
            reference.abs_sum
        );
        for (k, &torch) in reference.sample.iter().enumerate() {
            let index = k * reference.sample_stride;
            let diff = (values[index] as f64 - torch).abs() / (1.0 + torch.abs());
            worst = worst.max(diff);
            assert!(
                diff <= 1e-5,
                "{what}: value {index} is {} where PyTorch has {torch}",
                values[index]
            );
        }
    }
    eprintln!("{model}: largest sample error {worst:.2e}, largest sum error {worst_sum:.2e}");
}

#[test]
fn torchvision_resnet18_pth_in_zip_and_legacy_format_gives_pytorchs_features() {
    for file in ["resnet18_w4.pth", "resnet18_w4_legacy.pth"] {
        let encoder = ResNetConfig::resnet18().with_base_width(4).init(&default_device());
        let (encoder, report) = load_torchvision_resnet(encoder, &weights_dir().join(file))
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(report.ignored.contains(&"fc.weight".to_string()), "{file}: fc ignored");
        assert!(report.kept.is_empty(), "{file}");
        compare("resnet18_w4", encoder.forward(input()));
    }
}

#[test]
fn a_two_image_encoder_built_from_the_pth_gives_pytorchs_features() {
    let encoder =
        ResNetConfig::resnet18().with_base_width(4).with_input_images(2).init(&default_device());
    let (encoder, _) =
        load_torchvision_resnet(encoder, &weights_dir().join("resnet18_w4.pth")).unwrap();
    let x = input();
    let pair = Tensor::cat(vec![x.clone(), x.flip([3])], 1);
    compare("resnet18_w4_two_images", encoder.forward(pair));
}

#[test]
fn efficientnet_pytorch_pth_gives_pytorchs_features() {
    let config = EfficientNetConfig { width: 0.25, ..EfficientNetConfig::b0() };
    let encoder = config.init(&default_device());
    let (encoder, report) =
        load_efficientnet_pytorch(encoder, &weights_dir().join("efficientnet_b0_w025.pth"))
            .unwrap_or_else(|e| panic!("{e}"));
    assert!(report.ignored.contains(&"fc.weight".to_string()), "{:?}", report.ignored);
    compare("efficientnet_b0_w025", encoder.forward(input()));
}

#[test]
fn a_pth_of_another_network_is_refused_naming_the_file_and_the_keys() {
    // ResNet-18 weights into an EfficientNet, and width-4 weights into a full-width ResNet.
    let config = EfficientNetConfig { width: 0.25, ..EfficientNetConfig::b0() };
    let path = weights_dir().join("resnet18_w4.pth");
    let message = match load_efficientnet_pytorch(config.init(&default_device()), &path) {
        Err(Error::Invalid { location, message }) => {
            assert!(location.ends_with("resnet18_w4.pth"), "{location}");
            message
        }
        other => panic!("expected Error::Invalid, got {:?}", other.map(|_| ())),
    };
    // Counted by kind, the first of each listed (ResNet-18 w4: 122 keys, 20 ignored).
    assert!(message.contains("305 missing key(s), 96 unexpected key(s), 4 mis-shaped key(s)"));
    assert!(message.contains("missing key blocks.0.depthwise_conv.weight"), "{message}");
    assert!(message.contains("unexpected key layer1.0.conv1.weight"), "{message}");
    assert!(message.contains("mis-shaped key bn1.gamma: expected shape [320], found [4]"));
    let full = ResNetConfig::resnet18().init(&default_device());
    let message = match load_torchvision_resnet(full, &path) {
        Err(Error::Invalid { message, .. }) => message,
        other => panic!("expected Error::Invalid, got {:?}", other.map(|_| ())),
    };
    assert!(
        message.contains("conv1.weight: expected shape [64, 3, 7, 7], found [4, 3, 7, 7]"),
        "{message}"
    );
}

#[test]
fn at_the_papers_widths_exactly_the_repeated_blocks_of_each_stage_skip() {
    // efficientnet_pytorch skips only in a stage's repeated blocks (nn::efficientnet's
    // StagePosition); at full width no first block keeps its channel count, so the rule
    // "stride 1 and equal channels" gives the same networks.
    for config in [
        EfficientNetConfig::b0(),
        EfficientNetConfig::b1(),
        EfficientNetConfig::b2(),
        EfficientNetConfig::b4(),
    ] {
        let encoder = config.clone().init(&default_device());
        let skips = encoder.blocks.iter().filter(|b| b.identity_skip).count();
        let repeats: usize = config.stage_repeats().iter().map(|r| r - 1).sum();
        assert_eq!(skips, repeats, "{}", config.name);
    }
}
