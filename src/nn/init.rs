//! Seeded, order-fixed parameter initialisation and parameter checksums.
//!
//! burn initialises parameters lazily, on first access, drawing from the device's one global
//! RNG. A model built after `device.seed(s)` therefore gets parameters that depend on the
//! order in which code first touches them. [`seeded`] seeds the device, builds the model and
//! immediately visits every parameter in the module's field order, so the draws happen in
//! one fixed order whatever the caller does next.
//!
//! The global RNG is shared: two seeded builds must not run concurrently (tests serialise
//! them with a mutex).

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};

use crate::determinism::{ChecksumManifest, tensor_checksum};

/// Seeds `device`, builds a module with `build` and initialises every parameter in field
/// order.
pub fn seeded<M: Module>(device: &Device, seed: u64, build: impl FnOnce(&Device) -> M) -> M {
    device.seed(seed);
    let module = build(device);
    materialize_parameters(&module);
    module
}

/// Initialises every lazily initialised parameter of `module`, in field order.
pub fn materialize_parameters<M: Module>(module: &M) {
    struct Toucher;
    impl ModuleVisitor for Toucher {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let _ = param.val();
        }
    }
    module.visit(&mut Toucher);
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
