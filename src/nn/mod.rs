//! Networks of the paper (its section 3.2 and Table 1): the ten depth encoders, the monodepth2
//! depth decoder, the pose network and the motion-map network, as burn modules.
//!
//! # Map
//! | module | what | reference |
//! |---|---|---|
//! | [`resnet`] | ResNet-18/50/101 encoders (torchvision layout), multi-image variant | reference-semantics 8.1 |
//! | [`deformable`] | deformable convolution (DCN without modulation), fast composition | paper 3.2, Zhu et al. |
//! | [`efficientnet`] | EfficientNet-B0/B1/B2/B4 encoders (efficientnet_pytorch layout) | paper 3.2 |
//! | [`elu_kernel`] | the decoder's ELU as one autodiff op (the composition's bits) | - |
//! | [`encoder`] | the ten encoders behind one enum, input validation | paper Table 1 |
//! | [`decoder`] | monodepth2 depth decoder with a depth-representation head | reference-semantics 8.2 |
//! | [`pose`] | ResNet-18 two-frame pose net with an optional brightness head | 8.3, 2.5 |
//! | [`motion`] | motion-map network of Li et al. | 4.3 |
//! | [`conv_kernel`] | a convolution with its own backward (matrix products, col2im) | - |
//! | [`pad_kernel`] | reflection padding as one autodiff op | - |
//! | [`counts`] | parameter and multiply-accumulate counts walked from the modules | Table 1 |
//! | [`weights`] | loading torchvision-style state dicts into the ResNet encoders | - |
//! | [`weights_store`] | one store over the two state-dict formats the loaders read | - |
//! | [`deform_kernel`] | the deformable convolution with its own backward (the default kernel) | - |
//! | [`init`] | seeded, order-fixed parameter initialisation and checksums | - |
//! | [`table1`] | Table 1, ours vs the paper | Table 1 |
//!
//! Every network takes images in `[0, 1]`, NCHW, on any burn device; the device decides whether
//! autodiff is on. Batch norm uses batch statistics when the device has autodiff and the module
//! is not `valid()`, running statistics otherwise (burn's rule).

pub mod conv_kernel;
pub mod counts;
pub mod decoder;
pub mod deform_kernel;
pub mod deformable;
pub mod efficientnet;
pub mod elu_kernel;
pub mod encoder;
pub mod init;
pub mod motion;
pub mod pad_kernel;
pub mod pose;
pub mod resnet;
pub mod table1;
pub mod weights;
pub mod weights_store;

pub use decoder::{
    DepthDecoder, DepthDecoderConfig, DepthDecoderOutput, DepthHead, UncertaintyChannel,
};
pub use deformable::DeformableKernel;
pub use efficientnet::{EfficientNetConfig, EfficientNetEncoder};
pub use encoder::{DepthEncoder, EncoderConfig, EncoderKind, check_input_size};
pub use motion::{MotionNet, MotionNetConfig, MotionOutput};
pub use pose::{BrightnessHead, PoseNet, PoseNetConfig, PoseOutput};
pub use resnet::{ResNetConfig, ResNetEncoder};
