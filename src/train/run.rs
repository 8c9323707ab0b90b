//! One training run of one row: data, networks, the seeded loop with checkpoints and the
//! divergence guard, evaluation, and the outputs in `runs/<profile>/<row>/`.
//!
//! # Outputs (all written atomically)
//! | file | what | checksummed |
//! |---|---|---|
//! | `config.json` | the resolved [`TrainConfig`] | - |
//! | `loss.csv` | step, learning rate, total and every term | - |
//! | `metrics.json` | [`RunMetrics`]: seven metrics, scale ratios, baseline | yes |
//! | `checksums.json` | [`RunChecksums`]: weights, test predictions, metrics file, CPU | - |
//! | `depth_<i>.png` | colour-mapped test predictions | - |
//! | `timing.json` | wall time per phase; wall and CPU time over all invocations (varies run to run; not checksummed) | - |
//! | `diagnostics.json` | [`RunDiagnostics`]: the predictions against the representation's bounds | - |
//! | `curve.csv` | the learning curve, with [`LearningCurve::Every`] ([`crate::train::curve`]) | - |
//! | `checkpoint/` | the last checkpoint (the final one holds the trained weights) | - |

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::Device;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use crate::data::io::write_atomic;
use crate::data::loader::{AugmentMode, FrameSet, KittiDataset, LoaderOptions, epoch_batches};
use crate::data::split_files::SplitFiles;
use crate::determinism::checksum_bytes;
use crate::diagnostics::{DepthBounds, Saturation};
use crate::error::{Error, Result};
use crate::ops::metrics::DepthErrors;
use crate::train::checkpoint::{self, LossRow, RunState};
use crate::train::choices::RunChoices;
use crate::train::components::{ComponentActivity, component_activity};
use crate::train::config::{EncoderInit, PoseInit, TrainConfig};
use crate::train::curve::{
    CurvePoint, curve_csv, curve_point, parse_curve_csv, predictions_saturation, validation_set,
};
use crate::train::data::prepare_data;
use crate::train::evaluate::{RunMetrics, depth_png, predict, run_metrics, test_set};
use crate::train::fingerprint::cpu_fingerprint;
use crate::train::mask_truth::{MaskTruth, mask_truth};
use crate::train::reference::{TruthRegions, layout_prior_errors, truth_regions};
use crate::train::run_dir::RunDir;
use crate::train::spent::{Spent, Stopwatch};
use crate::train::step::{Oracle, StepFrames};
use crate::train::supervision::{NamedTerm, Supervision, total};
use crate::train::warmup::{StartingPoint, initial_model};

pub use crate::train::run_dir::RunChecksums;

/// How a run is carried out (not part of its configuration: none of this changes results).
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The data root; `None`: `data/<preset>-<W>x<H>` under the current directory.
    pub data_dir: Option<PathBuf>,
    /// The split files; `None`: the data root's `splits/{train,val,test}_files.txt`.
    pub splits: Option<SplitFiles>,
    /// Where `<profile>/<row>/` is written.
    pub runs_dir: PathBuf,
    /// Continue from the run directory's last checkpoint.
    pub resume: bool,
    /// Replace an existing run directory.
    pub force: bool,
    /// Stop (as if interrupted) after this many steps, keeping the checkpoint: tests of resume.
    pub stop_after: Option<u64>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Whether checkpoints are written.
    pub checkpoints: Checkpoints,
    /// Whether the run evaluates itself on the validation split as it trains.
    pub curve: LearningCurve,
}

/// Whether a run records its learning curve ([`crate::train::curve`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LearningCurve {
    /// No evaluation before the end.
    Off,
    /// An evaluation on the validation split at step 0 and after every this many steps
    /// (and at the end), appended to `curve.csv`.
    Every(u64),
}

/// Whether a run writes checkpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Checkpoints {
    /// Every `checkpoint_every` steps, at the end, and when stopped (the CLI).
    Periodic,
    /// Never (tests that only need checksums: a motion-map row's checkpoint is ~800 MB).
    Off,
}

/// Wall and CPU times of a run, seconds (not deterministic; kept out of the checksums).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Training steps run by this invocation.
    pub steps_run: u64,
    /// Their wall time.
    pub train_seconds: f64,
    /// Mean wall time per step.
    pub seconds_per_step: f64,
    /// Prediction and metrics.
    pub eval_seconds: f64,
    /// Everything the run spent on its kept steps and its evaluation, over all invocations
    /// (learning-curve evaluations included). `None` in a record written before it was kept
    /// (2026-12-22), or for a run resumed from a checkpoint written before.
    #[serde(default)]
    pub spent: Option<Spent>,
}

/// The content of `diverged.json` ([`RunDir::diverged`]), written when a run stops on a
/// non-finite loss.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Divergence {
    /// The first step whose loss was not finite.
    pub step: u64,
    /// The first non-finite term.
    pub term: String,
    /// Its value as text (`NaN`, `inf`).
    pub value: String,
}

/// The content of `diagnostics.json` ([`RunDir::diagnostics`]): what the test predictions
/// say about the run beyond the metrics (issue 17). Not checksummed: it is a function of the
/// predictions, whose checksum is in `checksums.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunDiagnostics {
    /// The row id.
    pub row: String,
    /// The depths the row's representation can output.
    pub bounds: DepthBounds,
    /// Where the test predictions lie against those bounds.
    pub saturation: Saturation,
    /// The layout prior's metrics on the same test images: the per-pixel mean of the
    /// training ground truth, median-scaled per image ([`crate::train::reference`]).
    pub layout_prior: DepthErrors,
    /// The test predictions' errors on moving objects and near depth edges against the rest
    /// (synthetic data only; `None` on real KITTI).
    pub regions: Option<TruthRegions>,
    /// What the brightness transform, the uncertainty map and the motion map did
    /// ([`crate::train::components`]); absent for rows with none of them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<ComponentActivity>,
    /// Auto-masking, min reprojection and depth consistency against the truth
    /// ([`crate::train::mask_truth`]); absent for rows with none of them, on real KITTI, and
    /// in runs recorded before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masks: Option<MaskTruth>,
}

/// The learning curve of a run being trained: the validation split and the points so far.
struct Curve {
    /// Every how many steps, on which split; `None`: no curve.
    due: Option<(u64, KittiDataset)>,
    points: Vec<CurvePoint>,
    path: PathBuf,
}

impl Curve {
    /// Opens the validation split when the run records a curve; a resumed run keeps the
    /// points up to its checkpoint (later ones are recomputed, with the same values).
    fn start(
        config: &TrainConfig,
        options: &RunOptions,
        root: &Path,
        splits: &SplitFiles,
        run: &RunDir,
        next_step: u64,
    ) -> Result<Curve> {
        let path = run.curve();
        let LearningCurve::Every(every) = options.curve else {
            return Ok(Curve { due: None, points: Vec::new(), path });
        };
        let validation = validation_set(root, splits, config)?;
        let points = if next_step > 0 && path.is_file() {
            let text = String::from_utf8_lossy(&crate::data::io::read(&path)?).into_owned();
            let mut points = parse_curve_csv(&path, &text)?;
            points.retain(|p| p.step <= next_step);
            points
        } else {
            Vec::new()
        };
        Ok(Curve { due: Some((every.max(1), validation)), points, path })
    }

    /// Evaluates after `done` steps on `device` when a point is due there and not yet recorded.
    fn evaluate_due(
        &mut self,
        model: &crate::train::model::Model,
        config: &TrainConfig,
        done: u64,
        device: &Device,
    ) -> Result<()> {
        let Some((every, validation)) = &self.due else {
            return Ok(());
        };
        let due = done.is_multiple_of(*every) || done == config.steps;
        if !due || self.points.iter().any(|p| p.step == done) {
            return Ok(());
        }
        let point = curve_point(&model.valid(), config, validation, done, device)?;
        self.points.push(point);
        write_atomic(&self.path, curve_csv(&self.points).as_bytes())
    }
}

/// The result of [`run_row`](crate::train::prerequisites::run_row) and [`run_row_in`].
#[derive(Debug, Clone)]
pub enum RunStatus {
    /// Trained and evaluated.
    Finished {
        /// The run directory.
        dir: PathBuf,
        /// Its checksums.
        checksums: RunChecksums,
        /// Its metrics.
        metrics: Box<RunMetrics>,
        /// Its wall times.
        timing: Box<Timing>,
    },
    /// Stopped by [`RunOptions::stop_after`] with a checkpoint after `steps` steps.
    Stopped {
        /// Steps done.
        steps: u64,
    },
}

/// `<runs>/<profile>/<row>` (see [`TrainConfig::run_group`]).
pub fn run_dir(runs_dir: &Path, config: &TrainConfig) -> PathBuf {
    runs_dir.join(config.run_group()).join(&config.row)
}

/// Trains and evaluates one run in the run directory `dir` (a row's, or a warm-up's), its
/// networks starting from `start` ([`crate::train::prerequisites::prepare`] trains what it
/// needs first: this function never trains anything but `config`). The caller holds the lock
/// of `dir` (as [`run_row`](crate::train::prerequisites::run_row) and the warm-up's `build_once` do) or is alone.
///
/// Nothing is written into `dir` until the data, the test set and the initial networks
/// are ready: a run refused for bad data (or anything else before training) leaves no
/// folder behind, and a `--force` run refused that way keeps the run it would replace.
///
/// # Errors
/// An existing run directory without `--force`/`--resume`, a bad data directory or
/// manifest, a resumed checkpoint of other settings, a `start` that is not the one the
/// configuration needs, a non-finite loss ([`Error::Diverged`]), or any I/O failure.
pub fn run_row_in(
    config: &TrainConfig,
    options: &RunOptions,
    dir: &Path,
    start: &StartingPoint,
) -> Result<RunStatus> {
    let dir = dir.to_path_buf();
    let run = RunDir::new(&dir);
    check_run_dir(&dir, config, options)?;
    let root = prepare_data(config, options.data_dir.as_deref(), options.progress)?;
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

    let supervision = Supervision::open(config, &root)?;
    // The device once: on a GPU backend each lookup enumerates the machine's devices.
    let eval_device = config.device.device()?;
    let device = eval_device.clone().autodiff();
    let optim = adam(config);
    let resuming = options.resume && !options.force;
    let (mut model, mut optim, mut state) = match checkpoint::latest(&dir) {
        Some(ckpt) if resuming => checkpoint::load(&ckpt, config, optim, &device)?,
        _ => (
            initial_model(config, start, &device)?,
            optim,
            RunState { next_step: 0, losses: Vec::new(), spent: Some(Spent::NONE) },
        ),
    };
    // What the kept steps cost before this invocation, and this invocation's clock.
    let spent_before = state.spent;
    let clock = Stopwatch::start();
    start_run_dir(&dir, config, options)?;
    let mut curve = Curve::start(config, options, &root, &splits, &run, state.next_step)?;
    curve.evaluate_due(&model, config, state.next_step, &eval_device)?;
    let names = Supervision::term_names(config);
    let bar = progress_bar(config, state.next_step, options.progress);
    let started = Instant::now();
    let first_step = state.next_step;
    while state.next_step < config.steps {
        let step = state.next_step;
        let (frames, oracle) = step_frames(&train, &supervision, config, step, &device)?;
        let terms = supervision.loss(&model, config, &frames, step, &oracle)?;
        let values = match finite_terms(config, &dir, step, &terms) {
            Ok(values) => values,
            Err(error) => {
                bar.abandon_with_message(format!("diverged at step {step}"));
                write_atomic(&run.loss(), loss_csv(&names, &state.losses).as_bytes())?;
                if let Error::Diverged { step, term, value, .. } = &error {
                    let record =
                        Divergence { step: *step, term: term.clone(), value: value.to_string() };
                    let json = serde_json::to_vec_pretty(&record).expect("json");
                    write_atomic(&run.diverged(), &json)?;
                }
                return Err(error);
            }
        };
        let total = total(&terms);
        let learning_rate = config.optimizer.learning_rate_at(step);
        let grads = GradientsParams::from_grads(total.backward(), &model);
        model = optim.step(learning_rate, model, grads);
        let total: f64 = values.iter().sum();
        bar.set_message(format!("loss {total:.4}"));
        bar.inc(1);
        state.losses.push(LossRow { step, learning_rate, total, terms: values });
        state.next_step += 1;
        let done = state.next_step;
        let stopping = options.stop_after == Some(done) && done < config.steps;
        curve.evaluate_due(&model, config, done, &eval_device)?;
        if done % config.checkpoint_every == 0 || done == config.steps || stopping {
            if options.checkpoints == Checkpoints::Periodic {
                state.spent = spent_before.map(|before| before.then(clock.elapsed()));
                checkpoint::save(&dir, &model, &optim, &state)?;
            }
            write_atomic(&run.loss(), loss_csv(&names, &state.losses).as_bytes())?;
            if options.progress && !std::io::stderr().is_terminal() {
                // No live bar without a terminal (CI logs): one line per checkpoint instead.
                let per_step = started.elapsed().as_secs_f64() / (done - first_step) as f64;
                eprintln!(
                    "{}: step {done}/{}, loss {total:.4}, {per_step:.2} s/step",
                    config.row, config.steps
                );
            }
        }
        if stopping {
            bar.abandon_with_message(format!("stopped after step {done}"));
            return Ok(RunStatus::Stopped { steps: done });
        }
    }
    let train_seconds = started.elapsed().as_secs_f64();
    bar.finish_with_message("trained; evaluating");

    let eval_started = Instant::now();
    let model = model.valid();
    let predictions = predict(&model, config, &test, &eval_device)?;
    let metrics = run_metrics(config, &test, &predictions)?;
    let metrics_json = serde_json::to_vec_pretty(&metrics).expect("metrics serialise");
    write_atomic(&run.metrics(), &metrics_json)?;
    let diagnostics = RunDiagnostics {
        row: config.row.clone(),
        bounds: config.plan.representation.bounds(),
        saturation: predictions_saturation(config, &predictions),
        layout_prior: layout_prior_errors(&train, &test)?,
        regions: truth_regions(&test, &predictions)?,
        components: component_activity(&model, config, &root, &splits, &eval_device)?,
        masks: mask_truth(&model, config, &root, &splits, &eval_device)?,
    };
    write_atomic(&run.diagnostics(), &serde_json::to_vec_pretty(&diagnostics).expect("json"))?;
    for (i, disp) in predictions.disparity.iter().take(config.depth_pngs).enumerate() {
        write_atomic(&run.depth_png(i), &depth_png(disp)?)?;
    }
    let checksums = RunChecksums {
        weights: model.weights_checksum().0,
        predictions: predictions.checksum(),
        metrics: checksum_bytes(&metrics_json),
        cpu: cpu_fingerprint(),
        depth_encoder_weights: match &config.encoder_init {
            EncoderInit::Pretrained(weights) => Some(weights.sha256.clone()),
            EncoderInit::Seeded | EncoderInit::WarmUp => None,
        },
        pose_encoder_weights: match &config.pose_init {
            PoseInit::Pretrained(weights) => Some(weights.sha256.clone()),
            _ => None,
        },
    };
    let steps_run = config.steps - first_step;
    let timing = Timing {
        steps_run,
        train_seconds,
        seconds_per_step: if steps_run > 0 { train_seconds / steps_run as f64 } else { 0.0 },
        eval_seconds: eval_started.elapsed().as_secs_f64(),
        spent: spent_before.map(|before| before.then(clock.elapsed())),
    };
    write_atomic(&run.timing(), &serde_json::to_vec_pretty(&timing).expect("json"))?;
    write_atomic(&run.checksums(), &serde_json::to_vec_pretty(&checksums).expect("json"))?;
    Ok(RunStatus::Finished { dir, checksums, metrics: Box::new(metrics), timing: Box::new(timing) })
}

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
/// If `train` holds fewer samples than one batch (`run_row_in` refuses such a split first).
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

/// Whether `dir/config.json` holds exactly `config`: `false` for a run of another seed,
/// profile or code version (a configuration this code no longer resolves).
///
/// # Errors
/// If `config.json` cannot be read.
pub fn stored_config_is(dir: &Path, config: &TrainConfig) -> Result<bool> {
    let existing = crate::data::io::read(&RunDir::new(dir).config())?;
    Ok(existing == serde_json::to_vec_pretty(config).expect("config serialises"))
}

/// Whether the run in `dir` is one of this code: its `config.json` equals what its row,
/// profile, seed and steps resolve to now. A run of an older configuration (another code
/// version) or a config.json that does not parse is not current.
///
/// # Errors
/// If `config.json` cannot be read.
pub fn run_is_current(dir: &Path) -> Result<bool> {
    let path = RunDir::new(dir).config();
    // A config.json of another code version may not even parse: then it is not current.
    let Ok(stored) = serde_json::from_slice::<TrainConfig>(&crate::data::io::read(&path)?) else {
        return Ok(false);
    };
    let Ok(mut rows) = crate::train::rows::find_rows(std::slice::from_ref(&stored.row)) else {
        return Ok(false);
    };
    let config = TrainConfig::resolve(&rows.remove(0), stored.profile, stored.seed)?;
    let Ok(config) = RunChoices::of(&stored).apply(config) else {
        return Ok(false);
    };
    stored_config_is(dir, &config)
}

/// Refuses to overwrite a run (without `--force`) and checks that a resumed run's
/// configuration is this one; writes nothing.
pub(crate) fn check_run_dir(dir: &Path, config: &TrainConfig, options: &RunOptions) -> Result<()> {
    if options.force || !dir.exists() {
        return Ok(());
    }
    if options.resume {
        let run = RunDir::new(dir);
        if run.config().is_file() && !stored_config_is(dir, config)? {
            return Err(Error::invalid(
                run.config().display().to_string(),
                "expected the configuration of the run being resumed, found a different one (other profile, steps or code version); use --force to start over",
            ));
        }
        return Ok(());
    }
    let finished = RunDir::new(dir).checksums().exists();
    Err(Error::invalid(
        dir.display().to_string(),
        if finished {
            "a finished run exists here; use --force to train it again"
        } else {
            "an unfinished run exists here; use --resume to continue it or --force to start over"
        },
    ))
}

/// Makes `dir` the run's folder once training is about to start: replaces it (`--force`),
/// drops a resumed run's earlier outcome, writes `config.json`.
fn start_run_dir(dir: &Path, config: &TrainConfig, options: &RunOptions) -> Result<()> {
    if dir.exists() {
        if options.force {
            std::fs::remove_dir_all(dir).map_err(|e| Error::io(dir, "removing", e))?;
        } else {
            // The resumed run writes its own outcome: new checksums, or a new divergence.
            std::fs::remove_file(RunDir::new(dir).checksums()).ok();
            std::fs::remove_file(RunDir::new(dir).diverged()).ok();
        }
    }
    let config_json = serde_json::to_vec_pretty(config).expect("config serialises");
    write_atomic(&RunDir::new(dir).config(), &config_json)
}

/// Host values of every term; the first non-finite one stops the run.
fn finite_terms(
    config: &TrainConfig,
    dir: &Path,
    step: u64,
    terms: &[NamedTerm],
) -> Result<Vec<f64>> {
    let mut values = Vec::with_capacity(terms.len());
    for (name, term) in terms {
        let value: f64 = term.clone().into_scalar::<f32>() as f64;
        if !value.is_finite() {
            let checkpoint = match checkpoint::latest(dir) {
                Some(path) => path.display().to_string(),
                None => "none: the run diverged before its first checkpoint".to_string(),
            };
            return Err(Error::Diverged {
                row: config.row.clone(),
                step,
                term: (*name).to_string(),
                value,
                checkpoint,
            });
        }
        values.push(value);
    }
    Ok(values)
}

/// The row's Adam, as every run builds it (and a checkpoint's state is loaded into).
pub fn adam(config: &TrainConfig) -> ModuleOptimizer {
    let o = &config.optimizer;
    AdamConfig::new().with_beta_1(o.betas.0).with_beta_2(o.betas.1).with_epsilon(o.epsilon).init()
}

/// `step,learning_rate,total,<terms>` lines.
pub fn loss_csv(names: &[&str], rows: &[LossRow]) -> String {
    let mut out = format!("step,learning_rate,total,{}\n", names.join(","));
    for row in rows {
        let terms: Vec<String> = row.terms.iter().map(|v| format!("{v:e}")).collect();
        out.push_str(&format!(
            "{},{:e},{:e},{}\n",
            row.step,
            row.learning_rate,
            row.total,
            terms.join(",")
        ));
    }
    out
}

fn progress_bar(config: &TrainConfig, done: u64, visible: bool) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(config.steps).with_position(done);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>10} [{bar:30}] {pos}/{len} steps, {elapsed} elapsed, ETA {eta} {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(config.row.clone());
    bar.reset_eta();
    bar
}
