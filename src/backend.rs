//! The burn devices this crate computes on.
//!
//! flex (burn's pure-Rust CPU backend) is the default and the only backend used for training:
//! it is deterministic across runs and thread counts (see `docs/burn-notes.md` of the
//! project). burn's deprecated ndarray backend is available behind the cargo feature
//! `ndarray`; the goldens are then checked on both, forward values only.

pub use burn::tensor::Device;

/// The default device: flex, without autodiff.
pub fn default_device() -> Device {
    Device::flex()
}

/// The default device with autodiff enabled (for training and gradient tests).
pub fn autodiff_device() -> Device {
    Device::flex().autodiff()
}

/// The backends every golden is checked on, with a display name.
pub fn golden_backends() -> Vec<(&'static str, Device)> {
    #[allow(unused_mut)]
    let mut backends = vec![("flex", Device::flex())];
    #[cfg(feature = "ndarray")]
    {
        #[allow(deprecated)] // the ndarray backend is deprecated upstream; goldens still cover it
        backends.push(("ndarray", Device::ndarray()));
    }
    backends
}
