//! Loading torchvision-style ResNet state dicts (ImageNet weights exported from PyTorch) into
//! the ResNet encoders.
//!
//! # Key mapping (torchvision -> ours)
//! | torchvision | ours |
//! |---|---|
//! | `*.bn*.weight`, `*.bn*.bias`, `downsample.1.weight/bias` | `gamma`, `beta` |
//! | `*.running_mean`, `*.running_var` | same |
//! | `layerN.i.downsample.0.*` / `downsample.1.*` | `layerN.i.downsample.conv.*` / `.bn.*` |
//! | `fc.*`, `*.num_batches_tracked` | ignored |
//!
//! A multi-image encoder receives the one-image `conv1.weight` repeated N times along input
//! channels and divided by N (monodepth2 `resnet_multiimage_input`). A deformable encoder keeps
//! its zero offsets (not in torchvision files). Any other missing key, any unexpected key and
//! any shape mismatch is an error that names every offending key.

use std::path::Path;

use burn::store::{
    ApplyError, ModuleSnapshot, ModuleStore, PathFilter, PyTorchToBurnAdapter, PytorchStore,
    SafetensorsStore,
};
use burn::tensor::Tensor;

use crate::error::{Error, Result};
use crate::nn::resnet::ResNetEncoder;

/// What a load did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadReport {
    /// Module paths that received a tensor.
    pub applied: Vec<String>,
    /// Module paths kept at their initial value by design (deformable offsets).
    pub kept: Vec<String>,
    /// File keys ignored by design (`fc.*`, `num_batches_tracked`).
    pub ignored: Vec<String>,
}

/// File formats the loader reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightFormat {
    /// A safetensors file of a state dict.
    Safetensors,
    /// A `torch.save(state_dict)` file (`.pth` / `.pt`).
    Pytorch,
}

impl WeightFormat {
    /// Chooses by extension: `.safetensors`, else PyTorch pickle.
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some("safetensors") => WeightFormat::Safetensors,
            _ => WeightFormat::Pytorch,
        }
    }
}

/// Problems listed in one error message before "... and N more".
const MAX_LISTED: usize = 25;

const DOWNSAMPLE_REMAP: [(&str, &str); 2] =
    [(r"\.downsample\.0\.", ".downsample.conv."), (r"\.downsample\.1\.", ".downsample.bn.")];

fn not_conv1(path: &str, _container: &str) -> bool {
    path != "conv1.weight"
}

/// Loads a torchvision ResNet state dict into `encoder` (same depth, any width).
///
/// # Errors
/// - [`Error::Io`] / [`Error::Parse`] when the file cannot be read.
/// - [`Error::Invalid`] naming the file and every missing, unexpected or mis-shaped key.
pub fn load_torchvision_resnet(
    encoder: ResNetEncoder,
    path: &Path,
) -> Result<(ResNetEncoder, LoadReport)> {
    if !path.is_file() {
        let source = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        return Err(Error::io(path, "reading weights", source));
    }
    let multi = encoder.input_images > 1;
    match WeightFormat::from_path(path) {
        WeightFormat::Safetensors => {
            let mut store = SafetensorsStore::from_file(path)
                .with_from_adapter(PyTorchToBurnAdapter)
                .validate(false)
                .allow_partial(true);
            for (from, to) in DOWNSAMPLE_REMAP {
                store = store.with_key_remapping(from, to);
            }
            if multi {
                store = store.filter(PathFilter::new().with_predicate(not_conv1));
            }
            apply(store, encoder, path)
        }
        WeightFormat::Pytorch => {
            let mut store = PytorchStore::from_file(path).validate(false).allow_partial(true);
            for (from, to) in DOWNSAMPLE_REMAP {
                store = store.with_key_remapping(from, to);
            }
            if multi {
                store = store.filter(PathFilter::new().with_predicate(not_conv1));
            }
            apply(store, encoder, path)
        }
    }
}

fn ignored_key(key: &str) -> bool {
    key.starts_with("fc.") || key.ends_with("num_batches_tracked")
}

fn apply<S: ModuleStore>(
    mut store: S,
    mut encoder: ResNetEncoder,
    path: &Path,
) -> Result<(ResNetEncoder, LoadReport)> {
    let location = path.display().to_string();
    let result = encoder
        .load_from(&mut store)
        .map_err(|e| Error::parse(path, format!("reading the state dict: {e}")))?;
    // Listed in this order: missing, unexpected, mis-shaped (each sorted).
    let mut missing_keys = Vec::new();
    let mut unexpected_keys = Vec::new();
    let mut problems = Vec::new();
    for error in &result.errors {
        problems.push(match error {
            ApplyError::ShapeMismatch { path, expected, found } => format!(
                "{path}: expected shape {:?}, found {:?}",
                expected.to_vec(),
                found.to_vec()
            ),
            other => format!("{other}"),
        });
    }
    let mut kept = Vec::new();
    for (missing, _) in &result.missing {
        if missing.contains("_offset.") {
            kept.push(missing.clone());
        } else {
            missing_keys.push(format!("missing key {missing}"));
        }
    }
    let mut ignored = Vec::new();
    for unused in &result.unused {
        if ignored_key(unused) {
            ignored.push(unused.clone());
        } else {
            unexpected_keys.push(format!("unexpected key {unused}"));
        }
    }
    problems.sort();
    missing_keys.sort();
    unexpected_keys.sort();
    missing_keys.append(&mut unexpected_keys);
    missing_keys.append(&mut problems);
    let mut problems = missing_keys;
    if encoder.input_images > 1 {
        match conv1_for_multi_image(&mut store, &encoder, path) {
            Ok(weight) => encoder.conv1.weight = burn::module::Param::from_tensor(weight),
            Err(message) => problems.push(message),
        }
    }
    if !problems.is_empty() {
        let total = problems.len();
        if total > MAX_LISTED {
            problems.truncate(MAX_LISTED);
            problems.push(format!("... and {} more", total - MAX_LISTED));
        }
        return Err(Error::invalid(
            location,
            format!(
                "the state dict does not fit a ResNet encoder with channels {:?} \
                 ({total} problem(s); module paths, downsample.0/1 shown as downsample.conv/bn):\n  {}",
                encoder.num_ch_enc,
                problems.join("\n  ")
            ),
        ));
    }
    let mut applied = result.applied.clone();
    if encoder.input_images > 1 {
        applied.push("conv1.weight".to_string());
    }
    applied.sort();
    kept.sort();
    ignored.sort();
    Ok((encoder, LoadReport { applied, kept, ignored }))
}

/// `conv1.weight` of the file, repeated `input_images` times along input channels and divided
/// by `input_images`.
fn conv1_for_multi_image<S: ModuleStore>(
    store: &mut S,
    encoder: &ResNetEncoder,
    path: &Path,
) -> std::result::Result<Tensor<4>, String> {
    let n = encoder.input_images;
    let expected = encoder.conv1.weight.lazy_shape().dims::<4>();
    let single = [expected[0], 3, expected[2], expected[3]];
    let tensor = store
        .get_tensor("conv1.weight")
        .map_err(|e| format!("conv1.weight: {e}"))?
        .ok_or_else(|| "missing key conv1.weight".to_string())?;
    let found: Vec<usize> = tensor.shape.to_vec();
    if found != single {
        return Err(format!(
            "conv1.weight: expected shape {single:?} (one image), found {found:?}"
        ));
    }
    let data = burn::store::bridge::to_data(tensor)
        .map_err(|e| format!("conv1.weight in {}: {e}", path.display()))?;
    let weight = Tensor::<4>::from_data(data, &encoder.conv1.weight.lazy_device());
    Ok(Tensor::cat(vec![weight; n], 1).div_scalar(n as f64))
}
