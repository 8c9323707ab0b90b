//! The pose network: a two-frame ResNet-18 encoder and monodepth2's pose decoder
//! (reference-semantics 8.1, 8.3), with an optional brightness head (2.5).

use super::conv_kernel::conv2d;
use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{Initializer, PaddingConfig2d};
use burn::tensor::activation::{relu, tanh};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::nn::encoder::check_input_size;
use crate::nn::resnet::{ResNetConfig, ResNetEncoder};

/// monodepth2's output scaling of the pose decoder.
pub const POSE_SCALE: f64 = 0.01;
/// Scaling inside the brightness parameterisation `a = exp(0.01 x)`, `b = 0.01 tanh(y)`: a
/// harness choice, exactly `a = 1`, `b = 0` at the start (DIFFERENCE(brightness-exp-tanh)).
pub const BRIGHTNESS_SCALE: f64 = 0.01;
/// Frames stacked at the pose encoder's input.
pub const POSE_FRAMES: usize = 2;

/// Whether the pose net also predicts an affine brightness transform per frame pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BrightnessHead {
    /// Pose only.
    Absent,
    /// `a = exp(0.01 x)`, `b = 0.01 tanh(y)` from a zero-initialised 1x1 convolution on the
    /// decoder's last hidden features, spatially averaged: exactly `a = 1`, `b = 0` at start.
    Affine,
}

/// Hyperparameters of the pose net.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseNetConfig {
    /// The encoder (ResNet-18 on two frames in the paper).
    pub encoder: ResNetConfig,
    /// Optional brightness head.
    pub brightness: BrightnessHead,
    /// The scale `s` of `a = exp(s x)`, `b = s tanh(y)` ([`BRIGHTNESS_SCALE`] unless
    /// [`PoseNetConfig::with_brightness_scale`] says otherwise).
    pub brightness_scale: f64,
    /// The factor `k` on the predicted translation, `t = k 0.01 p[3:6]` (1 unless
    /// [`PoseNetConfig::with_translation_scale`] says otherwise).
    pub translation_scale: f64,
}

impl Default for PoseNetConfig {
    fn default() -> Self {
        PoseNetConfig {
            encoder: ResNetConfig::resnet18().with_input_images(POSE_FRAMES),
            brightness: BrightnessHead::Absent,
            brightness_scale: BRIGHTNESS_SCALE,
            translation_scale: 1.0,
        }
    }
}

impl PoseNetConfig {
    /// The paper's pose net with the given brightness head.
    pub fn new(brightness: BrightnessHead) -> Self {
        PoseNetConfig { brightness, ..Default::default() }
    }

    /// The same net with the brightness scale `scale`.
    ///
    /// # Panics
    /// Unless `scale` is finite and positive.
    pub fn with_brightness_scale(mut self, scale: f64) -> Self {
        self.brightness_scale = positive("with_brightness_scale", scale);
        self
    }

    /// The same net with the translation factor `factor`.
    ///
    /// # Panics
    /// Unless `factor` is finite and positive.
    pub fn with_translation_scale(mut self, factor: f64) -> Self {
        self.translation_scale = positive("with_translation_scale", factor);
        self
    }

    /// Builds encoder and decoder.
    ///
    /// # Panics
    /// If the encoder config does not take two frames.
    pub fn init(&self, device: &Device) -> PoseNet {
        assert_eq!(
            self.encoder.input_images, POSE_FRAMES,
            "PoseNetConfig: the encoder must take 2 frames"
        );
        let encoder = self.encoder.init(device);
        let cin = encoder.num_ch_enc[4];
        let decoder = PoseDecoder {
            brightness_scale: self.brightness_scale,
            translation_scale: self.translation_scale,
            ..PoseDecoder::new(cin, self.brightness, device)
        };
        PoseNet { encoder, decoder }
    }
}

/// `value` when it is finite and positive.
///
/// # Panics
/// Otherwise, naming `what`.
fn positive(what: &str, value: f64) -> f64 {
    assert!(
        value.is_finite() && value > 0.0,
        "{what}: expected a finite positive value, found {value}"
    );
    value
}

fn conv(cin: usize, cout: usize, k: usize, device: &Device) -> Conv2d {
    let pad = k / 2;
    Conv2dConfig::new([cin, cout], [k, k])
        .with_padding(PaddingConfig2d::Explicit(pad, pad, pad, pad))
        .init(device)
}

/// monodepth2 `PoseDecoder` (one input feature, two predicted frames of which the first is
/// used) plus the optional brightness head.
#[derive(Module, Debug)]
pub struct PoseDecoder {
    /// 1x1, C -> 256, ReLU.
    pub squeeze: Conv2d,
    /// 3x3, 256 -> 256, ReLU.
    pub pose0: Conv2d,
    /// 3x3, 256 -> 256, ReLU.
    pub pose1: Conv2d,
    /// 1x1, 256 -> 12 (two 6-DoF predictions).
    pub pose2: Conv2d,
    /// 1x1, 256 -> 2 on `pose1`'s output, zero-initialised (brightness x, y).
    pub brightness: Option<Conv2d>,
    /// The scale of `a = exp(s x)`, `b = s tanh(y)`: a constant, not a parameter.
    #[module(skip)]
    pub brightness_scale: f64,
    /// The factor on the predicted translation: a constant, not a parameter.
    #[module(skip)]
    pub translation_scale: f64,
}

impl PoseDecoder {
    fn new(cin: usize, brightness: BrightnessHead, device: &Device) -> Self {
        PoseDecoder {
            squeeze: conv(cin, 256, 1, device),
            pose0: conv(256, 256, 3, device),
            pose1: conv(256, 256, 3, device),
            pose2: conv(256, 6 * POSE_FRAMES, 1, device),
            brightness: match brightness {
                BrightnessHead::Absent => None,
                BrightnessHead::Affine => Some(
                    Conv2dConfig::new([256, 2], [1, 1])
                        .with_initializer(Initializer::Zeros)
                        .init(device),
                ),
            },
            brightness_scale: BRIGHTNESS_SCALE,
            translation_scale: 1.0,
        }
    }

    /// # Shapes
    /// `f4`: `[B, C, h, w]` -> pose `[B, 6]` (first prediction), brightness `[B, 2]` (x, y).
    pub fn forward(&self, f4: Tensor<4>) -> (Tensor<2>, Option<Tensor<2>>) {
        let batch = f4.dims()[0];
        let x = relu(conv2d(&self.squeeze, f4));
        let x = relu(conv2d(&self.pose0, x));
        let hidden = relu(conv2d(&self.pose1, x));
        let spatial_mean = |t: Tensor<4>| {
            let channels = t.dims()[1];
            t.mean_dim(3).mean_dim(2).reshape([batch, channels])
        };
        let pose = spatial_mean(conv2d(&self.pose2, hidden.clone())).mul_scalar(POSE_SCALE);
        let pose = pose.narrow(1, 0, 6);
        let brightness = self.brightness.as_ref().map(|conv| spatial_mean(conv2d(conv, hidden)));
        (pose, brightness)
    }
}

/// The affine brightness transform of one frame pair: `I' = a * I + b`.
#[derive(Debug, Clone)]
pub struct Brightness {
    /// `[B, 1]`, `a = exp(s x) > 0`.
    pub a: Tensor<2>,
    /// `[B, 1]`, `b = s tanh(y)`.
    pub b: Tensor<2>,
}

/// The pose net's prediction for one frame pair (first frame -> second frame).
#[derive(Debug, Clone)]
pub struct PoseOutput {
    /// `[B, 3]` axis-angle rotation.
    pub axis_angle: Tensor<2>,
    /// `[B, 3]` translation.
    pub translation: Tensor<2>,
    /// Brightness transform, when configured.
    pub brightness: Option<Brightness>,
}

/// ResNet-18 two-frame encoder plus pose decoder.
#[derive(Module, Debug)]
pub struct PoseNet {
    /// Multi-image encoder (6 input channels).
    pub encoder: ResNetEncoder,
    /// Pose decoder.
    pub decoder: PoseDecoder,
}

impl PoseNet {
    /// Predicts the relative pose of a frame pair given in temporal order (monodepth2 feeds
    /// `(I_{-1}, I_0)` and `(I_0, I_{+1})` and inverts the first).
    ///
    /// # Formula
    /// ```text
    /// p = 0.01 * mean_hw(pose2(relu(pose1(relu(pose0(relu(squeeze(f4(cat(I1, I2))))))))))[:6]
    /// axis_angle = p[0:3], translation = k * p[3:6]
    /// a = exp(s * mean_hw(conv_b(h))[0]), b = s * tanh(mean_hw(conv_b(h))[1])
    /// ```
    /// with `k` the translation factor (1 unless configured) and `s` the brightness scale
    /// (0.01, [`BRIGHTNESS_SCALE`], unless configured).
    /// # Shapes
    /// - `first`, `second`: `[B, 3, H, W]` in `[0, 1]`, H and W multiples of 32
    ///
    /// # Errors
    /// [`crate::Error::Invalid`] before any computation when a shape is wrong or the two
    /// frames differ in shape.
    ///
    /// # Reference
    /// monodepth2 `PoseDecoder` (reference-semantics 8.3); brightness: 2.5 (harness choice,
    /// not the public ports' `0.01 * softplus`).
    pub fn forward(&self, first: Tensor<4>, second: Tensor<4>) -> Result<PoseOutput> {
        check_input_size("pose net first frame", first.dims(), 3)?;
        check_input_size("pose net second frame", second.dims(), 3)?;
        if first.dims() != second.dims() {
            return Err(crate::Error::invalid(
                "pose net input",
                format!("frames differ in shape: {:?} vs {:?}", first.dims(), second.dims()),
            ));
        }
        let batch = first.dims()[0];
        let features = self.encoder.forward(Tensor::cat(vec![first, second], 1));
        let f4 = features.into_iter().nth(4).expect("five features");
        let (pose, brightness) = self.decoder.forward(f4);
        let scale = self.decoder.brightness_scale;
        let brightness = brightness.map(|xy| Brightness {
            a: xy.clone().narrow(1, 0, 1).mul_scalar(scale).exp(),
            b: tanh(xy.narrow(1, 1, 1)).mul_scalar(scale),
        });
        Ok(PoseOutput {
            axis_angle: pose.clone().narrow(1, 0, 3).reshape([batch, 3]),
            translation: pose
                .narrow(1, 3, 3)
                .reshape([batch, 3])
                .mul_scalar(self.decoder.translation_scale),
            brightness,
        })
    }
}
