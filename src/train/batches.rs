//! A run's data as batches: a split's samples as frame triplets at the row's resolution, and
//! the frames and oracle of one training step, a function of the seed and the step alone.

use std::path::Path;

use burn::tensor::Device;

use crate::data::loader::{AugmentMode, FrameSet, KittiDataset, LoaderOptions, epoch_batches};
use crate::error::Result;
use crate::train::config::TrainConfig;
use crate::train::step::{Oracle, StepFrames};
use crate::train::supervision::Supervision;

/// The samples of `split` (a split file of `root`) as frame triplets at the row's resolution:
/// how a run reads its training split, and the truth diagnostics their test split.
///
/// # Errors
/// A missing or malformed split file or dataset.
pub fn triplets(config: &TrainConfig, root: &Path, split: &Path) -> Result<KittiDataset> {
    let (width, height) = config.resolution;
    let options = LoaderOptions {
        width,
        height,
        frames: FrameSet::Triplet,
        images: config.data.image_format,
    };
    KittiDataset::open(root, split, options)
}

/// The frames and the oracle of training step `step`: its batch of the epoch's shuffled order,
/// augmented as in training, a function of the seed and the step alone.
///
/// # Errors
/// An image that cannot be read, or an oracle's truth that is missing.
///
/// # Panics
/// If `train` holds fewer samples than one batch ([`crate::train::run::run_row_in`] refuses such a split first).
pub fn step_frames(
    train: &KittiDataset,
    supervision: &Supervision,
    config: &TrainConfig,
    step: u64,
    device: &Device,
) -> Result<(StepFrames, Oracle)> {
    let per_epoch = (train.len() / config.batch_size) as u64;
    assert!(per_epoch > 0, "a training split of at least one batch");
    let epoch = step / per_epoch;
    let batches = epoch_batches(config.seed, epoch, train.len(), config.batch_size);
    let indices = &batches[(step % per_epoch) as usize];
    let batch = train.batch(indices, config.seed, epoch, AugmentMode::Train, device)?;
    let oracle = supervision.oracle(train, &batch, device)?;
    Ok((StepFrames { color: batch.color, color_aug: batch.color_aug }, oracle))
}
