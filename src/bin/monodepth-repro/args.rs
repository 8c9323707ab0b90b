//! The command line's clap types and their conversion into the library's plain options.

use std::path::PathBuf;

use monodepth_repro::backend::ComputeDevice;
use monodepth_repro::data::commands::{DataCommand, DatasetOptions};
use monodepth_repro::data::layout::ImageFormat;
use monodepth_repro::data::profile::{DEFAULT_SEED, Profile, parse_resolution};
use monodepth_repro::results::report::ReportOptions;
use monodepth_repro::train::config::{DEFAULT_RUN_SEED, TrainProfile, TrainingSignal};
use monodepth_repro::train::reproduce::{ReproduceMode, ReproduceOptions};

/// A training profile on the command line ([`TrainProfile`]).
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum TrainProfileArg {
    /// A few steps at the smallest valid resolution (64x64) on the smoke dataset: the tests.
    Smoke,
    /// The reproduction on the mini dataset (224x64, batch 4).
    Mini,
    /// The paper's settings (640x192, batch 12, 20 epochs) for real KITTI on a bigger machine.
    Full,
}

impl From<TrainProfileArg> for TrainProfile {
    fn from(p: TrainProfileArg) -> TrainProfile {
        match p {
            TrainProfileArg::Smoke => TrainProfile::Smoke,
            TrainProfileArg::Mini => TrainProfile::Mini,
            TrainProfileArg::Full => TrainProfile::Full,
        }
    }
}

/// An oracle reference point on the command line ([`TrainingSignal`]).
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ReferenceArg {
    /// The row's loss with the exact camera motion in place of the pose net's.
    ExactPoses,
    /// The row's depth network trained on the true depth (mean absolute log error).
    Supervised,
}

impl From<ReferenceArg> for TrainingSignal {
    fn from(r: ReferenceArg) -> TrainingSignal {
        match r {
            ReferenceArg::ExactPoses => TrainingSignal::ExactPoses,
            ReferenceArg::Supervised => TrainingSignal::SupervisedDepth,
        }
    }
}

/// A synthetic dataset preset on the command line ([`Profile`]).
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum DataProfileArg {
    /// 5 short drives at 96x32: a few seconds; used by the tests.
    Smoke,
    /// The mini reproduction's dataset.
    Mini,
}

impl From<DataProfileArg> for Profile {
    fn from(p: DataProfileArg) -> Profile {
        match p {
            DataProfileArg::Smoke => Profile::Smoke,
            DataProfileArg::Mini => Profile::Mini,
        }
    }
}

/// The arguments of `reproduce` ([`ReproduceOptions`]).
#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Row ids (`M3`, `ResNet-50`, ...); see `--table` for whole tables.
    pub rows: Vec<String>,
    /// Every row of paper table 2 or 3.
    #[arg(long)]
    pub table: Option<u32>,
    /// Run size: smoke (seconds), mini (the reproduction), full (paper settings, real KITTI).
    #[arg(long, value_enum, default_value = "mini")]
    pub profile: TrainProfileArg,
    /// Run seed (initialisation, data order, augmentation, tie noise); runs of another seed
    /// than the default are in runs/<profile>-seed<N>/.
    #[arg(long, default_value_t = DEFAULT_RUN_SEED)]
    pub seed: u64,
    /// Data root (default: data/<preset>-<W>x<H>-seed<N>, generated when missing).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Where runs/<profile>/<row>/ are written.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// Train this many steps (at least 1) instead of the profile's (results go to
    /// runs/<profile>-<N>steps/).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
    /// Continue unfinished runs from their last checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// Train again even if a run directory exists (it is replaced).
    #[arg(long)]
    pub force: bool,
    /// Print the campaign as independent jobs instead of training: one line per row and
    /// seed, each a complete `reproduce` command (with `--resume`), for a job array or any
    /// runner that executes lines (see docs/training.md, "Campaigns on a scheduler").
    #[arg(long)]
    pub plan: bool,
    /// With `--plan`: this many run seeds, from `--seed` upward (`--seed`, `--seed` + 1, ...).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub seeds: u64,
    /// Record the learning curve: evaluate on the validation split at step 0 and every N
    /// steps (and at the end) into the run's curve.csv; training is unchanged by it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub curve_every: Option<u64>,
    /// Train an oracle reference point instead of the paper's self-supervision (synthetic data
    /// only): into runs/<profile>-exact-poses/ or runs/<profile>-supervised/.
    #[arg(long, value_enum)]
    pub reference: Option<ReferenceArg>,
    /// The split files: a folder with train_files.txt, val_files.txt and test_files.txt, or
    /// monodepth2's splits/ folder (eigen_zhou for training and validation, eigen for the
    /// test), or three files TRAIN,VAL,TEST (default: the data root's splits/).
    #[arg(long, value_name = "DIR_OR_FILES")]
    pub split: Option<String>,
    /// How the RGB frames are stored: png (KITTI raw) or jpg (monodepth2's conversion).
    #[arg(long, value_enum, default_value = "png")]
    pub ext: ImageExtArg,
    /// Training resolution WIDTHxHEIGHT (multiples of 32, at least 64) instead of the
    /// profile's; such runs go to runs/<profile>-<W>x<H>/.
    #[arg(long, value_parser = parse_resolution)]
    pub resolution: Option<(u32, u32)>,
    /// Samples per step instead of the profile's (runs/<profile>-b<N>/).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub batch_size: Option<u64>,
    /// ImageNet weights of the depth encoder: a torchvision ResNet or efficientnet_pytorch
    /// EfficientNet state dict (.pth or .safetensors); runs go to runs/<profile>-pretrained/.
    #[arg(long, value_name = "FILE")]
    pub encoder_weights: Option<PathBuf>,
    /// ImageNet weights of the pose encoder (a torchvision ResNet-18 state dict); default
    /// --encoder-weights when the depth encoder is a ResNet-18.
    #[arg(long, value_name = "FILE")]
    pub pose_encoder_weights: Option<PathBuf>,
    /// Where to train: cpu (burn's flex, bit-deterministic, every record's), or a GPU backend
    /// compiled in with its cargo feature (`--features cuda` or `wgpu`); a GPU run goes to
    /// runs/<group>-<device>/ and is not known to be bit-reproducible.
    #[arg(long, value_enum, default_value = "cpu")]
    pub device: DeviceArg,
}

/// A compute device on the command line ([`ComputeDevice`]).
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum DeviceArg {
    /// burn's flex backend on the CPU.
    Cpu,
    /// burn's CUDA backend (cargo feature `cuda`).
    Cuda,
    /// burn's wgpu backend (cargo feature `wgpu`).
    Wgpu,
}

impl From<DeviceArg> for ComputeDevice {
    fn from(d: DeviceArg) -> ComputeDevice {
        match d {
            DeviceArg::Cpu => ComputeDevice::Cpu,
            DeviceArg::Cuda => ComputeDevice::Cuda,
            DeviceArg::Wgpu => ComputeDevice::Wgpu,
        }
    }
}

/// How the RGB frames are stored, on the command line ([`ImageFormat`]).
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ImageExtArg {
    /// `<frame>.png`.
    Png,
    /// `<frame>.jpg`.
    Jpg,
}

impl From<ImageExtArg> for ImageFormat {
    fn from(e: ImageExtArg) -> ImageFormat {
        match e {
            ImageExtArg::Png => ImageFormat::Png,
            ImageExtArg::Jpg => ImageFormat::Jpeg,
        }
    }
}

impl From<ReproduceArgs> for ReproduceOptions {
    fn from(a: ReproduceArgs) -> ReproduceOptions {
        ReproduceOptions {
            rows: a.rows,
            table: a.table,
            profile: a.profile.into(),
            seed: a.seed,
            data: a.data,
            runs: a.runs,
            steps: a.steps,
            resume: a.resume,
            force: a.force,
            mode: if a.plan { ReproduceMode::Plan } else { ReproduceMode::Train },
            seeds: a.seeds,
            curve_every: a.curve_every,
            signal: a.reference.map_or(TrainingSignal::SelfSupervised, TrainingSignal::from),
            split: a.split,
            image_format: a.ext.into(),
            resolution: a.resolution,
            batch_size: a.batch_size.map(|b| b as usize),
            encoder_weights: a.encoder_weights,
            pose_encoder_weights: a.pose_encoder_weights,
            device: a.device.into(),
        }
    }
}

/// The arguments of `report` ([`ReportOptions`]).
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Which runs to report.
    #[arg(long, value_enum, default_value = "mini")]
    pub profile: TrainProfileArg,
    /// Where the runs are (their small files are recorded into `--results` first); default
    /// `runs` when it exists, else the report is made from the records alone. A folder
    /// given here must exist.
    #[arg(long)]
    pub runs: Option<PathBuf>,
    /// Where the committed records of the runs are kept and read from.
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Report the runs made with `reproduce --steps N` (runs/<profile>-<N>steps/).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
    /// Report the runs of this seed (another seed than the default's are in
    /// runs/<profile>-seed<N>/).
    #[arg(long, default_value_t = DEFAULT_RUN_SEED)]
    pub seed: u64,
    /// The markdown file whose results section is replaced.
    #[arg(long, default_value = "REPRODUCING.md")]
    pub out: PathBuf,
    /// Where the scale-ratio plot is written.
    #[arg(long, default_value = "docs")]
    pub figures: PathBuf,
    /// Write `--out` and the plot even when they hold something `report` did not write (a
    /// file without a results section is given one; a file that is not text is replaced).
    #[arg(long)]
    pub force: bool,
    /// Report the runs trained with `reproduce --device` (a GPU's are in
    /// runs/<profile>-<device>/).
    #[arg(long, value_enum, default_value = "cpu")]
    pub device: DeviceArg,
}

impl From<ReportArgs> for ReportOptions {
    fn from(a: ReportArgs) -> ReportOptions {
        ReportOptions {
            profile: a.profile.into(),
            runs: a.runs,
            results: a.results,
            steps: a.steps,
            seed: a.seed,
            out: a.out,
            figures: a.figures,
            force: a.force,
            device: a.device.into(),
        }
    }
}

/// The dataset a command renders: profile, seed and resolution.
#[derive(Debug, clap::Args)]
pub struct DatasetArgs {
    /// Preset.
    #[arg(long, value_enum, default_value = "smoke")]
    pub profile: DataProfileArg,
    /// Dataset seed.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// RGB resolution WIDTHxHEIGHT (multiples of 32); ground truth is twice that.
    #[arg(long, value_parser = parse_resolution)]
    pub resolution: Option<(u32, u32)>,
}

/// `monodepth-repro data <command>`.
#[derive(Debug, clap::Subcommand)]
pub enum DataArgs {
    /// Render a synthetic KITTI-format dataset.
    Generate {
        /// Which dataset.
        #[command(flatten)]
        dataset: DatasetArgs,
        /// Output directory (must not exist, or be empty).
        #[arg(long)]
        out: PathBuf,
    },
    /// Check every file of a dataset against its manifest.json.
    Verify {
        /// Dataset root.
        dir: PathBuf,
    },
    /// Write a few RGB frames, colour-mapped depths and moving-object masks as PNGs.
    Preview {
        /// Which dataset.
        #[command(flatten)]
        dataset: DatasetArgs,
        /// Output directory for the PNGs.
        #[arg(long)]
        out: PathBuf,
        /// Number of drives to preview (one frame each).
        #[arg(long, default_value_t = 4)]
        count: usize,
        /// Frame index to show of each drive.
        #[arg(long, default_value_t = 5)]
        frame: u32,
    },
}

impl From<DatasetArgs> for DatasetOptions {
    fn from(a: DatasetArgs) -> DatasetOptions {
        DatasetOptions { profile: a.profile.into(), seed: a.seed, resolution: a.resolution }
    }
}

impl From<DataArgs> for DataCommand {
    fn from(a: DataArgs) -> DataCommand {
        match a {
            DataArgs::Generate { dataset, out } => {
                DataCommand::Generate { dataset: dataset.into(), out }
            }
            DataArgs::Verify { dir } => DataCommand::Verify { dir },
            DataArgs::Preview { dataset, out, count, frame } => {
                DataCommand::Preview { dataset: dataset.into(), out, count, frame }
            }
        }
    }
}
