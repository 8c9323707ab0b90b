//! ResNet-18/50/101 encoders in torchvision's layout (and their deformable variants), returning
//! the five feature maps f0..f4 that the depth decoder and the pose decoder consume.
//!
//! Field names follow torchvision (`conv1`, `bn1`, `layer1.0.conv1`, ...), so a torchvision
//! state dict loads with only the batch-norm renaming and `downsample.0/1 -> downsample.conv/bn`
//! (see [`crate::nn::weights`]).

use super::conv_kernel::conv2d;
use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, Initializer, PaddingConfig2d};
use burn::tensor::Device;
use burn::tensor::Tensor;
use burn::tensor::activation::relu;
use burn::tensor::module::max_pool2d;
use burn::tensor::ops::MaxPoolOptions;
use serde::{Deserialize, Serialize};

use crate::nn::deformable::{DeformableKernel, DeformableOffsets};

/// ImageNet-style input normalisation of the reference encoder: `(x - 0.45) / 0.225`.
pub const INPUT_MEAN: f64 = 0.45;
/// See [`INPUT_MEAN`].
pub const INPUT_STD: f64 = 0.225;

/// The residual block family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BlockKind {
    /// Two 3x3 convolutions (ResNet-18/34), expansion 1.
    Basic,
    /// 1x1, 3x3 (strided), 1x1 with expansion 4 (ResNet-50/101).
    Bottleneck,
}

impl BlockKind {
    /// Output channels per unit of stage width.
    pub fn expansion(self) -> usize {
        match self {
            BlockKind::Basic => 1,
            BlockKind::Bottleneck => 4,
        }
    }
}

/// What the 3x3 convolutions inside the residual blocks are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BlockConvolution {
    /// Ordinary convolutions (ResNet).
    Standard,
    /// Deformable convolutions without modulation (DeResNet), computed by the given kernel.
    Deformable(DeformableKernel),
}

/// Hyperparameters of a ResNet encoder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResNetConfig {
    /// Residual block family.
    pub block: BlockKind,
    /// Blocks per stage.
    pub layers: [usize; 4],
    /// Width of the stem and of the first stage (torchvision: 64). Smaller values give tiny
    /// networks with the same key structure (test fixtures).
    pub base_width: usize,
    /// Number of stacked RGB frames (input channels = 3 * this); 1 for depth, 2 for pose.
    pub input_images: usize,
    /// Standard or deformable 3x3 convolutions in the residual blocks.
    pub convolution: BlockConvolution,
}

impl ResNetConfig {
    /// torchvision `resnet18`.
    pub fn resnet18() -> Self {
        Self::new(BlockKind::Basic, [2, 2, 2, 2])
    }
    /// torchvision `resnet50`.
    pub fn resnet50() -> Self {
        Self::new(BlockKind::Bottleneck, [3, 4, 6, 3])
    }
    /// torchvision `resnet101`.
    pub fn resnet101() -> Self {
        Self::new(BlockKind::Bottleneck, [3, 4, 23, 3])
    }

    /// A ResNet of `block` with `layers` blocks per stage, width 64, one image, standard convs.
    pub fn new(block: BlockKind, layers: [usize; 4]) -> Self {
        ResNetConfig {
            block,
            layers,
            base_width: 64,
            input_images: 1,
            convolution: BlockConvolution::Standard,
        }
    }

    /// The same network with deformable 3x3 convolutions in the residual blocks.
    pub fn deformable(mut self, kernel: DeformableKernel) -> Self {
        self.convolution = BlockConvolution::Deformable(kernel);
        self
    }

    /// The same network taking `n` stacked RGB frames.
    pub fn with_input_images(mut self, n: usize) -> Self {
        self.input_images = n;
        self
    }

    /// The same network with stem/first-stage width `width`.
    pub fn with_base_width(mut self, width: usize) -> Self {
        self.base_width = width;
        self
    }

    /// Channels of f0..f4, e.g. `[64, 64, 128, 256, 512]` for ResNet-18.
    pub fn num_ch_enc(&self) -> [usize; 5] {
        let w = self.base_width;
        let e = self.block.expansion();
        [w, w * e, 2 * w * e, 4 * w * e, 8 * w * e]
    }

    /// Builds the encoder with torchvision's initialisation: convolutions kaiming-normal
    /// (fan-out, ReLU gain), batch norm weight 1 and bias 0; deformable offsets zero.
    ///
    /// # Panics
    /// If `input_images` or `base_width` is zero.
    pub fn init(&self, device: &Device) -> ResNetEncoder {
        assert!(self.input_images > 0, "ResNetConfig: input_images must be positive");
        assert!(self.base_width > 0, "ResNetConfig: base_width must be positive");
        let w = self.base_width;
        let conv1 = conv(3 * self.input_images, w, 7, 2, 3, device);
        let bn1 = BatchNormConfig::new(w).init(device);
        let mut in_channels = w;
        let mut stages = Vec::new();
        for (stage, &blocks) in self.layers.iter().enumerate() {
            let planes = w << stage;
            let stride = if stage == 0 { 1 } else { 2 };
            let mut layer = Vec::with_capacity(blocks);
            for index in 0..blocks {
                let block_stride = if index == 0 { stride } else { 1 };
                layer.push(ResidualBlock::new(self, in_channels, planes, block_stride, device));
                in_channels = planes * self.block.expansion();
            }
            stages.push(layer);
        }
        let [layer1, layer2, layer3, layer4]: [Vec<ResidualBlock>; 4] =
            stages.try_into().expect("four stages");
        ResNetEncoder {
            conv1,
            bn1,
            layer1,
            layer2,
            layer3,
            layer4,
            num_ch_enc: self.num_ch_enc(),
            input_images: self.input_images,
        }
    }
}

/// A convolution without bias, kaiming-normal (fan-out, ReLU gain) as torchvision initialises.
fn conv(cin: usize, cout: usize, k: usize, stride: usize, pad: usize, device: &Device) -> Conv2d {
    Conv2dConfig::new([cin, cout], [k, k])
        .with_stride([stride, stride])
        .with_padding(PaddingConfig2d::Explicit(pad, pad, pad, pad))
        .with_bias(false)
        .with_initializer(Initializer::KaimingNormal {
            gain: std::f64::consts::SQRT_2,
            fan_out_only: true,
        })
        .init(device)
}

/// The projection shortcut: 1x1 strided convolution and batch norm.
#[derive(Module, Debug)]
pub struct Downsample {
    /// torchvision `downsample.0`.
    pub conv: Conv2d,
    /// torchvision `downsample.1`.
    pub bn: BatchNorm,
}

/// One residual unit, basic or bottleneck (torchvision `BasicBlock` / `Bottleneck`).
#[derive(Module, Debug)]
pub struct ResidualBlock {
    /// Basic: 3x3 (strided). Bottleneck: 1x1.
    pub conv1: Conv2d,
    /// Batch norm after `conv1`.
    pub bn1: BatchNorm,
    /// Basic: 3x3. Bottleneck: 3x3 (strided).
    pub conv2: Conv2d,
    /// Batch norm after `conv2`.
    pub bn2: BatchNorm,
    /// Bottleneck only: 1x1 expansion.
    pub conv3: Option<Conv2d>,
    /// Bottleneck only: batch norm after `conv3`.
    pub bn3: Option<BatchNorm>,
    /// Shortcut projection where shape changes.
    pub downsample: Option<Downsample>,
    /// Deformable offsets of `conv1` (basic DeResNet blocks only).
    pub conv1_offset: Option<DeformableOffsets>,
    /// Deformable offsets of `conv2` (every DeResNet block).
    pub conv2_offset: Option<DeformableOffsets>,
}

impl ResidualBlock {
    fn new(cfg: &ResNetConfig, cin: usize, planes: usize, stride: usize, device: &Device) -> Self {
        let expansion = cfg.block.expansion();
        let cout = planes * expansion;
        let downsample = (stride != 1 || cin != cout).then(|| Downsample {
            conv: conv(cin, cout, 1, stride, 0, device),
            bn: BatchNormConfig::new(cout).init(device),
        });
        let offsets = |channels: usize, stride: usize| match cfg.convolution {
            BlockConvolution::Standard => None,
            BlockConvolution::Deformable(kernel) => {
                Some(DeformableOffsets::new(channels, stride, 1, kernel, device))
            }
        };
        match cfg.block {
            BlockKind::Basic => ResidualBlock {
                conv1: conv(cin, planes, 3, stride, 1, device),
                bn1: BatchNormConfig::new(planes).init(device),
                conv2: conv(planes, planes, 3, 1, 1, device),
                bn2: BatchNormConfig::new(planes).init(device),
                conv3: None,
                bn3: None,
                downsample,
                conv1_offset: offsets(cin, stride),
                conv2_offset: offsets(planes, 1),
            },
            BlockKind::Bottleneck => ResidualBlock {
                conv1: conv(cin, planes, 1, 1, 0, device),
                bn1: BatchNormConfig::new(planes).init(device),
                conv2: conv(planes, planes, 3, stride, 1, device),
                bn2: BatchNormConfig::new(planes).init(device),
                conv3: Some(conv(planes, cout, 1, 1, 0, device)),
                bn3: Some(BatchNormConfig::new(cout).init(device)),
                downsample,
                conv1_offset: None,
                conv2_offset: offsets(planes, stride),
            },
        }
    }

    /// # Shapes
    /// `[B, C_in, H, W] -> [B, C_out, H / stride, W / stride]`
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let identity = match &self.downsample {
            Some(down) => down.bn.forward(conv2d(&down.conv, x.clone())),
            None => x.clone(),
        };
        let out = apply_conv(&self.conv1, self.conv1_offset.as_ref(), x);
        let out = relu(self.bn1.forward(out));
        let out = apply_conv(&self.conv2, self.conv2_offset.as_ref(), out);
        let out = self.bn2.forward(out);
        let out = match (&self.conv3, &self.bn3) {
            (Some(conv3), Some(bn3)) => bn3.forward(conv2d(conv3, relu(out))),
            _ => out,
        };
        relu(out + identity)
    }
}

fn apply_conv(conv: &Conv2d, offsets: Option<&DeformableOffsets>, x: Tensor<4>) -> Tensor<4> {
    match offsets {
        Some(offsets) => offsets.forward(conv, x),
        None => conv2d(conv, x),
    }
}

/// A ResNet feature extractor (torchvision's network without `avgpool` and `fc`).
#[derive(Module, Debug)]
pub struct ResNetEncoder {
    /// 7x7 stride-2 stem convolution (`3 * input_images` input channels).
    pub conv1: Conv2d,
    /// Stem batch norm.
    pub bn1: BatchNorm,
    /// Stage 1 (after the max pool, stride 4 overall).
    pub layer1: Vec<ResidualBlock>,
    /// Stage 2 (stride 8).
    pub layer2: Vec<ResidualBlock>,
    /// Stage 3 (stride 16).
    pub layer3: Vec<ResidualBlock>,
    /// Stage 4 (stride 32).
    pub layer4: Vec<ResidualBlock>,
    /// Channels of f0..f4.
    pub num_ch_enc: [usize; 5],
    /// Stacked frames expected at the input.
    pub input_images: usize,
}

impl ResNetEncoder {
    /// Feature maps f0..f4 of images in `[0, 1]`.
    ///
    /// # Formula
    /// ```text
    /// x' = (x - 0.45) / 0.225
    /// f0 = relu(bn1(conv1(x')));  f1 = layer1(maxpool3x3s2p1(f0));  f{i+1} = layer{i+1}(f{i})
    /// ```
    /// # Shapes
    /// - `images`: `[B, 3 * input_images, H, W]`
    /// - output: five tensors `[B, num_ch_enc[i], H / 2^(i+1), W / 2^(i+1)]` (ceil division)
    ///
    /// # Panics
    /// If the channel count is not `3 * input_images` (the callers in [`crate::nn`] check
    /// shapes and return errors first).
    ///
    /// # Reference
    /// monodepth2 `ResnetEncoder.forward` (reference-semantics 8.1).
    pub fn forward(&self, images: Tensor<4>) -> Vec<Tensor<4>> {
        let channels = images.dims()[1];
        assert_eq!(
            channels,
            3 * self.input_images,
            "ResNetEncoder::forward: expected {} input channels, got {channels}",
            3 * self.input_images
        );
        let x = images.sub_scalar(INPUT_MEAN).div_scalar(INPUT_STD);
        let f0 = relu(self.bn1.forward(conv2d(&self.conv1, x)));
        let pooled = max_pool2d(
            f0.clone(),
            MaxPoolOptions::new([3, 3]).with_stride([2, 2]).with_padding([1, 1]),
        );
        let f1 = run_stage(&self.layer1, pooled);
        let f2 = run_stage(&self.layer2, f1.clone());
        let f3 = run_stage(&self.layer3, f2.clone());
        let f4 = run_stage(&self.layer4, f3.clone());
        vec![f0, f1, f2, f3, f4]
    }

    /// The stages in order, for walking the structure.
    pub fn stages(&self) -> [&[ResidualBlock]; 4] {
        [&self.layer1, &self.layer2, &self.layer3, &self.layer4]
    }

    /// Turns a one-image encoder into an `n`-image one as monodepth2 does for ImageNet
    /// weights: the stem weight is repeated `n` times along input channels and divided by `n`;
    /// every other layer is kept.
    ///
    /// # Formula
    /// ```text
    /// W'[:, 3j + c] = W[:, c] / n   for j in 0..n
    /// ```
    /// # Panics
    /// If `self` does not take exactly one image or `n` is zero.
    ///
    /// # Reference
    /// monodepth2 `resnet_multiimage_input` (reference-semantics 8.1).
    pub fn into_multi_image(mut self, n: usize) -> Self {
        assert_eq!(
            self.input_images, 1,
            "into_multi_image: the encoder already takes {} images",
            self.input_images
        );
        assert!(n > 0, "into_multi_image: n must be positive");
        let weight = self.conv1.weight.val();
        let repeated = Tensor::cat(vec![weight; n], 1).div_scalar(n as f64);
        self.conv1.weight = burn::module::Param::from_tensor(repeated);
        self.input_images = n;
        self
    }
}

fn run_stage(blocks: &[ResidualBlock], mut x: Tensor<4>) -> Tensor<4> {
    for block in blocks {
        x = block.forward(x);
    }
    x
}
