//! Helpers shared by the test modules.

pub mod state_dict;

use std::path::PathBuf;

use burn::tensor::{Device, Tensor, TensorData};
use monodepth_repro::host::HostTensor;

/// The repository root (the crate's manifest directory).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Copies the folder `from` to `to`, recursively (plain files and folders).
pub fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

/// The committed goldens.
pub fn goldens_dir() -> PathBuf {
    repo_root().join("fixtures/goldens")
}

/// A rank-4 tensor on `device`.
pub fn tensor4(shape: [usize; 4], data: Vec<f32>, device: &Device) -> Tensor<4> {
    Tensor::from_data(TensorData::new(data, shape.to_vec()), device)
}

/// The values of a tensor.
pub fn values<const D: usize>(tensor: Tensor<D>) -> Vec<f32> {
    HostTensor::from_tensor(tensor).data
}

/// Runs insta assertions with snapshots stored in the top-level `snapshots/` folder.
#[macro_export]
macro_rules! snapshot {
    ($name:expr, $value:expr) => {
        insta::with_settings!({snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/snapshots"), prepend_module_to_snapshot => false}, {
            insta::assert_snapshot!($name, $value);
        })
    };
}

/// Rounds to `digits` significant digits for snapshots (so they do not pin the last bits).
pub fn round_sig(value: f32, digits: i32) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let magnitude = value.abs().log10().floor() as i32;
    if magnitude < -3 {
        return format!("{value:.*e}", (digits - 1) as usize);
    }
    let decimals = (digits - 1 - magnitude).max(0) as usize;
    format!("{value:.decimals$}")
}
