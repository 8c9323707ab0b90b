//! Parameter and multiply-accumulate counts, walked from the modules themselves.
//!
//! Parameters: every trainable float tensor the module holds (burn's visitor), without batch
//! norm running statistics (torchvision's `sum(p.numel() for p in parameters())`).
//!
//! MACs: one per weight element per output pixel for every convolution the forward pass runs
//! (`C_out * C_in/groups * kh * kw * H_out * W_out`), propagating the spatial size through
//! the layers' own strides, kernels and paddings. Batch norm, activations, pooling, additions
//! and the squeeze-and-excitation scaling are not counted (the usual convention of the
//! FLOP counters behind ImageNet tables, e.g. thop/ptflops "MACs"). Deformable layers count
//! the offset convolution plus the main convolution; the bilinear gather (4 MACs per sampled
//! value) is reported separately by [`DeformableMacs`] because the convention differs between
//! counters.

use burn::module::{Module, ModuleVisitor, Param};
use burn::nn::PaddingConfig2d;
use burn::nn::conv::Conv2d;
use burn::tensor::Tensor;

use crate::nn::efficientnet::EfficientNetEncoder;
use crate::nn::encoder::DepthEncoder;
use crate::nn::resnet::{ResNetEncoder, ResidualBlock};

/// Number of trainable parameters of `module` (running statistics excluded).
pub fn parameter_count<M: Module>(module: &M) -> u64 {
    let mut counter = ParameterCounter::default();
    module.visit(&mut counter);
    counter.count
}

#[derive(Default)]
struct ParameterCounter {
    path: Vec<String>,
    count: u64,
}

impl ModuleVisitor for ParameterCounter {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }

    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }

    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let leaf = self.path.last().map(String::as_str).unwrap_or("");
        if leaf != "running_mean" && leaf != "running_var" {
            self.count += param.lazy_shape().num_elements() as u64;
        }
    }
}

/// Output size of a convolution along one axis.
fn conv_out(
    size: usize,
    kernel: usize,
    stride: usize,
    dilation: usize,
    pad: (usize, usize),
) -> usize {
    (size + pad.0 + pad.1 - dilation * (kernel - 1) - 1) / stride + 1
}

/// MACs of `conv` on a `[h, w]` input and its output size.
pub fn conv_macs(conv: &Conv2d, [h, w]: [usize; 2]) -> (u64, [usize; 2]) {
    let [cout, cin_per_group, kh, kw] = conv.weight.lazy_shape().dims();
    let (pad_h, pad_w) = match conv.padding {
        PaddingConfig2d::Valid => ((0, 0), (0, 0)),
        PaddingConfig2d::Explicit(t, l, b, r) => ((t, b), (l, r)),
        PaddingConfig2d::Same => (same_pad(h, kh, conv.stride[0]), same_pad(w, kw, conv.stride[1])),
    };
    let ho = conv_out(h, kh, conv.stride[0], conv.dilation[0], pad_h);
    let wo = conv_out(w, kw, conv.stride[1], conv.dilation[1], pad_w);
    let macs = (cout * cin_per_group * kh * kw) as u64 * (ho * wo) as u64;
    (macs, [ho, wo])
}

fn same_pad(size: usize, kernel: usize, stride: usize) -> (usize, usize) {
    let out = size.div_ceil(stride);
    let total = ((out - 1) * stride + kernel).saturating_sub(size);
    (total / 2, total - total / 2)
}

/// MACs split for deformable networks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DeformableMacs {
    /// Convolutions, including the offset convolutions.
    pub convolutions: u64,
    /// Bilinear gathers of the deformable layers: 4 per sampled input value.
    pub bilinear: u64,
}

fn block_macs(block: &ResidualBlock, size: [usize; 2], macs: &mut DeformableMacs) -> [usize; 2] {
    let mut run = |conv: &Conv2d, offsets: bool, size: [usize; 2]| {
        let (m, out) = conv_macs(conv, size);
        macs.convolutions += m;
        if offsets {
            let [cout, cin, kh, kw] = conv.weight.lazy_shape().dims();
            // Offset convolution: same geometry, 2 * kh * kw outputs.
            macs.convolutions += m / cout as u64 * (2 * kh * kw) as u64;
            macs.bilinear += 4 * (cin * kh * kw * out[0] * out[1]) as u64;
        }
        out
    };
    if let Some(down) = &block.downsample {
        run(&down.conv, false, size);
    }
    let s = run(&block.conv1, block.conv1_offset.is_some(), size);
    let s = run(&block.conv2, block.conv2_offset.is_some(), s);
    match &block.conv3 {
        Some(conv3) => run(conv3, false, s),
        None => s,
    }
}

/// MACs of a ResNet encoder's forward pass on an `[h, w]` input.
pub fn resnet_macs(encoder: &ResNetEncoder, [h, w]: [usize; 2]) -> DeformableMacs {
    let mut macs = DeformableMacs::default();
    let (m, s) = conv_macs(&encoder.conv1, [h, w]);
    macs.convolutions += m;
    // Max pool 3x3, stride 2, padding 1.
    let mut size = s.map(|x| conv_out(x, 3, 2, 1, (1, 1)));
    for stage in encoder.stages() {
        for block in stage {
            size = block_macs(block, size, &mut macs);
        }
    }
    macs
}

/// MACs of an EfficientNet's full feature extractor (stem, all blocks, 1x1 head) on `[h, w]`,
/// as Table 1 counts it, and of the part the depth encoder runs (up to the last tap).
pub fn efficientnet_macs(encoder: &EfficientNetEncoder, [h, w]: [usize; 2]) -> (u64, u64) {
    let (mut total, mut size) = conv_macs(&encoder.conv_stem, [h, w]);
    let mut tapped = total;
    for (index, block) in encoder.blocks.iter().enumerate() {
        let mut block_total = 0;
        if let Some(expand) = &block.expand_conv {
            let (m, _) = conv_macs(expand, size);
            block_total += m;
        }
        let (m, out) = conv_macs(&block.depthwise_conv, size);
        block_total += m;
        block_total +=
            conv_macs(&block.se_reduce, [1, 1]).0 + conv_macs(&block.se_expand, [1, 1]).0;
        block_total += conv_macs(&block.project_conv, out).0;
        size = out;
        total += block_total;
        if index < encoder.taps[4] {
            tapped += block_total;
        }
    }
    total += conv_macs(&encoder.conv_head, size).0;
    (total, tapped)
}

/// Table 1 MACs of an encoder at `[h, w]`: convolutions of the whole feature extractor
/// (for EfficientNet including the blocks after the last tap and the head).
pub fn encoder_macs(encoder: &DepthEncoder, size: [usize; 2]) -> u64 {
    match encoder {
        DepthEncoder::ResNet(e) => resnet_macs(e, size).convolutions,
        DepthEncoder::EfficientNet(e) => efficientnet_macs(e, size).0,
    }
}
