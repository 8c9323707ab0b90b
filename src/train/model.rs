//! The networks of one run as one module (one optimiser, one checkpoint file): the depth
//! encoder and decoder, the ResNet-18 pose net and, for motion-map rows, the motion net.

use burn::module::Module;
use burn::tensor::{Device, Tensor};

use crate::determinism::{ChecksumManifest, checksum_bytes};
use crate::error::Result;
use crate::nn::init::{SeededInit, parameter_checksums};
use crate::nn::{
    DepthDecoder, DepthDecoderConfig, DepthDecoderOutput, DepthEncoder, MotionNet, MotionNetConfig,
    PoseNet, PoseNetConfig,
};
use crate::train::config::TrainConfig;
use crate::train::plan::MotionTerm;

/// All trainable networks of a run.
#[derive(Module, Debug)]
pub struct Model {
    /// The row's depth encoder.
    pub depth_encoder: DepthEncoder,
    /// The monodepth2 depth decoder.
    pub depth_decoder: DepthDecoder,
    /// ResNet-18 two-frame pose net (with the brightness head for aI + b rows).
    pub pose: PoseNet,
    /// The motion-map net (motion-map rows only).
    pub motion: Option<MotionNet>,
}

impl Model {
    /// Builds every network of `config` on `device` with exactly the heads its
    /// [`TrainConfig::plan`] needs, each parameter drawn from its own ChaCha8 stream of the run
    /// seed (see [`crate::nn::init`]).
    pub fn new(config: &TrainConfig, device: &Device) -> Model {
        let seed = config.seed;
        let depth_encoder = config.encoder_config().init(device).init_seeded(seed, "depth_encoder");
        let plan = &config.plan;
        let depth_decoder =
            DepthDecoderConfig::new(depth_encoder.num_ch_enc(), plan.representation.depth_head())
                .with_uncertainty(plan.uncertainty_channel())
                .init(device)
                .init_seeded(seed, "depth_decoder");
        let depth_decoder = match config.depth_head_start {
            Some(start) => depth_decoder.with_sigmoid_start(start),
            None => depth_decoder,
        };
        let pose = PoseNetConfig::new(plan.brightness_head())
            .with_brightness_scale(plan.brightness_scale())
            .with_translation_scale(config.translation_scale.unwrap_or(1.0))
            .init(device)
            .init_seeded(seed, "pose");
        let motion = match plan.motion {
            MotionTerm::On(_) => {
                let config = MotionNetConfig {
                    translation_factor: config.translation_scale.unwrap_or(1.0),
                    ..MotionNetConfig::default()
                };
                Some(config.init(device).init_seeded(seed, "motion"))
            }
            MotionTerm::Off => None,
        };
        Model { depth_encoder, depth_decoder, pose, motion }
    }

    /// The depth decoder's outputs for images in `[0, 1]`.
    ///
    /// # Errors
    /// If the images' shape is not `[B, 3, H, W]` with H, W multiples of 32 (at least 64).
    pub fn depth(&self, images: Tensor<4>) -> Result<DepthDecoderOutput> {
        let features = self.depth_encoder.forward(images)?;
        self.depth_decoder.forward(&features)
    }

    /// sha256 of the sorted per-tensor checksums of every parameter and running statistic.
    pub fn weights_checksum(&self) -> (String, ChecksumManifest) {
        let manifest = parameter_checksums(self);
        let text: String =
            manifest.entries.iter().map(|(name, sum)| format!("{name} {sum}\n")).collect();
        (checksum_bytes(text.as_bytes()), manifest)
    }
}
