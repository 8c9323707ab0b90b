//! Output shapes of every encoder at 64x64, 64x224 and 192x640 (batch 1), the decoder on
//! top, and the input-size errors.

use burn::tensor::Tensor;
use monodepth_repro::Error;
use monodepth_repro::backend::default_device;
use monodepth_repro::nn::{DepthDecoderConfig, DepthHead, EncoderKind};

const SIZES: [[usize; 2]; 3] = [[64, 64], [64, 224], [192, 640]];

fn encoder_shapes(kind: EncoderKind) {
    let device = default_device();
    let encoder = kind.init(&device);
    let channels = encoder.num_ch_enc();
    let decoder = DepthDecoderConfig::new(channels, DepthHead::Sigmoid).init(&device);
    for [h, w] in SIZES {
        let images = Tensor::<4>::full([1, 3, h, w], 0.5, &device);
        let features = encoder.forward(images).expect("valid input");
        let dims: Vec<[usize; 4]> = features.iter().map(|f| f.dims()).collect();
        let expected: Vec<[usize; 4]> =
            (0..5).map(|i| [1, channels[i], h >> (i + 1), w >> (i + 1)]).collect();
        assert_eq!(dims, expected, "{} at {h}x{w}", kind.name());
        if h == 64 {
            // The decoder's shapes (the big size is covered by the benches).
            let out = decoder.forward(&features).expect("valid features");
            let dims: Vec<[usize; 4]> = out.depth.iter().map(|d| d.dims()).collect();
            let expected: Vec<[usize; 4]> = (0..4).map(|s| [1, 1, h >> s, w >> s]).collect();
            assert_eq!(dims, expected, "decoder on {} at {h}x{w}", kind.name());
        }
    }
}

macro_rules! shape_tests {
    ($($name:ident => $kind:expr),* $(,)?) => {
        $(#[test] fn $name() { encoder_shapes($kind); })*
    };
}

shape_tests! {
    resnet18_shapes => EncoderKind::ResNet18,
    resnet50_shapes => EncoderKind::ResNet50,
    resnet101_shapes => EncoderKind::ResNet101,
    deresnet18_shapes => EncoderKind::DeResNet18,
    deresnet50_shapes => EncoderKind::DeResNet50,
    deresnet101_shapes => EncoderKind::DeResNet101,
    efficientnet_b0_shapes => EncoderKind::EfficientNetB0,
    efficientnet_b1_shapes => EncoderKind::EfficientNetB1,
    efficientnet_b2_shapes => EncoderKind::EfficientNetB2,
    efficientnet_b4_shapes => EncoderKind::EfficientNetB4,
}

#[test]
fn input_not_multiple_of_32_is_an_error_naming_the_size() {
    let device = default_device();
    let encoder = EncoderKind::ResNet18.init(&device);
    for (h, w) in [(65, 64), (64, 200), (0, 64)] {
        let images = Tensor::<4>::zeros([1, 3, h, w], &device);
        match encoder.forward(images) {
            Err(Error::Invalid { message, .. }) => {
                assert!(message.contains(&format!("{h}x{w}")), "{message}");
                assert!(message.contains("multiples of 32"), "{message}");
            }
            other => panic!("{h}x{w}: expected Error::Invalid, got {:?}", other.map(|f| f.len())),
        }
    }
    let wrong_channels = Tensor::<4>::zeros([1, 4, 64, 64], &device);
    let err = encoder.forward(wrong_channels).expect_err("4 channels");
    assert!(err.to_string().contains("expected 3 channels"), "{err}");
}

#[test]
fn decoder_rejects_mismatched_features() {
    let device = default_device();
    let decoder = DepthDecoderConfig::new([64, 64, 128, 256, 512], DepthHead::Raw).init(&device);
    let features: Vec<Tensor<4>> = [64, 64, 128, 256, 512]
        .iter()
        .enumerate()
        .map(|(i, &c)| Tensor::zeros([1, c, 32 >> i, 32 >> i], &device))
        .collect();
    // f4 is 2x2 here: valid. Drop to four maps, change a channel count, break the doubling.
    assert!(decoder.forward(&features).is_ok());
    assert!(decoder.forward(&features[..4]).unwrap_err().to_string().contains("5 feature maps"));
    let mut wrong = features.clone();
    wrong[2] = Tensor::zeros([1, 100, 8, 8], &device);
    assert!(decoder.forward(&wrong).unwrap_err().to_string().contains("f2: expected 128 channels"));
    let mut wrong = features;
    wrong[4] = Tensor::zeros([1, 512, 1, 1], &device);
    assert!(decoder.forward(&wrong).unwrap_err().to_string().contains("twice the size"));
}
