//! The post-training pass over the test split's triplets: one forward of the trained
//! networks per batch of `eval_batch_size` targets (in validation mode, unaugmented, without
//! tie noise), handed to every measurer that reads the networks' outputs: what the
//! components did ([`crate::train::components`]) and the masks against the truth
//! ([`crate::train::mask_truth`]). The metrics read the test set's own predictions
//! ([`crate::train::evaluate::predict`]: the depth network alone, on the test frames with
//! their ground truth).

use burn::tensor::Device;

use crate::data::loader::{AugmentMode, KittiDataset};
use crate::error::Result;
use crate::train::config::TrainConfig;
use crate::train::model::Model;
use crate::train::step::{Oracle, StepFrames, StepOutputs, forward};

/// A measurement fed batch by batch.
pub trait TestMeasure {
    /// One batch: the indices of its targets in `triplets`, its frames and the forward's
    /// outputs.
    ///
    /// # Errors
    /// A truth file of the batch that cannot be read, or outputs the measurement cannot use.
    fn add(
        &mut self,
        triplets: &KittiDataset,
        chunk: &[usize],
        frames: &StepFrames,
        out: &StepOutputs,
        device: &Device,
    ) -> Result<()>;
}

/// Runs `model` once over `triplets` and feeds each batch to every one of `measures` (none:
/// nothing is computed).
///
/// # Errors
/// A frame that cannot be read, a failing forward, or a measure's error.
pub fn test_pass(
    model: &Model,
    config: &TrainConfig,
    triplets: &KittiDataset,
    measures: &mut [&mut dyn TestMeasure],
    device: &Device,
) -> Result<()> {
    if measures.is_empty() {
        return Ok(());
    }
    let indices: Vec<usize> = (0..triplets.len()).collect();
    for chunk in indices.chunks(config.eval_batch_size.max(1)) {
        let batch = triplets.batch(chunk, config.seed, 0, AugmentMode::Off, device)?;
        let frames = StepFrames { color: batch.color, color_aug: batch.color_aug };
        let out = forward(model, &config.plan, &frames, config.steps, &Oracle::default())?;
        for measure in measures.iter_mut() {
            measure.add(triplets, chunk, &frames, &out, device)?;
        }
    }
    Ok(())
}
