//! ImageNet weights from a user's file: the paper's (and monodepth2's) start for the depth
//! and pose encoders, which the full profile needs and which cannot be downloaded here.
//!
//! `reproduce --encoder-weights FILE` names a torchvision ResNet or efficientnet_pytorch
//! state dict (`.pth`, zip or legacy format, or `.safetensors`) for the depth encoder;
//! `--pose-encoder-weights FILE` one for the pose net's ResNet-18 encoder, which defaults to
//! the depth encoder's file when that is a ResNet-18 too (monodepth2 loads the same ImageNet
//! weights into both). The pose encoder's 6-channel first convolution is the 3-channel one
//! repeated twice and halved, a deformable encoder's offsets start at zero, and the decoders
//! start from the run seed ([`crate::nn::weights`]).
//!
//! Each file enters the run's `config.json` as its path and sha256 ([`WeightsFile`]), so
//! the checksums of a run name the weights it started from; the sha256 is checked again when
//! the file is loaded.

use std::io::Read;
use std::path::Path;

use sha2::{Digest, Sha256};

use crate::error::{Error, Result};
use crate::nn::weights::{load_depth_encoder, load_torchvision_resnet};
use crate::train::config::{EncoderInit, PoseInit, TrainConfig, WeightsFile};
use crate::train::model::Model;

impl WeightsFile {
    /// Reads `path` and records it with the sha256 of its bytes.
    ///
    /// # Errors
    /// [`Error::Io`] naming `path` when it cannot be read.
    pub fn read(path: &Path) -> Result<WeightsFile> {
        Ok(WeightsFile { file: path.display().to_string(), sha256: file_sha256(path)? })
    }
}

/// sha256 of a file's bytes, read in pieces (ImageNet files are 45-180 MB).
fn file_sha256(path: &Path) -> Result<String> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, "reading weights", e))?;
    let mut hasher = Sha256::new();
    let mut buffer = vec![0u8; 1 << 20];
    loop {
        let n = file.read(&mut buffer).map_err(|e| Error::io(path, "reading weights", e))?;
        if n == 0 {
            break;
        }
        hasher.update(&buffer[..n]);
    }
    Ok(hasher.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// The file of `weights`, checked against its recorded sha256.
fn checked(weights: &WeightsFile) -> Result<&Path> {
    let path = Path::new(&weights.file);
    let found = file_sha256(path)?;
    if found != weights.sha256 {
        return Err(Error::invalid(
            weights.file.clone(),
            format!(
                "expected the weights of sha256 {} that the run's config.json names, found sha256 {found} (the file changed since the run started)",
                weights.sha256
            ),
        ));
    }
    Ok(path)
}

/// `model` (freshly built by [`Model::new`]) with the encoders that `config` starts from a
/// file loaded from it; unchanged when neither does.
///
/// # Errors
/// A file that cannot be read, whose sha256 is not the recorded one, or whose state dict does
/// not fit the encoder (every missing, unexpected and mis-shaped key is listed).
pub fn load_pretrained(mut model: Model, config: &TrainConfig) -> Result<Model> {
    if let EncoderInit::Pretrained(weights) = &config.encoder_init {
        let (encoder, _) = load_depth_encoder(model.depth_encoder, checked(weights)?)?;
        model.depth_encoder = encoder;
    }
    if let PoseInit::Pretrained(weights) = &config.pose_init {
        let (encoder, _) = load_torchvision_resnet(model.pose.encoder, checked(weights)?)?;
        model.pose.encoder = encoder;
    }
    Ok(model)
}
