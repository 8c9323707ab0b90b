//! The burn devices this crate computes on.
//!
//! flex (burn's pure-Rust CPU backend) is the default and the backend of every committed
//! record: it is deterministic across runs and thread counts (see `docs/burn-notes.md` of the
//! project). burn's deprecated ndarray backend is available behind the cargo feature
//! `ndarray`; the goldens are then checked on both, forward values only. The GPU backends are
//! behind the cargo features `cuda` and `wgpu` ([`ComputeDevice`]): the goldens run on every
//! one compiled in, and `reproduce --device` trains on one. Their runs are kept apart from the
//! CPU's (`runs/<group>-<device>/`), because nothing here has measured that they are
//! bit-reproducible (`docs/training.md`, "GPU backends").

pub use burn::tensor::Device;
use burn::tensor::DeviceType;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The default device: flex, without autodiff.
pub fn default_device() -> Device {
    Device::flex()
}

/// The default device with autodiff enabled (for training and gradient tests).
pub fn autodiff_device() -> Device {
    Device::flex().autodiff()
}

/// Where a command computes: the CPU (flex, the default and the records' backend) or a GPU
/// backend that this build compiled in with its cargo feature.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ComputeDevice {
    /// burn's flex backend on the CPU: bit-deterministic, the default.
    #[default]
    Cpu,
    /// burn's CUDA backend (cargo feature `cuda`), the first CUDA device.
    Cuda,
    /// burn's wgpu backend (cargo feature `wgpu`): Vulkan, Metal or DirectX, whichever adapter
    /// wgpu picks first.
    Wgpu,
}

impl ComputeDevice {
    /// Every device kind, in the order `goldens check` prints them.
    pub const ALL: [ComputeDevice; 3] =
        [ComputeDevice::Cpu, ComputeDevice::Cuda, ComputeDevice::Wgpu];

    /// The name on the command line and in folder names (`cpu`, `cuda`, `wgpu`).
    pub const fn name(self) -> &'static str {
        match self {
            ComputeDevice::Cpu => "cpu",
            ComputeDevice::Cuda => "cuda",
            ComputeDevice::Wgpu => "wgpu",
        }
    }

    /// Whether this is the CPU (for `skip_serializing_if`: a CPU run's `config.json` does not
    /// name its device, as before devices could be chosen).
    pub fn is_cpu(&self) -> bool {
        *self == ComputeDevice::Cpu
    }

    /// Whether this build has the backend (the CPU always; a GPU backend with its feature).
    pub const fn compiled_in(self) -> bool {
        match self {
            ComputeDevice::Cpu => true,
            ComputeDevice::Cuda => cfg!(feature = "cuda"),
            ComputeDevice::Wgpu => cfg!(feature = "wgpu"),
        }
    }

    /// The device, without autodiff, after checking that this build has the backend and that
    /// the machine has such a device.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `--device`: the backend is not compiled in (with the cargo
    /// command that adds it), or no device of the kind is found on this machine.
    pub fn device(self) -> Result<Device> {
        let location = format!("--device {}", self.name());
        if !self.compiled_in() {
            return Err(Error::invalid(
                location,
                format!(
                    "expected a backend compiled into this build ({}), found {}: rebuild with \
                     `cargo build --release --features {}`",
                    compiled_names(),
                    self.name(),
                    self.name()
                ),
            ));
        }
        match self {
            ComputeDevice::Cpu => Ok(default_device()),
            gpu => first_device(gpu).ok_or_else(|| {
                Error::invalid(
                    location,
                    format!(
                        "expected a {} device, found none on this machine (the backend is \
                         compiled in; for CUDA the NVIDIA driver's libcuda must load, for wgpu a \
                         Vulkan, Metal or DirectX adapter must be listed)",
                        gpu.name()
                    ),
                )
            }),
        }
    }
}

impl std::fmt::Display for ComputeDevice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The names of the devices this build has, comma-separated.
fn compiled_names() -> String {
    let names: Vec<&str> =
        ComputeDevice::ALL.iter().filter(|d| d.compiled_in()).map(|d| d.name()).collect();
    names.join(", ")
}

/// The first device of a GPU kind that burn lists on this machine (`None` for the CPU and
/// for a backend this build lacks).
#[cfg_attr(not(any(feature = "cuda", feature = "wgpu")), allow(unused_variables))]
fn first_device(kind: ComputeDevice) -> Option<Device> {
    #[allow(unused_mut)]
    let mut types: Vec<DeviceType> = Vec::new();
    #[cfg(feature = "cuda")]
    if kind == ComputeDevice::Cuda {
        types.push(DeviceType::Cuda);
    }
    #[cfg(feature = "wgpu")]
    if kind == ComputeDevice::Wgpu {
        types.push(DeviceType::Wgpu);
    }
    if types.is_empty() {
        return None;
    }
    Device::enumerate(types).into_iter().next()
}

/// A backend the goldens are checked on: its display name and its device, or why it cannot
/// run on this machine.
pub type GoldenBackend = (&'static str, std::result::Result<Device, String>);

/// The backends every golden is checked on: flex, ndarray with its feature, and each GPU
/// backend compiled in (with the reason where this machine has no such device).
pub fn golden_backends() -> Vec<GoldenBackend> {
    #[allow(unused_mut)]
    let mut backends: Vec<GoldenBackend> = vec![("flex", Ok(Device::flex()))];
    #[cfg(feature = "ndarray")]
    {
        #[allow(deprecated)] // the ndarray backend is deprecated upstream; goldens still cover it
        backends.push(("ndarray", Ok(Device::ndarray())));
    }
    for gpu in [ComputeDevice::Cuda, ComputeDevice::Wgpu] {
        if gpu.compiled_in() {
            backends.push((gpu.name(), gpu.device().map_err(|e| e.to_string())));
        }
    }
    backends
}
