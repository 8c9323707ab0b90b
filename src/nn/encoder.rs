//! The ten depth encoders of the paper's Table 1 behind one enum, and the input-size check
//! every network runs before computing.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::nn::deformable::DeformableKernel;
use crate::nn::efficientnet::{EfficientNetConfig, EfficientNetEncoder};
use crate::nn::resnet::{ResNetConfig, ResNetEncoder};

/// Input height and width must be multiples of this (five stride-2 stages, and the decoder's
/// skip connections need exact doubling).
pub const INPUT_MULTIPLE: usize = 32;

/// Checks an image batch's shape before any computation.
///
/// # Errors
/// [`Error::Invalid`] naming `what` when the tensor does not have `channels` channels or when
/// its height or width is zero or not a multiple of 32.
pub fn check_input_size(what: &str, dims: [usize; 4], channels: usize) -> Result<()> {
    let [batch, c, h, w] = dims;
    if batch == 0 {
        return Err(Error::invalid(what, "expected a non-empty batch, found batch size 0"));
    }
    if c != channels {
        return Err(Error::invalid(
            what,
            format!("expected {channels} channels, found shape [{batch}, {c}, {h}, {w}]"),
        ));
    }
    if h == 0 || w == 0 || h % INPUT_MULTIPLE != 0 || w % INPUT_MULTIPLE != 0 {
        return Err(Error::invalid(
            what,
            format!(
                "expected height and width to be positive multiples of {INPUT_MULTIPLE} \
                 (the decoder's skip connections need it), found {h}x{w}; \
                 nearest valid sizes: {}x{}",
                round_to_multiple(h),
                round_to_multiple(w)
            ),
        ));
    }
    Ok(())
}

fn round_to_multiple(x: usize) -> usize {
    (x.div_ceil(INPUT_MULTIPLE)).max(1) * INPUT_MULTIPLE
}

/// The ten encoder variants of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum EncoderKind {
    /// ResNet-18.
    ResNet18,
    /// ResNet-50.
    ResNet50,
    /// ResNet-101.
    ResNet101,
    /// Deformable ResNet-18.
    DeResNet18,
    /// Deformable ResNet-50.
    DeResNet50,
    /// Deformable ResNet-101.
    DeResNet101,
    /// EfficientNet-B0.
    EfficientNetB0,
    /// EfficientNet-B1.
    EfficientNetB1,
    /// EfficientNet-B2.
    EfficientNetB2,
    /// EfficientNet-B4.
    EfficientNetB4,
}

/// How to build one encoder variant.
#[derive(Debug, Clone, PartialEq)]
pub enum EncoderConfig {
    /// A (deformable) ResNet.
    ResNet(ResNetConfig),
    /// An EfficientNet.
    EfficientNet(EfficientNetConfig),
}

impl EncoderKind {
    /// All ten, in the paper's Table 1 order.
    pub const ALL: [EncoderKind; 10] = [
        EncoderKind::ResNet18,
        EncoderKind::ResNet50,
        EncoderKind::ResNet101,
        EncoderKind::DeResNet18,
        EncoderKind::DeResNet50,
        EncoderKind::DeResNet101,
        EncoderKind::EfficientNetB0,
        EncoderKind::EfficientNetB1,
        EncoderKind::EfficientNetB2,
        EncoderKind::EfficientNetB4,
    ];

    /// The paper's name ("DeResNet-50").
    pub fn name(self) -> &'static str {
        match self {
            EncoderKind::ResNet18 => "ResNet-18",
            EncoderKind::ResNet50 => "ResNet-50",
            EncoderKind::ResNet101 => "ResNet-101",
            EncoderKind::DeResNet18 => "DeResNet-18",
            EncoderKind::DeResNet50 => "DeResNet-50",
            EncoderKind::DeResNet101 => "DeResNet-101",
            EncoderKind::EfficientNetB0 => "EfficientNet-B0",
            EncoderKind::EfficientNetB1 => "EfficientNet-B1",
            EncoderKind::EfficientNetB2 => "EfficientNet-B2",
            EncoderKind::EfficientNetB4 => "EfficientNet-B4",
        }
    }

    /// The build configuration (deformable variants use [`DeformableKernel::SharedCorners`]).
    pub fn config(self) -> EncoderConfig {
        let deform = DeformableKernel::SharedCorners;
        match self {
            EncoderKind::ResNet18 => EncoderConfig::ResNet(ResNetConfig::resnet18()),
            EncoderKind::ResNet50 => EncoderConfig::ResNet(ResNetConfig::resnet50()),
            EncoderKind::ResNet101 => EncoderConfig::ResNet(ResNetConfig::resnet101()),
            EncoderKind::DeResNet18 => {
                EncoderConfig::ResNet(ResNetConfig::resnet18().deformable(deform))
            }
            EncoderKind::DeResNet50 => {
                EncoderConfig::ResNet(ResNetConfig::resnet50().deformable(deform))
            }
            EncoderKind::DeResNet101 => {
                EncoderConfig::ResNet(ResNetConfig::resnet101().deformable(deform))
            }
            EncoderKind::EfficientNetB0 => EncoderConfig::EfficientNet(EfficientNetConfig::b0()),
            EncoderKind::EfficientNetB1 => EncoderConfig::EfficientNet(EfficientNetConfig::b1()),
            EncoderKind::EfficientNetB2 => EncoderConfig::EfficientNet(EfficientNetConfig::b2()),
            EncoderKind::EfficientNetB4 => EncoderConfig::EfficientNet(EfficientNetConfig::b4()),
        }
    }

    /// The ImageNet input size Table 1's MACs refer to (224 for ResNets; EfficientNet native).
    pub fn reference_resolution(self) -> usize {
        match self.config() {
            EncoderConfig::ResNet(_) => 224,
            EncoderConfig::EfficientNet(cfg) => cfg.resolution,
        }
    }

    /// Builds the encoder on `device` (see [`crate::nn::init`] for seeded builds).
    pub fn init(self, device: &Device) -> DepthEncoder {
        self.config().init(device)
    }
}

impl EncoderConfig {
    /// Builds the encoder on `device` (see [`crate::nn::init`] for seeded builds).
    pub fn init(self, device: &Device) -> DepthEncoder {
        match self {
            EncoderConfig::ResNet(cfg) => DepthEncoder::ResNet(cfg.init(device)),
            EncoderConfig::EfficientNet(cfg) => DepthEncoder::EfficientNet(cfg.init(device)),
        }
    }
}

/// A depth encoder: one of the ten variants.
// An encoder is built once per run; the variants' size difference (a few hundred bytes of
// layer metadata) does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Module, Debug)]
pub enum DepthEncoder {
    /// A (deformable) ResNet.
    ResNet(ResNetEncoder),
    /// An EfficientNet.
    EfficientNet(EfficientNetEncoder),
}

impl DepthEncoder {
    /// Channels of f0..f4.
    pub fn num_ch_enc(&self) -> [usize; 5] {
        match self {
            DepthEncoder::ResNet(e) => e.num_ch_enc,
            DepthEncoder::EfficientNet(e) => e.num_ch_enc,
        }
    }

    /// Input channels expected (3 per stacked frame).
    pub fn input_channels(&self) -> usize {
        match self {
            DepthEncoder::ResNet(e) => 3 * e.input_images,
            DepthEncoder::EfficientNet(_) => 3,
        }
    }

    /// Feature maps f0..f4 (strides 2..32) of images in `[0, 1]`.
    ///
    /// # Shapes
    /// - `images`: `[B, 3, H, W]` with H and W multiples of 32
    /// - output: five tensors `[B, num_ch_enc[i], H / 2^(i+1), W / 2^(i+1)]`
    ///
    /// # Errors
    /// [`Error::Invalid`] before any computation when the shape is wrong.
    pub fn forward(&self, images: Tensor<4>) -> Result<Vec<Tensor<4>>> {
        check_input_size("depth encoder input", images.dims(), self.input_channels())?;
        Ok(match self {
            DepthEncoder::ResNet(e) => e.forward(images),
            DepthEncoder::EfficientNet(e) => e.forward(images),
        })
    }
}
