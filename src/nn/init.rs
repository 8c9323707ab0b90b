//! Seeded parameter initialisation from the crate's ChaCha8 streams, and parameter checksums.
//!
//! burn initialises parameters lazily from the device's one global RNG, so a model's values
//! depend on what else in the process draws from that RNG, and in which order parameters are
//! first touched (measured: two builds with the same `device.seed` differed while other tests
//! ran). [`SeededInit::init_seeded`] therefore replaces every parameter with values drawn from
//! its own stream `rng(seed, "nn/init/<stream>/<module path>", 0)`: a parameter's value depends
//! only on the seed, the stream name and its path, never on order or on other threads
//! (DIFFERENCE(network-details)).
//!
//! # Rules (the reference implementations' initialisation)
//! | parameter | value |
//! |---|---|
//! | batch norm `gamma` / `beta` | 1 / 0 (running statistics untouched) |
//! | deformable offsets (`*_offset.*`), brightness head | 0 |
//! | ResNet encoder conv weight | normal(0, sqrt(2 / fan_out)) (torchvision kaiming, fan-out, ReLU) |
//! | other conv weight | uniform(+-1/sqrt(fan_in)) (PyTorch default kaiming-uniform, a = sqrt 5) |
//! | conv bias | uniform(+-1/sqrt(fan_in)) of the preceding weight (PyTorch default) |
//! | motion scales | kept (0.01) |

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::tensor::{Tensor, TensorData};

use crate::determinism::{
    ChecksumManifest, rng, standard_normal, tensor_checksum, uniform_range_f32,
};
use crate::nn::decoder::DepthDecoder;
use crate::nn::efficientnet::EfficientNetEncoder;
use crate::nn::encoder::DepthEncoder;
use crate::nn::motion::MotionNet;
use crate::nn::pose::PoseNet;
use crate::nn::resnet::ResNetEncoder;

/// How convolution weights are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConvInit {
    /// torchvision ResNet: kaiming normal, fan-out, ReLU gain.
    TorchvisionResNet,
    /// PyTorch's `Conv2d` default: kaiming uniform with a = sqrt(5).
    PytorchDefault,
}

/// Replaces every parameter of `module` with values from the crate's seeded streams.
///
/// # Panics
/// If a parameter matches no rule of the module doc (a new layer type needs a rule).
pub fn init_parameters<M: Module>(module: M, seed: u64, stream: &str, conv: ConvInit) -> M {
    let mut mapper =
        SeededMapper { seed, stream: stream.to_string(), conv, path: Vec::new(), fan_in: None };
    module.map(&mut mapper)
}

struct SeededMapper {
    seed: u64,
    stream: String,
    conv: ConvInit,
    path: Vec<String>,
    fan_in: Option<usize>,
}

impl SeededMapper {
    fn draw(&mut self, shape: &[usize]) -> Option<Vec<f32>> {
        let path = self.path.join(".");
        let leaf = self.path.last().map(String::as_str).unwrap_or("");
        let count: usize = shape.iter().product();
        let mut r = rng(self.seed, &format!("nn/init/{}/{path}", self.stream), 0);
        match leaf {
            "running_mean" | "running_var" | "rotation_scale" | "translation_scale" => None,
            "gamma" => Some(vec![1.0; count]),
            "beta" => Some(vec![0.0; count]),
            _ if path.contains("_offset.") || path.contains("brightness") => Some(vec![0.0; count]),
            "weight" if shape.len() == 4 => {
                let fan_in = shape[1] * shape[2] * shape[3];
                self.fan_in = Some(fan_in);
                Some(match self.conv {
                    ConvInit::TorchvisionResNet => {
                        let std = (2.0 / (shape[0] * shape[2] * shape[3]) as f64).sqrt();
                        (0..count).map(|_| (standard_normal(&mut r) * std) as f32).collect()
                    }
                    ConvInit::PytorchDefault => {
                        let bound = (1.0 / fan_in as f64).sqrt() as f32;
                        (0..count).map(|_| uniform_range_f32(&mut r, -bound, bound)).collect()
                    }
                })
            }
            "bias" if shape.len() == 1 => {
                let fan_in = self
                    .fan_in
                    .unwrap_or_else(|| panic!("init_parameters: bias {path} before any weight"));
                let bound = (1.0 / fan_in as f64).sqrt() as f32;
                Some((0..count).map(|_| uniform_range_f32(&mut r, -bound, bound)).collect())
            }
            _ => panic!("init_parameters: no initialisation rule for {path} with shape {shape:?}"),
        }
    }
}

impl ModuleMapper for SeededMapper {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }

    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }

    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let shape = param.lazy_shape().dims::<D>();
        match self.draw(&shape) {
            None => param,
            Some(values) => {
                let device = param.lazy_device();
                let tensor = Tensor::<D>::from_data(TensorData::new(values, shape), &device);
                let id = param.id;
                param.transform_for_load(tensor, id)
            }
        }
    }
}

/// Seeded initialisation of a whole network with the right rule for each part.
pub trait SeededInit: Sized {
    /// Replaces every parameter with values drawn from `(seed, "nn/init/<stream>/<path>")`.
    fn init_seeded(self, seed: u64, stream: &str) -> Self;
}

impl SeededInit for ResNetEncoder {
    fn init_seeded(self, seed: u64, stream: &str) -> Self {
        init_parameters(self, seed, stream, ConvInit::TorchvisionResNet)
    }
}

impl SeededInit for EfficientNetEncoder {
    fn init_seeded(self, seed: u64, stream: &str) -> Self {
        init_parameters(self, seed, stream, ConvInit::PytorchDefault)
    }
}

impl SeededInit for DepthEncoder {
    fn init_seeded(self, seed: u64, stream: &str) -> Self {
        match self {
            DepthEncoder::ResNet(e) => DepthEncoder::ResNet(e.init_seeded(seed, stream)),
            DepthEncoder::EfficientNet(e) => {
                DepthEncoder::EfficientNet(e.init_seeded(seed, stream))
            }
        }
    }
}

impl SeededInit for DepthDecoder {
    fn init_seeded(self, seed: u64, stream: &str) -> Self {
        init_parameters(self, seed, stream, ConvInit::PytorchDefault)
    }
}

impl SeededInit for PoseNet {
    fn init_seeded(self, seed: u64, stream: &str) -> Self {
        PoseNet {
            encoder: self.encoder.init_seeded(seed, &format!("{stream}/encoder")),
            decoder: init_parameters(
                self.decoder,
                seed,
                &format!("{stream}/decoder"),
                ConvInit::PytorchDefault,
            ),
        }
    }
}

impl SeededInit for MotionNet {
    fn init_seeded(self, seed: u64, stream: &str) -> Self {
        init_parameters(self, seed, stream, ConvInit::PytorchDefault)
    }
}

/// Checksums of every float tensor of `module` (parameters and running statistics), keyed
/// by module path (`layer1.0.conv1.weight`).
pub fn parameter_checksums<M: Module>(module: &M) -> ChecksumManifest {
    #[derive(Default)]
    struct Collector {
        path: Vec<String>,
        manifest: ChecksumManifest,
    }
    impl ModuleVisitor for Collector {
        fn enter_module(&mut self, name: &str, _container_type: &str) {
            self.path.push(name.to_string());
        }
        fn exit_module(&mut self, _name: &str, _container_type: &str) {
            self.path.pop();
        }
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.manifest.insert(self.path.join("."), tensor_checksum(&param.val()));
        }
    }
    let mut collector = Collector::default();
    module.visit(&mut collector);
    collector.manifest
}
