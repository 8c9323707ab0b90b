//! Loading ImageNet state dicts exported from PyTorch into the depth and pose encoders:
//! torchvision's ResNets and efficientnet_pytorch's EfficientNets, from `.pth` (zip or legacy
//! pickle) or `.safetensors` files ([`WeightFormat`]).
//!
//! # Key mapping (torchvision -> ours)
//! | torchvision | ours |
//! |---|---|
//! | `*.bn*.weight`, `*.bn*.bias`, `downsample.1.weight/bias` | `gamma`, `beta` |
//! | `*.running_mean`, `*.running_var` | same |
//! | `layerN.i.downsample.0.*` / `downsample.1.*` | `layerN.i.downsample.conv.*` / `.bn.*` |
//! | `fc.*`, `*.num_batches_tracked` | ignored |
//!
//! # Key mapping (efficientnet_pytorch -> ours)
//! Every path segment loses its leading `_` (`_blocks.3._depthwise_conv.weight` ->
//! `blocks.3.depthwise_conv.weight`); batch norms map as above; `_fc.*` and
//! `num_batches_tracked` are ignored.
//!
//! A multi-image encoder receives the one-image `conv1.weight` repeated N times along input
//! channels and divided by N (monodepth2 `resnet_multiimage_input`). A deformable encoder keeps
//! its zero offsets (not in torchvision files). Any other missing key, any unexpected key and
//! any shape mismatch is an error that names every offending key.

use std::path::Path;

use burn::store::{ApplyError, ModuleSnapshot, ModuleStore, PathFilter};
use burn::tensor::Tensor;

use crate::error::{Error, Result};
use crate::nn::efficientnet::EfficientNetEncoder;
use crate::nn::encoder::DepthEncoder;
use crate::nn::resnet::ResNetEncoder;
pub use crate::nn::weights_store::{WeightFormat, WeightsStore};

/// What a load did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LoadReport {
    /// Module paths that received a tensor.
    pub applied: Vec<String>,
    /// Module paths kept at their initial value by design (deformable offsets).
    pub kept: Vec<String>,
    /// File keys ignored by design (`fc.*`, `num_batches_tracked`).
    pub ignored: Vec<String>,
}

/// Problems of one kind listed in an error message before "... and N more".
const MAX_LISTED: usize = 12;

const DOWNSAMPLE_REMAP: [(&str, &str); 2] =
    [(r"\.downsample\.0\.", ".downsample.conv."), (r"\.downsample\.1\.", ".downsample.bn.")];

/// efficientnet_pytorch's attribute names start with `_` (`_blocks.3._bn1.weight`); ours
/// do not (`blocks.3.bn1.weight`).
const EFFICIENTNET_REMAP: [(&str, &str); 1] = [(r"(^|\.)_", "${1}")];

fn not_conv1(path: &str, _container: &str) -> bool {
    path != "conv1.weight"
}

/// Loads a state dict into a depth encoder: torchvision's layout for the (deformable)
/// ResNets ([`load_torchvision_resnet`]), efficientnet_pytorch's for the EfficientNets
/// ([`load_efficientnet_pytorch`]).
///
/// # Errors
/// As the loader of the encoder's family.
pub fn load_depth_encoder(
    encoder: DepthEncoder,
    path: &Path,
) -> Result<(DepthEncoder, LoadReport)> {
    match encoder {
        DepthEncoder::ResNet(e) => {
            load_torchvision_resnet(e, path).map(|(e, r)| (DepthEncoder::ResNet(e), r))
        }
        DepthEncoder::EfficientNet(e) => {
            load_efficientnet_pytorch(e, path).map(|(e, r)| (DepthEncoder::EfficientNet(e), r))
        }
    }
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
    let multi = encoder.input_images > 1;
    let filter = multi.then(|| PathFilter::new().with_predicate(not_conv1));
    let mut store = WeightsStore::open(path, &DOWNSAMPLE_REMAP, filter)?;
    let description = format!(
        "a ResNet encoder with channels {:?} (module paths; downsample.0/1 shown as \
         downsample.conv/bn)",
        encoder.num_ch_enc
    );
    let (mut encoder, mut problems, report) = apply(&mut store, encoder, path)?;
    if multi && problems.unusable.is_empty() {
        match conv1_for_multi_image(&mut store, &encoder, path) {
            Ok(weight) => encoder.conv1.weight = burn::module::Param::from_tensor(weight),
            Err(message) => problems.misshaped.push(message),
        }
    }
    refuse_problems(problems, path, &description)?;
    let mut report = report;
    if multi {
        report.applied.push("conv1.weight".to_string());
        report.applied.sort();
    }
    Ok((encoder, report))
}

/// Loads an efficientnet_pytorch `EfficientNet` state dict into `encoder` (the same
/// variant, any width): `_conv_stem`, `_bn0`, `_blocks.N.*`, `_conv_head` and `_bn1` load,
/// `_fc.*` and `num_batches_tracked` are ignored.
///
/// # Errors
/// - [`Error::Io`] / [`Error::Parse`] when the file cannot be read.
/// - [`Error::Invalid`] naming the file and every missing, unexpected or mis-shaped key.
pub fn load_efficientnet_pytorch(
    encoder: EfficientNetEncoder,
    path: &Path,
) -> Result<(EfficientNetEncoder, LoadReport)> {
    let mut store = WeightsStore::open(path, &EFFICIENTNET_REMAP, None)?;
    let description = format!(
        "an EfficientNet encoder with {} blocks and channels {:?} (module paths, without \
         efficientnet_pytorch's leading underscores)",
        encoder.blocks.len(),
        encoder.num_ch_enc
    );
    let (encoder, problems, report) = apply(&mut store, encoder, path)?;
    refuse_problems(problems, path, &description)?;
    Ok((encoder, report))
}

fn ignored_key(key: &str) -> bool {
    key.starts_with("fc.") || key.ends_with("num_batches_tracked")
}

/// What does not fit, by kind (each sorted).
#[derive(Debug, Default)]
struct Problems {
    missing: Vec<String>,
    unexpected: Vec<String>,
    misshaped: Vec<String>,
    unusable: Vec<String>,
}

/// The file's tensors that cannot be loaded as they are, each named with why: another dtype
/// than float32 (float16 and bfloat16 included: convert the file with
/// `{k: v.float() for k, v in state_dict.items()}`), or a NaN or infinite value. Keys
/// ignored by design ([`ignored_key`]) are not looked at.
fn unusable_tensors(store: &mut WeightsStore, path: &Path) -> Result<Vec<String>> {
    let tensors = store
        .get_all_tensors()
        .map_err(|e| Error::parse(path, format!("reading the state dict: {e}")))?;
    let mut unusable = Vec::new();
    for (name, tensor) in tensors {
        if ignored_key(name) {
            continue;
        }
        if tensor.dtype != burn::tensor::DType::F32 {
            unusable.push(format!(
                "{name}: expected float32, found {:?} (convert the file to float32)",
                tensor.dtype
            ));
            continue;
        }
        let data = burn::store::bridge::to_data(tensor)
            .map_err(|e| Error::parse(path, format!("{name}: {e}")))?;
        let values =
            data.as_slice::<f32>().map_err(|e| Error::parse(path, format!("{name}: {e:?}")))?;
        let bad = values.iter().filter(|v| !v.is_finite()).count();
        if bad > 0 {
            unusable.push(format!(
                "{name}: expected finite values, found {bad} NaN or infinite of {}",
                values.len()
            ));
        }
    }
    Ok(unusable)
}

fn apply<M: ModuleSnapshot>(
    store: &mut WeightsStore,
    mut module: M,
    path: &Path,
) -> Result<(M, Problems, LoadReport)> {
    // Before any tensor reaches the module: a float16 tensor would reach a float32 kernel,
    // a NaN would surface only as a diverged run.
    let mut problems = Problems { unusable: unusable_tensors(store, path)?, ..Problems::default() };
    if !problems.unusable.is_empty() {
        return Ok((module, problems, LoadReport::default()));
    }
    let result = module
        .load_from(store)
        .map_err(|e| Error::parse(path, format!("reading the state dict: {e}")))?;
    for error in &result.errors {
        problems.misshaped.push(match error {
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
            problems.missing.push(missing.clone());
        }
    }
    let mut ignored = Vec::new();
    for unused in &result.unused {
        if ignored_key(unused) {
            ignored.push(unused.clone());
        } else {
            problems.unexpected.push(unused.clone());
        }
    }
    problems.missing.sort();
    problems.unexpected.sort();
    problems.misshaped.sort();
    let mut applied = result.applied.clone();
    applied.sort();
    kept.sort();
    ignored.sort();
    Ok((module, problems, LoadReport { applied, kept, ignored }))
}

/// An [`Error::Invalid`] naming `path`, counting the problems of each kind and listing the
/// first [`MAX_LISTED`] of each, if there are any.
fn refuse_problems(problems: Problems, path: &Path, description: &str) -> Result<()> {
    let kinds = [
        ("missing key", problems.missing),
        ("unexpected key", problems.unexpected),
        ("mis-shaped key", problems.misshaped),
        ("unusable tensor", problems.unusable),
    ];
    let total: usize = kinds.iter().map(|(_, list)| list.len()).sum();
    if total == 0 {
        return Ok(());
    }
    let counts: Vec<String> =
        kinds.iter().map(|(kind, list)| format!("{} {kind}(s)", list.len())).collect();
    let mut lines = Vec::new();
    for (kind, list) in &kinds {
        for item in list.iter().take(MAX_LISTED) {
            lines.push(format!("{kind} {item}"));
        }
        if list.len() > MAX_LISTED {
            lines.push(format!("... and {} more {kind}(s)", list.len() - MAX_LISTED));
        }
    }
    Err(Error::invalid(
        path.display().to_string(),
        format!(
            "the state dict does not fit {description}: {}:\n  {}",
            counts.join(", "),
            lines.join("\n  ")
        ),
    ))
}

/// `conv1.weight` of the file, repeated `input_images` times along input channels and divided
/// by `input_images`.
fn conv1_for_multi_image(
    store: &mut WeightsStore,
    encoder: &ResNetEncoder,
    path: &Path,
) -> std::result::Result<Tensor<4>, String> {
    let n = encoder.input_images;
    let expected = encoder.conv1.weight.lazy_shape().dims::<4>();
    let single = [expected[0], 3, expected[2], expected[3]];
    let tensor = store
        .get_tensor("conv1.weight")
        .map_err(|e| format!("conv1.weight: {e}"))?
        .ok_or_else(|| "conv1.weight: not in the file".to_string())?;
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
