//! EfficientNet-B0/B1/B2/B4 encoders in the layout of the reference implementation the paper
//! names (`lukemelas/EfficientNet-PyTorch`, "efficientnet_pytorch"): MBConv blocks with
//! squeeze-and-excitation and swish, compound width/depth scaling with `round_filters` /
//! `round_repeats`, batch norm momentum 0.01 (TF 0.99; configurable) and epsilon 1e-3, TF "same" padding.
//!
//! # Padding: dynamic "same"
//! efficientnet_pytorch pads with `Conv2dStaticSamePadding` (amounts fixed from the native
//! image size) when built with an image size, `Conv2dDynamicSamePadding` otherwise. We use the
//! dynamic form (burn's `PaddingConfig2d::Same`: total `max((ceil(i/s)-1)*s + k - i, 0)`, the
//! extra pixel at the end), computed from the actual input. The two agree whenever the input of
//! every strided layer is even, which holds for every input size that is a multiple of 32 under
//! the dynamic rule; the static form fixed at B1/B2/B4's native sizes (240, 260, 380 reach odd
//! sizes) would pad some strided layers of a 192x640 input differently
//! (DIFFERENCE(network-details), with the details in `docs/networks.md`).
//!
//! # Input normalisation
//! monodepth2's `(x - 0.45) / 0.225`, as for the ResNets, instead of efficientnet_pytorch's
//! ImageNet per-channel statistics (DIFFERENCE(network-details)).
//!
//! # Stochastic depth: off
//! efficientnet_pytorch's drop-connect (rate 0.2 scaled by block index) is not applied: the
//! paper does not mention it and it would need a second random stream in training
//! (DIFFERENCE(network-details)).
//!
//! # Feature taps
//! The encoder returns the output of the last block of stages 1, 2, 3, 5 and 6 (one map per
//! resolution 1/2 .. 1/32, "from the later stages" as the paper says). Counted as "layer depth"
//! (blocks run so far) this is (2, 6, 10, 22, 30) for B4, the paper's numbers; B0 gives
//! (1, 3, 5, 11, 15) and B1, B2 give (2, 5, 8, 16, 21). Blocks after the last tap (stage 7) and
//! the 1x1 head are built (so weights and parameter counts match the reference) but not run.

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, PaddingConfig2d};
use burn::tensor::activation::{sigmoid, silu};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::nn::resnet::{INPUT_MEAN, INPUT_STD};

/// efficientnet_pytorch batch norm momentum in PyTorch's convention (`1 - 0.99`).
pub const BN_MOMENTUM: f64 = 0.01;
/// efficientnet_pytorch batch norm epsilon.
pub const BN_EPSILON: f64 = 1e-3;
/// Channel rounding divisor of `round_filters`.
pub const DEPTH_DIVISOR: usize = 8;
/// Squeeze-and-excitation ratio of every block.
pub const SE_RATIO: f64 = 0.25;

/// One stage of the B0 baseline: (repeats, kernel, stride, expand ratio, input, output).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct StageArgs {
    /// Blocks in the stage before depth scaling.
    pub repeats: usize,
    /// Depthwise kernel size.
    pub kernel: usize,
    /// Stride of the first block.
    pub stride: usize,
    /// Expansion ratio.
    pub expand: usize,
    /// Input channels before width scaling.
    pub input: usize,
    /// Output channels before width scaling.
    pub output: usize,
}

/// The seven B0 stages (efficientnet_pytorch `efficientnet()` block strings).
pub const B0_STAGES: [StageArgs; 7] = [
    StageArgs { repeats: 1, kernel: 3, stride: 1, expand: 1, input: 32, output: 16 },
    StageArgs { repeats: 2, kernel: 3, stride: 2, expand: 6, input: 16, output: 24 },
    StageArgs { repeats: 2, kernel: 5, stride: 2, expand: 6, input: 24, output: 40 },
    StageArgs { repeats: 3, kernel: 3, stride: 2, expand: 6, input: 40, output: 80 },
    StageArgs { repeats: 3, kernel: 5, stride: 1, expand: 6, input: 80, output: 112 },
    StageArgs { repeats: 4, kernel: 5, stride: 2, expand: 6, input: 112, output: 192 },
    StageArgs { repeats: 1, kernel: 3, stride: 1, expand: 6, input: 192, output: 320 },
];

/// Stages (0-based) whose last block output is a feature tap, one per resolution.
pub const TAP_STAGES: [usize; 5] = [0, 1, 2, 4, 5];

/// Hyperparameters of an EfficientNet encoder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EfficientNetConfig {
    /// Variant name ("b0", ...).
    pub name: String,
    /// Width coefficient.
    pub width: f64,
    /// Depth coefficient.
    pub depth: f64,
    /// Native (ImageNet) input resolution, used for Table 1's MAC count.
    pub resolution: usize,
    /// Momentum of every batch norm's running statistics, PyTorch convention
    /// ([`BN_MOMENTUM`] unless [`EfficientNetConfig::with_bn_momentum`] says otherwise).
    pub bn_momentum: f64,
}

impl EfficientNetConfig {
    fn variant(name: &str, width: f64, depth: f64, resolution: usize) -> Self {
        EfficientNetConfig {
            name: name.to_string(),
            width,
            depth,
            resolution,
            bn_momentum: BN_MOMENTUM,
        }
    }

    /// The same network with batch norm momentum `momentum` (PyTorch convention: the weight of
    /// the newest batch in the running statistics). A difference from efficientnet_pytorch
    /// when not [`BN_MOMENTUM`]: the mini profile's short from-scratch training uses 0.1
    /// (DIFFERENCE(efficientnet-bn-momentum-mini)).
    pub fn with_bn_momentum(mut self, momentum: f64) -> Self {
        self.bn_momentum = momentum;
        self
    }
    /// efficientnet-b0: width 1.0, depth 1.0, 224.
    pub fn b0() -> Self {
        Self::variant("b0", 1.0, 1.0, 224)
    }
    /// efficientnet-b1: width 1.0, depth 1.1, 240.
    pub fn b1() -> Self {
        Self::variant("b1", 1.0, 1.1, 240)
    }
    /// efficientnet-b2: width 1.1, depth 1.2, 260.
    pub fn b2() -> Self {
        Self::variant("b2", 1.1, 1.2, 260)
    }
    /// efficientnet-b4: width 1.4, depth 1.8, 380.
    pub fn b4() -> Self {
        Self::variant("b4", 1.4, 1.8, 380)
    }

    /// efficientnet_pytorch `round_filters`.
    ///
    /// # Formula
    /// ```text
    /// f = filters * width;  r = max(8, floor(f + 4) // 8 * 8);  if r < 0.9 f: r += 8
    /// ```
    pub fn round_filters(&self, filters: usize) -> usize {
        let f = filters as f64 * self.width;
        let d = DEPTH_DIVISOR;
        let mut rounded = DEPTH_DIVISOR.max(((f + d as f64 / 2.0) as usize) / d * d);
        if (rounded as f64) < 0.9 * f {
            rounded += d;
        }
        rounded
    }

    /// efficientnet_pytorch `round_repeats`: `ceil(depth * repeats)`.
    pub fn round_repeats(&self, repeats: usize) -> usize {
        (self.depth * repeats as f64).ceil() as usize
    }

    /// Blocks per stage after depth scaling.
    pub fn stage_repeats(&self) -> [usize; 7] {
        B0_STAGES.map(|s| self.round_repeats(s.repeats))
    }

    /// Feature taps as "layer depth": blocks run when each of f0..f4 is taken.
    pub fn taps(&self) -> [usize; 5] {
        let repeats = self.stage_repeats();
        TAP_STAGES.map(|stage| repeats[..=stage].iter().sum())
    }

    /// Channels of f0..f4.
    pub fn num_ch_enc(&self) -> [usize; 5] {
        TAP_STAGES.map(|stage| self.round_filters(B0_STAGES[stage].output))
    }

    /// Builds the encoder. Convolutions use PyTorch's default initialisation (kaiming-uniform
    /// with a = sqrt(5), which is burn's default), batch norm weight 1 and bias 0, as
    /// efficientnet_pytorch does.
    pub fn init(&self, device: &Device) -> EfficientNetEncoder {
        let stem_channels = self.round_filters(32);
        let conv_stem = same_conv(3, stem_channels, 3, 2, 1, false, device);
        let bn = |channels| batch_norm(channels, self.bn_momentum, device);
        let bn0 = bn(stem_channels);
        let mut blocks = Vec::new();
        for (stage, repeats) in B0_STAGES.iter().zip(self.stage_repeats()) {
            let output = self.round_filters(stage.output);
            let mut input = self.round_filters(stage.input);
            for index in 0..repeats {
                let position =
                    if index == 0 { StagePosition::First } else { StagePosition::Repeat };
                blocks.push(MbConvBlock::new(
                    stage,
                    position,
                    (input, output),
                    self.bn_momentum,
                    device,
                ));
                input = output;
            }
        }
        let last = self.round_filters(B0_STAGES[6].output);
        let head_channels = self.round_filters(1280);
        EfficientNetEncoder {
            conv_stem,
            bn0,
            blocks,
            conv_head: same_conv(last, head_channels, 1, 1, 1, false, device),
            bn1: bn(head_channels),
            taps: self.taps(),
            num_ch_enc: self.num_ch_enc(),
        }
    }
}

fn same_conv(
    cin: usize,
    cout: usize,
    k: usize,
    stride: usize,
    groups: usize,
    bias: bool,
    device: &Device,
) -> Conv2d {
    Conv2dConfig::new([cin, cout], [k, k])
        .with_stride([stride, stride])
        .with_groups(groups)
        .with_padding(PaddingConfig2d::Same)
        .with_bias(bias)
        .init(device)
}

fn batch_norm(channels: usize, momentum: f64, device: &Device) -> BatchNorm {
    BatchNormConfig::new(channels).with_momentum(momentum).with_epsilon(BN_EPSILON).init(device)
}

/// Where a block sits in its stage.
///
/// efficientnet_pytorch adds the identity skip only to a stage's repeated blocks: it keeps the
/// first block's stride as a list (`[s]`), which its test `stride == 1` never equals. At the
/// paper's widths a stage's first block always changes the channel count, so this decides
/// nothing there; it does at reduced widths, where channel rounding can make a first block's
/// input and output equal (B0 at width 0.25: stage 1 is 8 -> 8 channels; measured on the
/// PyTorch fixture `fixtures/weights/efficientnet_b0_w025.pth`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StagePosition {
    /// The stage's first block (its stride, its channel change).
    First,
    /// A later block (stride 1, channels unchanged).
    Repeat,
}

/// Mobile inverted bottleneck block with squeeze-and-excitation (efficientnet_pytorch
/// `MBConvBlock`).
#[derive(Module, Debug)]
pub struct MbConvBlock {
    /// 1x1 expansion (absent when the expansion ratio is 1).
    pub expand_conv: Option<Conv2d>,
    /// Batch norm after the expansion.
    pub bn0: Option<BatchNorm>,
    /// Depthwise kxk convolution (carries the block's stride).
    pub depthwise_conv: Conv2d,
    /// Batch norm after the depthwise convolution.
    pub bn1: BatchNorm,
    /// SE squeeze 1x1 (with bias): expanded -> max(1, floor(input * 0.25)).
    pub se_reduce: Conv2d,
    /// SE excite 1x1 (with bias).
    pub se_expand: Conv2d,
    /// 1x1 projection.
    pub project_conv: Conv2d,
    /// Batch norm after the projection.
    pub bn2: BatchNorm,
    /// Identity skip: a repeated block of its stage (stride 1) with equal input and output
    /// channels ([`StagePosition`]).
    pub identity_skip: bool,
}

impl MbConvBlock {
    /// A block of `stage` at `position` (the first block has the stage's stride, the others
    /// stride 1) with `(input, output)` channels after width scaling.
    fn new(
        stage: &StageArgs,
        position: StagePosition,
        (input, output): (usize, usize),
        bn_momentum: f64,
        device: &Device,
    ) -> Self {
        let (kernel, expand) = (stage.kernel, stage.expand);
        let stride = match position {
            StagePosition::First => stage.stride,
            StagePosition::Repeat => 1,
        };
        let bn = |channels| batch_norm(channels, bn_momentum, device);
        let expanded = input * expand;
        let squeezed = ((input as f64 * SE_RATIO) as usize).max(1);
        let (expand_conv, bn0) = if expand != 1 {
            (Some(same_conv(input, expanded, 1, 1, 1, false, device)), Some(bn(expanded)))
        } else {
            (None, None)
        };
        MbConvBlock {
            expand_conv,
            bn0,
            depthwise_conv: same_conv(expanded, expanded, kernel, stride, expanded, false, device),
            bn1: bn(expanded),
            se_reduce: same_conv(expanded, squeezed, 1, 1, 1, true, device),
            se_expand: same_conv(squeezed, expanded, 1, 1, 1, true, device),
            project_conv: same_conv(expanded, output, 1, 1, 1, false, device),
            bn2: bn(output),
            identity_skip: position == StagePosition::Repeat && stride == 1 && input == output,
        }
    }

    /// # Formula
    /// ```text
    /// h = swish(bn0(expand(x)));  h = swish(bn1(dw(h)))
    /// h = h * sigmoid(se_expand(swish(se_reduce(mean_hw(h)))))
    /// y = bn2(project(h)) (+ x when identity_skip)
    /// ```
    /// # Shapes
    /// `[B, C_in, H, W] -> [B, C_out, ceil(H / s), ceil(W / s)]`
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let mut h = x.clone();
        if let (Some(conv), Some(norm)) = (&self.expand_conv, &self.bn0) {
            h = silu(norm.forward(conv.forward(h)));
        }
        h = silu(self.bn1.forward(self.depthwise_conv.forward(h)));
        let squeezed = h.clone().mean_dim(3).mean_dim(2);
        let scale = sigmoid(self.se_expand.forward(silu(self.se_reduce.forward(squeezed))));
        h = h * scale;
        let out = self.bn2.forward(self.project_conv.forward(h));
        if self.identity_skip { out + x } else { out }
    }
}

/// An EfficientNet feature extractor (efficientnet_pytorch without pooling, dropout and fc).
#[derive(Module, Debug)]
pub struct EfficientNetEncoder {
    /// 3x3 stride-2 stem.
    pub conv_stem: Conv2d,
    /// Stem batch norm.
    pub bn0: BatchNorm,
    /// All MBConv blocks in order.
    pub blocks: Vec<MbConvBlock>,
    /// 1x1 head convolution (built for parity, not run).
    pub conv_head: Conv2d,
    /// Head batch norm (built for parity, not run).
    pub bn1: BatchNorm,
    /// Layer depths of f0..f4 (see the module doc).
    pub taps: [usize; 5],
    /// Channels of f0..f4.
    pub num_ch_enc: [usize; 5],
}

impl EfficientNetEncoder {
    /// Feature maps f0..f4 of images in `[0, 1]`, normalised as the ResNet encoders
    /// (`(x - 0.45) / 0.225`).
    ///
    /// # Shapes
    /// - `images`: `[B, 3, H, W]`
    /// - output: five tensors `[B, num_ch_enc[i], H / 2^(i+1), W / 2^(i+1)]` (ceil division)
    ///
    /// # Panics
    /// If `images` does not have 3 channels.
    ///
    /// # Difference
    /// efficientnet_pytorch expects ImageNet per-channel normalisation; the paper's harness
    /// (monodepth2-based) normalises every encoder input the same way, and so do we.
    pub fn forward(&self, images: Tensor<4>) -> Vec<Tensor<4>> {
        let channels = images.dims()[1];
        assert_eq!(
            channels, 3,
            "EfficientNetEncoder::forward: expected 3 input channels, got {channels}"
        );
        let x = images.sub_scalar(INPUT_MEAN).div_scalar(INPUT_STD);
        let mut h = silu(self.bn0.forward(self.conv_stem.forward(x)));
        let mut features = Vec::with_capacity(5);
        let last_tap = self.taps[4];
        for (index, block) in self.blocks.iter().take(last_tap).enumerate() {
            h = block.forward(h);
            if self.taps.contains(&(index + 1)) {
                features.push(h.clone());
            }
        }
        features
    }
}
