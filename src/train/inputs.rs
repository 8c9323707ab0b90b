//! What a run reads, opened and checked before its folder is created ([`RunInputs::open`]):
//! the data root (generated when missing), the split files, every frame of the training,
//! validation and test splits decoded once, the test split's ground truth, and the memory a
//! step will need. A run refused here writes nothing, so a refusal can neither leave a stub
//! folder nor touch a finished run (docs/training.md, "Concurrent use, kills and bad input").
//! The weights a run starts from are checked where they are loaded
//! ([`crate::nn::weights`]), also before anything is written.

use std::path::PathBuf;

use crate::data::loader::{GroundTruthSource, KittiDataset};
use crate::data::split_files::SplitFiles;
use crate::error::{Error, Result};
use crate::eval::{EvalConfig, check_ground_truth};
use crate::host::HostTensor;
use crate::train::batches::triplets;
use crate::train::config::TrainConfig;
use crate::train::curve::validation_set;
use crate::train::data::prepare_data;
use crate::train::evaluate::test_set;
use crate::train::run_options::{LearningCurve, RunOptions};
use crate::train::supervision::Supervision;

/// Bytes of memory a training step holds per input pixel of its batch (activations of the
/// networks at every scale, the loss's maps and their gradients): the slope of the peak
/// resident memory of `reproduce M3 --profile smoke --steps 2 --batch-size 4` (ResNet-18) at
/// 96x64, 192x128 and 384x128 (1.55, 3.44 and 6.27 GB, 2026-12-25), 26-29 kB per pixel,
/// rounded up. Larger encoders need more, so the estimate refuses only runs that cannot fit.
pub const TRAINING_BYTES_PER_PIXEL: u64 = 30_000;

/// The part of a step's memory that does not grow with the batch (weights, Adam's moments,
/// the program): the same measurement's intercept, about 0.9 GB, rounded up.
pub const TRAINING_FIXED_BYTES: u64 = 1 << 30;

/// The largest number of samples per step `--batch-size` accepts.
pub const MAX_BATCH_SIZE: usize = 256;

/// A run's inputs, opened and checked.
pub(crate) struct RunInputs<'a> {
    /// The run's configuration.
    pub config: &'a TrainConfig,
    /// The data root.
    pub root: PathBuf,
    /// The split files.
    pub splits: SplitFiles,
    /// The training split as frame triplets.
    pub train: KittiDataset,
    /// The test split's target frames.
    pub test: KittiDataset,
    /// The validation split's target frames, when the run records a learning curve.
    pub validation: Option<KittiDataset>,
    /// What the run learns from.
    pub supervision: Supervision,
}

impl<'a> RunInputs<'a> {
    /// Opens the data (generated when missing), the splits, the training, validation and test
    /// sets and what the run learns from, then checks every input before the run writes
    /// anything: the memory a step needs ([`check_memory`]), every frame decoded
    /// ([`KittiDataset::check_frames`]), the test split not empty and its ground truth
    /// evaluable ([`check_ground_truth`]).
    ///
    /// # Errors
    /// The first input that is missing, malformed or out of range, naming its file (and line).
    pub fn open(config: &'a TrainConfig, options: &RunOptions) -> Result<RunInputs<'a>> {
        check_memory(config)?;
        let root = prepare_data(config, options.data_dir.as_deref(), options.progress)?;
        let named = options.splits.is_some();
        let splits = options.splits.clone().unwrap_or_else(|| SplitFiles::of_root(&root));
        let train = triplets(config, &root, &splits.train)?;
        let test = test_set(&root, &splits, config)?;
        if train.len() < config.batch_size {
            return Err(Error::invalid(
                train.split_file().display().to_string(),
                format!(
                    "expected at least {} training samples (one batch), found {}",
                    config.batch_size,
                    train.len()
                ),
            ));
        }
        if test.is_empty() {
            return Err(Error::invalid(
                test.split_file().display().to_string(),
                "expected at least one test image (the run is evaluated on them), found an empty split",
            ));
        }
        // A split file the user names is read, whether or not this run records a curve.
        let validation = match options.curve {
            LearningCurve::Every(_) => Some(validation_set(&root, &splits, config)?),
            LearningCurve::Off if named => {
                crate::data::io::require_regular_file(&splits.val)?;
                None
            }
            LearningCurve::Off => None,
        };
        let supervision = Supervision::open(config, &root)?;
        let inputs = RunInputs { config, root, splits, train, test, validation, supervision };
        inputs.check(options.progress)?;
        Ok(inputs)
    }

    /// Every frame of every split the run reads decoded once, and the test split's ground
    /// truth read and checked.
    fn check(&self, progress: bool) -> Result<()> {
        let mut frames = self.train.check_frames()?;
        if let Some(validation) = &self.validation {
            frames += validation.check_frames()?;
        }
        frames += self.test.check_frames()?;
        let eval = EvalConfig::default();
        for (i, entry) in self.test.entries().iter().enumerate() {
            let map = self.test.ground_truth(i, GroundTruthSource::Velodyne)?;
            let name = format!(
                "{} line {} ({} frame {}): its velodyne scan",
                self.test.split_file().display(),
                entry.line,
                entry.folder,
                entry.frame
            );
            let shape = vec![map.height as usize, map.width as usize];
            check_ground_truth(&HostTensor { shape, data: map.data }, &eval, &name)?;
        }
        if progress {
            eprintln!(
                "{}: checked {frames} frames and {} test scans",
                self.config.row,
                self.test.len()
            );
        }
        Ok(())
    }
}

/// The memory a training step of `config` needs, estimated from its batch's pixels
/// ([`TRAINING_BYTES_PER_PIXEL`]).
pub fn training_bytes(config: &TrainConfig) -> u64 {
    let (width, height) = config.resolution;
    (config.batch_size as u64)
        .saturating_mul(width as u64 * height as u64)
        .saturating_mul(TRAINING_BYTES_PER_PIXEL)
        .saturating_add(TRAINING_FIXED_BYTES)
}

/// Refuses a CPU run whose step would need more memory than the machine has available
/// (`MemAvailable` in /proc/meminfo; not checked where that cannot be read, nor for a GPU
/// backend, whose memory is the device's), before any data is read or allocated.
///
/// # Errors
/// [`Error::Invalid`] naming the resolution and batch size, the estimate and what is
/// available.
pub fn check_memory(config: &TrainConfig) -> Result<()> {
    let Some(available) = available_memory().filter(|_| config.device.is_cpu()) else {
        return Ok(());
    };
    let needed = training_bytes(config);
    if needed <= available {
        return Ok(());
    }
    let gib = |bytes: u64| bytes as f64 / (1u64 << 30) as f64;
    Err(Error::invalid(
        "--resolution/--batch-size",
        format!(
            "a step of row {} at {}x{} with batch {} needs about {:.1} GiB of memory, and this machine has {:.1} GiB available: lower the resolution or the batch size",
            config.row,
            config.resolution.0,
            config.resolution.1,
            config.batch_size,
            gib(needed),
            gib(available)
        ),
    ))
}

/// `MemAvailable` of /proc/meminfo in bytes, where it can be read.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}
