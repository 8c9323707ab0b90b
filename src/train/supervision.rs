//! What a run learns from ([`TrainingSignal`]): the paper's self-supervision, or one of the
//! two oracles that bound what the mini profile's budget allows - the
//! same networks trained with the exact camera motion in place of the pose net's, or the
//! depth network trained on the ground-truth depth.
//!
//! Both oracles read the synthetic dataset's exact truth ([`GroundTruth`]); real KITTI has
//! none, and a run that asks for an oracle there is refused before it starts.

use std::path::Path;

use burn::tensor::{Device, Tensor};

use crate::data::loader::{Batch, KittiDataset};
use crate::error::{Error, Result};
use crate::ops::reduce::sum_all;
use crate::train::config::{TrainConfig, TrainingSignal};
use crate::train::loss::{LossInputs, LossTerms, loss};
use crate::train::model::Model;
use crate::train::oracle::{GroundTruth, OracleParts, SKY_DEPTH_M};
use crate::train::step::{Oracle, StepFrames, forward, target_depth};

/// One named loss term of a step, in the order of the loss CSV's columns.
pub type NamedTerm = (&'static str, Tensor<1>);

/// The name of the supervised oracle's one loss term.
pub const SUPERVISED_TERM: &str = "supervised_log_l1";

/// The truth a run's signal needs, opened once per run.
pub struct Supervision {
    signal: TrainingSignal,
    truth: Option<GroundTruth>,
}

impl Supervision {
    /// Opens the synthetic truth of the data at `root` when `config`'s signal needs it.
    ///
    /// # Errors
    /// An oracle signal on data without the generator's `dataset.json` (real KITTI).
    pub fn open(config: &TrainConfig, root: &Path) -> Result<Supervision> {
        let truth = match config.signal {
            TrainingSignal::SelfSupervised => None,
            TrainingSignal::ExactPoses | TrainingSignal::SupervisedDepth => {
                Some(GroundTruth::open(root).map_err(|e| {
                    Error::invalid(
                        root.display().to_string(),
                        format!(
                            "the {} reference needs the synthetic dataset's exact truth, which real KITTI has not: {e}",
                            config.signal.name()
                        ),
                    )
                })?)
            }
        };
        Ok(Supervision { signal: config.signal, truth })
    }

    /// The loss CSV's term columns of `config`.
    pub fn term_names(config: &TrainConfig) -> Vec<&'static str> {
        match config.signal {
            TrainingSignal::SupervisedDepth => vec![SUPERVISED_TERM],
            TrainingSignal::SelfSupervised | TrainingSignal::ExactPoses => {
                LossTerms::names(&config.plan)
            }
        }
    }

    /// The exact truth of `batch` (drawn from `dataset`) that the signal puts in place of a
    /// prediction: the camera motion for [`TrainingSignal::ExactPoses`], the target depth for
    /// [`TrainingSignal::SupervisedDepth`], nothing for self-supervision.
    ///
    /// # Errors
    /// A sample that is not a drive of the synthetic dataset.
    pub fn oracle(&self, dataset: &KittiDataset, batch: &Batch, device: &Device) -> Result<Oracle> {
        let parts = match self.signal {
            TrainingSignal::SelfSupervised => return Ok(Oracle::default()),
            TrainingSignal::ExactPoses => OracleParts::Poses,
            TrainingSignal::SupervisedDepth => OracleParts::Depth,
        };
        let truth = self.truth.as_ref().expect("opened for an oracle signal");
        // Metres: the oracles fix the scale that self-supervision leaves free.
        truth.oracle(dataset, batch, parts, 1.0, device)
    }

    /// The loss terms of one step, in [`Supervision::term_names`] order.
    ///
    /// # Errors
    /// As [`forward`] and [`loss`]; an oracle signal without its truth in `oracle`.
    pub fn loss(
        &self,
        model: &Model,
        config: &TrainConfig,
        frames: &StepFrames,
        step: u64,
        oracle: &Oracle,
    ) -> Result<Vec<NamedTerm>> {
        match self.signal {
            TrainingSignal::SupervisedDepth => {
                let truth = oracle.depth.clone().ok_or_else(|| {
                    Error::invalid(
                        "supervised oracle",
                        "expected the batch's true depth, found none",
                    )
                })?;
                let depth = target_depth(model, &config.plan, frames)?;
                Ok(vec![(SUPERVISED_TERM, supervised_depth_loss(&depth, truth))])
            }
            TrainingSignal::SelfSupervised | TrainingSignal::ExactPoses => {
                let outputs = forward(model, &config.plan, frames, step, oracle)?;
                let inputs = LossInputs::for_step(&config.plan, frames, config.seed, step);
                Ok(loss(&config.plan, &outputs, frames, &inputs, step)?.named())
            }
        }
    }
}

/// The sum of `terms` in their order (the same sum as [`LossTerms::total`]).
///
/// # Panics
/// If `terms` is empty.
pub fn total(terms: &[NamedTerm]) -> Tensor<1> {
    terms.iter().map(|(_, t)| t.clone()).reduce(|a, b| a + b).expect("a loss term")
}

/// The supervised oracle's loss: the mean absolute log error of the predicted depth at every
/// scale (each upsampled to full resolution, as the photometric loss sees it) against the
/// true depth, over the pixels with a surface.
///
/// # Formula
/// ```text
/// valid = truth < SKY_DEPTH_M
/// L = (1 / S) sum_s [ sum(valid |ln d_s - ln truth|) / sum(valid) ]
/// ```
/// # Shapes
/// `depth`: S tensors `[B, 1, H, W]`; `truth`: `[B, 1, H, W]`, positive (sky at
/// [`SKY_DEPTH_M`]). Returns `[1]`.
///
/// # Panics
/// If `depth` is empty or a shape differs from `truth`'s.
///
/// # Reference
/// None: a reference point of the harness. The log error is scale-free in the sense that a
/// constant factor shifts it uniformly, like the per-image median scaling of the
/// evaluation.
///
/// # Difference
/// None (the paper has no supervised run).
pub fn supervised_depth_loss(depth: &[Tensor<4>], truth: Tensor<4>) -> Tensor<1> {
    assert!(!depth.is_empty(), "supervised_depth_loss: expected at least one scale");
    let valid = truth.clone().lower_elem(SKY_DEPTH_M).float();
    let log_truth = truth.clone().log();
    // A batch of sky alone (none in the synthetic data) would divide by zero.
    let count = sum_all(valid.clone()).clamp_min(1.0);
    let scales = depth.len();
    depth
        .iter()
        .map(|d| {
            assert_eq!(d.dims(), truth.dims(), "supervised_depth_loss: depth vs truth shape");
            sum_all((d.clone().log() - log_truth.clone()).abs() * valid.clone()) / count.clone()
        })
        .reduce(|a, b| a + b)
        .expect("a scale")
        .div_scalar(scales as f64)
}
