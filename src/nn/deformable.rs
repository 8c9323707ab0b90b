//! Deformable 3x3 convolution without modulation (the paper's DeResNet, after Zhu et al.'s
//! DCN design with the modulation left out), and a fast composition of it.
//!
//! A deformable layer is an ordinary convolution weight plus a parallel offset convolution
//! (same kernel size, stride, padding and dilation; `2 * kh * kw` output channels, with bias)
//! whose weights and bias start at zero, so an untrained deformable layer computes exactly the
//! ordinary convolution.
//!
//! # Offset layout
//! `offset[b, 2k, y, x]` is the row shift and `offset[b, 2k + 1, y, x]` the column shift of
//! kernel tap `k = i * kw + j` at output pixel `(y, x)` (torchvision's and burn's layout).
//!
//! # Kernels
//! burn's `deform_conv2d` backward on flex is a scalar single-threaded loop (see
//! `docs/notes.md`, "2026-12-12: network bench numbers", for the measured numbers). The default,
//! [`super::deform_kernel::deform_conv2d_shared_corners`], shares the bilinear corners of each
//! tap across channels and has a hand-written backward; [`deform_conv2d_composed`] gathers all
//! taps with one bilinear `grid_sample_2d` (zeros outside the image) and contracts them with
//! the weight in one batched matmul. All three compute the same function (tested against
//! burn's kernel, values and gradients, in `tests/nn/deformable.rs`).

use super::conv_kernel::conv2d;
use burn::module::Module;
use burn::nn::Initializer;
use burn::nn::PaddingConfig2d;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::tensor::module::deform_conv2d;
use burn::tensor::ops::{
    DeformConvOptions, GridSampleOptions, GridSamplePaddingMode, InterpolateMode,
};
use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use super::deform_kernel::deform_conv2d_shared_corners;

/// Which implementation computes a deformable convolution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum DeformableKernel {
    /// [`deform_conv2d_shared_corners`]: corners shared by all channels, hand-written
    /// backward (the fastest on flex).
    #[default]
    SharedCorners,
    /// [`deform_conv2d_composed`]: `grid_sample_2d` gather + one matmul.
    Composed,
    /// burn's `deform_conv2d` (reference; slow backward on flex).
    Burn,
}

/// The offset branch of a deformable 3x3 convolution.
#[derive(Module, Debug)]
pub struct DeformableOffsets {
    /// Offset predictor: `C_in -> 2 * 3 * 3`, same stride/padding/dilation as the main conv.
    pub conv: Conv2d,
    /// Which kernel computes the deformable convolution.
    #[module(skip)]
    pub kernel: DeformableKernel,
}

impl DeformableOffsets {
    /// A zero-initialised offset branch for a 3x3 convolution with `channels_in` inputs.
    pub fn new(
        channels_in: usize,
        stride: usize,
        padding: usize,
        kernel: DeformableKernel,
        device: &Device,
    ) -> Self {
        let conv = Conv2dConfig::new([channels_in, 18], [3, 3])
            .with_stride([stride, stride])
            .with_padding(PaddingConfig2d::Explicit(padding, padding, padding, padding))
            .with_bias(true)
            .with_initializer(Initializer::Zeros)
            .init(device);
        DeformableOffsets { conv, kernel }
    }

    /// Applies the deformable version of `main` (a 3x3 convolution with symmetric explicit
    /// padding) to `x`.
    ///
    /// # Shapes
    /// - `x`: `[B, C_in, H, W]`; output `[B, C_out, H_out, W_out]` as `main` would give.
    ///
    /// # Panics
    /// If `main` does not use symmetric explicit padding.
    pub fn forward(&self, main: &Conv2d, x: Tensor<4>) -> Tensor<4> {
        let offset = conv2d(&self.conv, x.clone());
        let padding = match main.padding {
            PaddingConfig2d::Explicit(t, l, b, r) if t == b && l == r => [t, l],
            PaddingConfig2d::Valid => [0, 0],
            ref other => {
                panic!("DeformableOffsets::forward: needs symmetric padding, got {other:?}")
            }
        };
        let bias = main.bias.as_ref().map(|b| b.val());
        match self.kernel {
            DeformableKernel::SharedCorners => {
                let out = deform_conv2d_shared_corners(
                    x,
                    offset,
                    main.weight.val(),
                    main.stride,
                    padding,
                    main.dilation,
                );
                match bias {
                    Some(bias) => out + bias.reshape([1, main.weight.dims()[0], 1, 1]),
                    None => out,
                }
            }
            DeformableKernel::Composed => deform_conv2d_composed(
                x,
                offset,
                main.weight.val(),
                bias,
                main.stride,
                padding,
                main.dilation,
            ),
            DeformableKernel::Burn => deform_conv2d(
                x,
                offset,
                main.weight.val(),
                None,
                bias,
                DeformConvOptions::new(main.stride, padding, main.dilation, 1, 1),
            ),
        }
    }
}

/// Deformable convolution (no modulation, one offset group, one weight group) composed from
/// one bilinear gather and one matmul.
///
/// # Formula
/// ```text
/// y[b,o,p] = bias[o] + sum_{c,k} w[o,c,k] * bilinear(x[b,c], p*s - pad + k*d + offset[b,k,p])
/// bilinear(.) = 0 outside the image (each of the four neighbours counts only if inside)
/// ```
/// # Shapes
/// - `x`: `[B, C, H, W]`, `offset`: `[B, 2*kh*kw, H_out, W_out]`, `weight`: `[C_out, C, kh, kw]`
/// - output: `[B, C_out, H_out, W_out]`
///
/// # Panics
/// If the shapes disagree.
///
/// # Reference
/// torchvision `deform_conv2d` without mask; burn `deform_conv2d` (same layout).
///
/// # Difference
/// Summation order differs from burn's im2col kernel: values agree to float rounding.
pub fn deform_conv2d_composed(
    x: Tensor<4>,
    offset: Tensor<4>,
    weight: Tensor<4>,
    bias: Option<Tensor<1>>,
    stride: [usize; 2],
    padding: [usize; 2],
    dilation: [usize; 2],
) -> Tensor<4> {
    let [batch, channels, height, width] = x.dims();
    let [channels_out, _, kh, kw] = weight.dims();
    let [_, _, out_h, out_w] = offset.dims();
    let taps = kh * kw;
    check_shapes("deform_conv2d_composed", x.dims(), offset.dims(), weight.dims());
    let device = x.device();

    // Base sampling positions of every tap, normalised for align_corners = false:
    // g = (2 * pixel + 1) / size - 1.
    let (base_y, base_x) = base_positions(kh, kw, out_h, out_w, stride, padding, dilation);
    let base_y = Tensor::<4>::from_data(TensorData::new(base_y, [1, taps, out_h, out_w]), &device);
    let base_x = Tensor::<4>::from_data(TensorData::new(base_x, [1, taps, out_h, out_w]), &device);
    let offset = offset.reshape([batch, taps, 2, out_h, out_w]);
    let dy = offset.clone().narrow(2, 0, 1).reshape([batch, taps, out_h, out_w]);
    let dx = offset.narrow(2, 1, 1).reshape([batch, taps, out_h, out_w]);
    let gy = (dy + base_y).mul_scalar(2.0 / height as f64).add_scalar(1.0 / height as f64 - 1.0);
    let gx = (dx + base_x).mul_scalar(2.0 / width as f64).add_scalar(1.0 / width as f64 - 1.0);
    let grid = Tensor::cat(
        vec![
            gx.reshape([batch, taps * out_h, out_w, 1]),
            gy.reshape([batch, taps * out_h, out_w, 1]),
        ],
        3,
    );
    let options = GridSampleOptions::new(InterpolateMode::Bilinear)
        .with_padding_mode(GridSamplePaddingMode::Zeros)
        .with_align_corners(false);
    // [B, C, taps * H_out, W_out] -> columns [B, C * taps, H_out * W_out] (row = c * taps + k).
    let columns = x.grid_sample_2d(grid, options).reshape([batch, channels * taps, out_h * out_w]);
    let weight = weight.reshape([1, channels_out, channels * taps]).expand([
        batch,
        channels_out,
        channels * taps,
    ]);
    let out = weight.matmul(columns).reshape([batch, channels_out, out_h, out_w]);
    match bias {
        Some(bias) => out + bias.reshape([1, channels_out, 1, 1]),
        None => out,
    }
}

/// Panics unless `x [B, C, ..]`, `offset [B, 2 kh kw, ..]` and `weight [_, C, kh, kw]` agree.
pub(crate) fn check_shapes(function: &str, x: [usize; 4], offset: [usize; 4], weight: [usize; 4]) {
    let ([batch, channels, _, _], [offset_batch, offset_channels, _, _]) = (x, offset);
    let [_, weight_channels, kh, kw] = weight;
    assert_eq!(
        weight_channels, channels,
        "{function}: weight has {weight_channels} input channels, x has {channels}"
    );
    assert_eq!(offset_batch, batch, "{function}: offset batch {offset_batch} != x batch {batch}");
    assert_eq!(
        offset_channels,
        2 * kh * kw,
        "{function}: offset needs {} channels, got {offset_channels}",
        2 * kh * kw
    );
}

/// Row and column of every tap's undeformed sampling position, `[taps, out_h, out_w]` each.
fn base_positions(
    kh: usize,
    kw: usize,
    out_h: usize,
    out_w: usize,
    stride: [usize; 2],
    padding: [usize; 2],
    dilation: [usize; 2],
) -> (Vec<f32>, Vec<f32>) {
    let count = kh * kw * out_h * out_w;
    let mut ys = Vec::with_capacity(count);
    let mut xs = Vec::with_capacity(count);
    for i in 0..kh {
        for j in 0..kw {
            for oy in 0..out_h {
                for ox in 0..out_w {
                    ys.push((oy * stride[0] + i * dilation[0]) as f32 - padding[0] as f32);
                    xs.push((ox * stride[1] + j * dilation[1]) as f32 - padding[1] as f32);
                }
            }
        }
    }
    (ys, xs)
}
