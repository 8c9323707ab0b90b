//! The monodepth2 depth decoder (reference-semantics 8.2) for any encoder's channels, with the
//! output head chosen by the depth representation and an optional uncertainty channel.

use super::conv_kernel::conv2d;
use burn::module::Module;
use burn::nn::PaddingConfig2d;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::tensor::activation::sigmoid;
use burn::tensor::module::interpolate;
use burn::tensor::ops::{InterpolateMode, InterpolateOptions};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// monodepth2 `num_ch_dec`.
pub const NUM_CH_DEC: [usize; 5] = [16, 32, 64, 128, 256];
/// Output scales (0 = full resolution), as monodepth2's `scales = [0, 1, 2, 3]`.
pub const NUM_SCALES: usize = 4;
/// ELU's alpha in the decoder's conv blocks.
pub const ELU_ALPHA: f64 = 1.0;

/// The activation of the depth output channel, chosen by the depth representation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DepthHead {
    /// `sigmoid(x)`: for the disparity forms (scaled disparity, plain disparity), which map
    /// the value in (0, 1) to depth afterwards (paper eqs. 1-2).
    Sigmoid,
    /// The raw convolution output: for softplus depth (paper eq. 3), which applies
    /// `ln(1 + e^x)` in the depth-representation op.
    Raw,
}

/// Whether the decoder predicts a second, uncertainty channel (paper 3.4, D3VO form).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum UncertaintyChannel {
    /// One output channel.
    Absent,
    /// A second channel through a sigmoid, `sigma in (0, 1)`; the loss maps it to
    /// `Sigma = 10 sigma + 0.1` (reference-semantics 4.2).
    Sigmoid,
}

/// Hyperparameters of the depth decoder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepthDecoderConfig {
    /// Channels of the encoder's f0..f4.
    pub num_ch_enc: [usize; 5],
    /// Depth channel activation.
    pub head: DepthHead,
    /// Optional uncertainty channel.
    pub uncertainty: UncertaintyChannel,
}

impl DepthDecoderConfig {
    /// A decoder for `num_ch_enc` with the given head and no uncertainty channel.
    pub fn new(num_ch_enc: [usize; 5], head: DepthHead) -> Self {
        DepthDecoderConfig { num_ch_enc, head, uncertainty: UncertaintyChannel::Absent }
    }

    /// The same decoder with the uncertainty channel setting `uncertainty`.
    pub fn with_uncertainty(mut self, uncertainty: UncertaintyChannel) -> Self {
        self.uncertainty = uncertainty;
        self
    }

    /// Builds the decoder (PyTorch default initialisation, burn's default).
    pub fn init(&self, device: &Device) -> DepthDecoder {
        let mut upconv_0 = Vec::with_capacity(5);
        let mut upconv_1 = Vec::with_capacity(5);
        for i in 0..5 {
            let cin = if i == 4 { self.num_ch_enc[4] } else { NUM_CH_DEC[i + 1] };
            upconv_0.push(ConvBlock::new(cin, NUM_CH_DEC[i], device));
            let skip = if i > 0 { self.num_ch_enc[i - 1] } else { 0 };
            upconv_1.push(ConvBlock::new(NUM_CH_DEC[i] + skip, NUM_CH_DEC[i], device));
        }
        let outputs = match self.uncertainty {
            UncertaintyChannel::Absent => 1,
            UncertaintyChannel::Sigmoid => 2,
        };
        let dispconv = (0..NUM_SCALES).map(|s| conv3x3(NUM_CH_DEC[s], outputs, device)).collect();
        DepthDecoder {
            upconv_0,
            upconv_1,
            dispconv,
            num_ch_enc: self.num_ch_enc,
            head: self.head,
            uncertainty: self.uncertainty,
        }
    }
}

fn conv3x3(cin: usize, cout: usize, device: &Device) -> Conv2d {
    Conv2dConfig::new([cin, cout], [3, 3]).with_padding(PaddingConfig2d::Valid).init(device)
}

fn reflect_pad(x: Tensor<4>) -> Tensor<4> {
    super::pad_kernel::reflect_pad(x, 1)
}

/// ELU whose backward stays finite for every finite input.
///
/// # Formula
/// ```text
/// elu(x) = x                              for x > 0
///          alpha * (exp(min(x, 0)) - 1)   otherwise
/// ```
///
/// # Shapes
/// Any; returns the input's shape.
///
/// # Reference
/// PyTorch `nn.ELU` (monodepth2's `ConvBlock`); forward values equal burn's
/// `activation::elu` bit for bit.
///
/// # Difference
/// burn 0.22's `elu` evaluates `exp(x)` for every x and then selects with `mask_where`: above
/// x = 88.7 that exponential is infinite in f32 and its backward multiplies the zero
/// gradient of the unselected branch by it, so the whole network's gradient becomes NaN
/// with every forward value finite. That was the divergence of the plain-disparity and
/// softplus rows (`docs/notes.md`, "Before the warm-up"). The exponential here only sees
/// `min(x, 0)` (DIFFERENCE(elu-own)).
///
/// On flex autodiff it runs as one op with the composition's values and gradients
/// ([`super::elu_kernel`]).
pub fn elu(x: Tensor<4>, alpha: f64) -> Tensor<4> {
    super::elu_kernel::elu(x, alpha)
}

/// monodepth2 `ConvBlock`: reflection pad 1, 3x3 convolution with bias, ELU.
#[derive(Module, Debug)]
pub struct ConvBlock {
    /// The 3x3 convolution (valid padding; the reflection pad comes first).
    pub conv: Conv2d,
}

impl ConvBlock {
    fn new(cin: usize, cout: usize, device: &Device) -> Self {
        ConvBlock { conv: conv3x3(cin, cout, device) }
    }

    /// # Shapes
    /// `[B, C_in, H, W] -> [B, C_out, H, W]` (H, W >= 2)
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        elu(conv2d(&self.conv, reflect_pad(x)), ELU_ALPHA)
    }
}

/// Decoder outputs at scales 0..3 (scale s has resolution H / 2^s).
#[derive(Debug, Clone)]
pub struct DepthDecoderOutput {
    /// The depth-representation channel per scale, `[B, 1, H / 2^s, W / 2^s]`, after the head
    /// activation ([`DepthHead`]).
    pub depth: Vec<Tensor<4>>,
    /// The uncertainty channel `sigma in (0, 1)` per scale, when configured.
    pub uncertainty: Option<Vec<Tensor<4>>>,
}

/// The monodepth2 depth decoder.
#[derive(Module, Debug)]
pub struct DepthDecoder {
    /// `upconv_{i,0}` for i = 0..4.
    pub upconv_0: Vec<ConvBlock>,
    /// `upconv_{i,1}` for i = 0..4.
    pub upconv_1: Vec<ConvBlock>,
    /// `dispconv_s` for s = 0..3 (reflection pad + 3x3 conv).
    pub dispconv: Vec<Conv2d>,
    /// Encoder channels this decoder was built for.
    pub num_ch_enc: [usize; 5],
    /// Depth head.
    #[module(skip)]
    pub head: DepthHead,
    /// Uncertainty channel.
    #[module(skip)]
    pub uncertainty: UncertaintyChannel,
}

impl DepthDecoder {
    /// The same decoder whose depth channel starts at `start` after its head: the bias of
    /// the depth channel of every `dispconv_s` is set to `logit(start)` (the uncertainty
    /// channel keeps its bias), so that a sigmoid head outputs `start` where the weights'
    /// contribution is zero.
    ///
    /// # Panics
    /// Unless the head is [`DepthHead::Sigmoid`] and `0 < start < 1`.
    pub fn with_sigmoid_start(mut self, start: f64) -> Self {
        assert_eq!(self.head, DepthHead::Sigmoid, "with_sigmoid_start: the head is not a sigmoid");
        assert!(
            start > 0.0 && start < 1.0,
            "with_sigmoid_start: the start must lie in (0, 1), found {start}"
        );
        let logit = (start / (1.0 - start)).ln() as f32;
        for conv in &mut self.dispconv {
            let bias = conv.bias.take().expect("dispconv has a bias");
            let device = bias.val().device();
            let mut values = crate::host::HostTensor::from_tensor(bias.val()).data;
            values[0] = logit;
            conv.bias = Some(burn::module::Param::from_tensor(Tensor::<1>::from_floats(
                values.as_slice(),
                &device,
            )));
        }
        self
    }

    /// Decodes f0..f4 into multi-scale depth-representation maps.
    ///
    /// # Formula
    /// ```text
    /// x = f4
    /// for i = 4..0: x = up2_nearest(block_{i,0}(x)); if i > 0: x = cat(x, f_{i-1});
    ///               x = block_{i,1}(x); if i < 4: out_i = head(conv3x3_i(reflect_pad(x)))
    /// ```
    /// # Shapes
    /// - `features`: five tensors `[B, num_ch_enc[i], H / 2^(i+1), W / 2^(i+1)]`
    /// - output: per scale s in 0..4, `[B, 1, H / 2^s, W / 2^s]`
    ///
    /// # Errors
    /// [`Error::Invalid`] before any computation when the features are not five maps of the
    /// configured channels, each twice the size of the next, with f4 at least 2x2.
    ///
    /// # Reference
    /// monodepth2 `DepthDecoder.forward` (reference-semantics 8.2).
    pub fn forward(&self, features: &[Tensor<4>]) -> Result<DepthDecoderOutput> {
        self.check(features)?;
        let mut x = features[4].clone();
        let mut depth = vec![None; NUM_SCALES];
        let mut uncertainty = vec![None; NUM_SCALES];
        for i in (0..5).rev() {
            x = self.upconv_0[i].forward(x);
            let [_, _, h, w] = x.dims();
            x = interpolate(
                x,
                InterpolateOptions::new(InterpolateMode::Nearest)
                    .with_output_size([2 * h, 2 * w])
                    .with_align_corners(false),
            );
            if i > 0 {
                x = Tensor::cat(vec![x, features[i - 1].clone()], 1);
            }
            x = self.upconv_1[i].forward(x);
            if i < NUM_SCALES {
                let out = conv2d(&self.dispconv[i], reflect_pad(x.clone()));
                let raw = out.clone().narrow(1, 0, 1);
                depth[i] = Some(match self.head {
                    DepthHead::Sigmoid => sigmoid(raw),
                    DepthHead::Raw => raw,
                });
                if self.uncertainty == UncertaintyChannel::Sigmoid {
                    uncertainty[i] = Some(sigmoid(out.narrow(1, 1, 1)));
                }
            }
        }
        let depth = depth.into_iter().map(|d| d.expect("every scale is decoded")).collect();
        let uncertainty = match self.uncertainty {
            UncertaintyChannel::Absent => None,
            UncertaintyChannel::Sigmoid => {
                Some(uncertainty.into_iter().map(|u| u.expect("every scale is decoded")).collect())
            }
        };
        Ok(DepthDecoderOutput { depth, uncertainty })
    }

    fn check(&self, features: &[Tensor<4>]) -> Result<()> {
        let what = "depth decoder input";
        if features.len() != 5 {
            return Err(Error::invalid(
                what,
                format!("expected 5 feature maps, found {}", features.len()),
            ));
        }
        let dims: Vec<[usize; 4]> = features.iter().map(|f| f.dims()).collect();
        for (i, d) in dims.iter().enumerate() {
            if d[1] != self.num_ch_enc[i] {
                return Err(Error::invalid(
                    what,
                    format!("f{i}: expected {} channels, found shape {d:?}", self.num_ch_enc[i]),
                ));
            }
            if i < 4 {
                let next = dims[i + 1];
                if d[0] != next[0] || d[2] != 2 * next[2] || d[3] != 2 * next[3] {
                    return Err(Error::invalid(
                        what,
                        format!(
                            "f{i} {d:?} must be twice the size of f{} {next:?} (input height and \
                             width must be multiples of 32)",
                            i + 1
                        ),
                    ));
                }
            }
        }
        if dims[4][2] < 2 || dims[4][3] < 2 {
            return Err(Error::invalid(
                what,
                format!(
                    "f4 is {}x{}; reflection padding needs at least 2x2 (input at least 64x64)",
                    dims[4][2], dims[4][3]
                ),
            ));
        }
        Ok(())
    }
}
