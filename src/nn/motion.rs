//! The motion-map network of Li et al. (2020), DML `object_motion_nets.motion_field_net` with
//! `cascade=True` (reference-semantics 4.3): from RGB and depth of two frames it predicts the
//! background rotation and translation and a per-pixel residual translation field at full
//! resolution.
//!
//! # Differences
//! - Initialisation: PyTorch/burn defaults instead of TF-slim's Xavier weights and zero biases
//!   (DIFFERENCE(network-details)).
//! - The learned scales are constrained in the forward pass, `s = relu(v - 0.001) + 0.001`
//!   (DML's own form of the constraint), instead of projecting the variable after each update;
//!   the forward values agree, the gradient is zero while `v < 0.001`
//!   (DIFFERENCE(network-details)).
//! - The intrinsics head (unused unless `learn_intrinsics`) is not built.

use super::conv_kernel::conv2d;
use burn::module::{Module, Param};
use burn::nn::PaddingConfig2d;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::tensor::activation::relu;
use burn::tensor::module::interpolate;
use burn::tensor::ops::{InterpolateMode, InterpolateOptions};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::nn::encoder::check_input_size;

/// Encoder channels of the seven stride-2 convolutions.
pub const MOTION_ENCODER_CHANNELS: [usize; 7] = [16, 32, 64, 128, 256, 512, 1024];
/// Initial value of the learned rotation and translation scales.
pub const SCALE_INIT: f32 = 0.01;
/// Lower bound of the learned scales.
pub const SCALE_MIN: f64 = 0.001;
/// Input channels: RGB + depth of two frames.
pub const MOTION_INPUT_CHANNELS: usize = 8;

/// What happens to the residual field before it is returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ResidualMask {
    /// Returned as predicted (times the translation scale).
    Unmasked,
    /// DML's auto-mask: keep pixels whose residual norm exceeds the mean norm over the batch
    /// and all pixels ([`auto_mask_residual`]).
    AutoMask,
}

/// Hyperparameters of the motion network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionNetConfig {
    /// Residual masking (DML default: auto-mask).
    pub residual_mask: ResidualMask,
    /// A constant factor on the predicted translations (background and residual), after the
    /// learned scale: 1 in DML.
    pub translation_factor: f64,
}

impl Default for MotionNetConfig {
    fn default() -> Self {
        MotionNetConfig { residual_mask: ResidualMask::AutoMask, translation_factor: 1.0 }
    }
}

fn conv(cin: usize, cout: usize, k: usize, stride: usize, bias: bool, device: &Device) -> Conv2d {
    Conv2dConfig::new([cin, cout], [k, k])
        .with_stride([stride, stride])
        .with_padding(PaddingConfig2d::Same)
        .with_bias(bias)
        .init(device)
}

impl MotionNetConfig {
    /// Builds the network.
    pub fn init(&self, device: &Device) -> MotionNet {
        let mut encoder = Vec::new();
        let mut cin = MOTION_INPUT_CHANNELS;
        for &cout in &MOTION_ENCODER_CHANNELS {
            encoder.push(conv(cin, cout, 3, 2, true, device));
            cin = cout;
        }
        // Refinement levels: conv7, conv6, ..., conv1, then the input itself.
        let mut level_channels: Vec<usize> =
            MOTION_ENCODER_CHANNELS.iter().rev().copied().collect();
        level_channels.push(MOTION_INPUT_CHANNELS);
        let refine = level_channels.iter().map(|&c| RefineBlock::new(c, device)).collect();
        let scale = || Param::from_tensor(Tensor::<1>::from_floats([SCALE_INIT], device));
        MotionNet {
            encoder,
            background_motion: conv(1024, 6, 1, 1, false, device),
            residual_init: conv(6, 3, 1, 1, true, device),
            refine,
            rotation_scale: scale(),
            translation_scale: scale(),
            residual_mask: self.residual_mask,
            translation_factor: self.translation_factor,
        }
    }
}

/// One refinement level (DML `_refine_motion_field`).
#[derive(Module, Debug)]
pub struct RefineBlock {
    /// 3x3, (3 + C) -> m, ReLU.
    pub conv_a: Conv2d,
    /// 3x3, (3 + C) -> m, ReLU.
    pub conv_b1: Conv2d,
    /// 3x3, m -> m, ReLU.
    pub conv_b2: Conv2d,
    /// 1x1, 2m -> 3, no bias, no activation.
    pub bottleneck: Conv2d,
}

impl RefineBlock {
    fn new(level_channels: usize, device: &Device) -> Self {
        let m = level_channels.max(4);
        RefineBlock {
            conv_a: conv(3 + level_channels, m, 3, 1, true, device),
            conv_b1: conv(3 + level_channels, m, 3, 1, true, device),
            conv_b2: conv(m, m, 3, 1, true, device),
            bottleneck: conv(2 * m, 3, 1, 1, false, device),
        }
    }

    /// # Formula
    /// ```text
    /// up = bilinear_resize(field, size(level), align_corners = true);  c = cat(up, level)
    /// field' = up + bottleneck(cat(relu(conv_a(c)), relu(conv_b2(relu(conv_b1(c))))))
    /// ```
    pub fn forward(&self, field: Tensor<4>, level: Tensor<4>) -> Tensor<4> {
        let [_, _, h, w] = level.dims();
        let up = interpolate(
            field,
            InterpolateOptions::new(InterpolateMode::Bilinear)
                .with_output_size([h, w])
                .with_align_corners(true),
        );
        let c = Tensor::cat(vec![up.clone(), level], 1);
        let a = relu(conv2d(&self.conv_a, c.clone()));
        let b = relu(conv2d(&self.conv_b2, relu(conv2d(&self.conv_b1, c))));
        up + conv2d(&self.bottleneck, Tensor::cat(vec![a, b], 1))
    }
}

/// The motion network's prediction for the pair (frame 1 -> frame 2).
#[derive(Debug, Clone)]
pub struct MotionOutput {
    /// `[B, 3]` background rotation (axis-angle, times the rotation scale).
    pub rotation: Tensor<2>,
    /// `[B, 3]` background translation (times the translation scale).
    pub background_translation: Tensor<2>,
    /// `[B, 3, H, W]` residual translation per frame-1 pixel (times the translation scale,
    /// masked per [`ResidualMask`]).
    pub residual_translation: Tensor<4>,
}

/// DML's motion field network.
#[derive(Module, Debug)]
pub struct MotionNet {
    /// Seven 3x3 stride-2 "same" convolutions with ReLU: 8 -> 16 -> ... -> 1024.
    pub encoder: Vec<Conv2d>,
    /// 1x1, 1024 -> 6, no bias, on the spatial mean of the last encoder map.
    pub background_motion: Conv2d,
    /// 1x1, 6 -> 3, with bias: the residual field's starting value.
    pub residual_init: Conv2d,
    /// Refinement from conv7 up to the input resolution (8 levels).
    pub refine: Vec<RefineBlock>,
    /// Learned rotation scale (unconstrained variable).
    pub rotation_scale: Param<Tensor<1>>,
    /// Learned translation scale (unconstrained variable).
    pub translation_scale: Param<Tensor<1>>,
    /// Residual masking.
    #[module(skip)]
    pub residual_mask: ResidualMask,
    /// The constant factor on the translations ([`MotionNetConfig::translation_factor`]).
    #[module(skip)]
    pub translation_factor: f64,
}

impl MotionNet {
    /// # Shapes
    /// - `rgb1`, `rgb2`: `[B, 3, H, W]` in `[0, 1]`; `depth1`, `depth2`: `[B, 1, H, W]`
    ///
    /// # Errors
    /// [`Error::Invalid`] before any computation when shapes are wrong or differ, or H, W are
    /// not multiples of 32.
    ///
    /// # Reference
    /// DML `motion_field_net` (reference-semantics 4.3 items 1-3).
    pub fn forward(
        &self,
        rgb1: Tensor<4>,
        depth1: Tensor<4>,
        rgb2: Tensor<4>,
        depth2: Tensor<4>,
    ) -> Result<MotionOutput> {
        let [b, _, h, w] = rgb1.dims();
        check_input_size("motion net rgb1", rgb1.dims(), 3)?;
        for (what, dims, c) in [
            ("motion net depth1", depth1.dims(), 1),
            ("motion net rgb2", rgb2.dims(), 3),
            ("motion net depth2", depth2.dims(), 1),
        ] {
            if dims != [b, c, h, w] {
                return Err(Error::invalid(
                    what,
                    format!("expected shape {:?}, found {dims:?}", [b, c, h, w]),
                ));
            }
        }
        let input = Tensor::cat(vec![rgb1, depth1, rgb2, depth2], 1);
        let mut levels = Vec::with_capacity(8);
        let mut x = input.clone();
        for conv in &self.encoder {
            x = relu(conv2d(conv, x));
            levels.push(x.clone());
        }
        let bottleneck = x.mean_dim(3).mean_dim(2);
        let background = conv2d(&self.background_motion, bottleneck);
        let mut field = conv2d(&self.residual_init, background.clone());
        levels.reverse();
        levels.push(input);
        for (block, level) in self.refine.iter().zip(levels) {
            field = block.forward(field, level);
        }
        let rotation_scale = constrained(self.rotation_scale.val());
        let translation_scale =
            constrained(self.translation_scale.val()).mul_scalar(self.translation_factor);
        let background = background.reshape([b, 6]);
        let rotation = background.clone().narrow(1, 0, 3) * rotation_scale.reshape([1, 1]);
        let background_translation =
            background.narrow(1, 3, 3) * translation_scale.clone().reshape([1, 1]);
        let mut residual = field * translation_scale.reshape([1, 1, 1, 1]);
        if self.residual_mask == ResidualMask::AutoMask {
            residual = auto_mask_residual(residual);
        }
        Ok(MotionOutput { rotation, background_translation, residual_translation: residual })
    }
}

/// `relu(v - 0.001) + 0.001`.
fn constrained(v: Tensor<1>) -> Tensor<1> {
    relu(v.sub_scalar(SCALE_MIN)).add_scalar(SCALE_MIN)
}

/// DML's auto-mask of the residual translation field.
///
/// # Formula
/// ```text
/// n(p) = ||t(p)||_2 over xyz;  tau = mean of n over batch and pixels;  t' = t * [n > tau]
/// ```
/// # Shapes
/// `[B, 3, H, W] -> [B, 3, H, W]`
///
/// # Reference
/// DML `motion_field_net` `auto_mask` (reference-semantics 4.3 item 3). The mean is reduced
/// dimension by dimension (deterministic on flex).
pub fn auto_mask_residual(residual: Tensor<4>) -> Tensor<4> {
    let norm = residual.clone().powi_scalar(2).sum_dim(1).sqrt();
    let tau = norm.clone().mean_dim(3).mean_dim(2).mean_dim(0);
    let keep = norm.greater(tau).float();
    residual * keep
}
