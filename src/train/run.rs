//! One training run of one row: data, networks, the seeded loop with checkpoints and the
//! divergence guard, evaluation, and the outputs in `runs/<profile>/<row>/`, written through
//! [`crate::record::RunDir`].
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

use crate::data::loader::KittiDataset;
use crate::determinism::checksum_bytes;
use crate::error::{Error, Result};
use crate::record::LossRow;
use crate::record::{
    CurvePoint, Divergence, RunChecksums, RunDiagnostics, RunDir, RunMetrics, Timing,
};
use crate::train::batches::{step_frames, triplets};
use crate::train::checkpoint::{self, TrainingState};
use crate::train::components::ComponentMeasure;
use crate::train::config::{EncoderInit, PoseInit, TrainConfig};
use crate::train::curve::{curve_point, predictions_saturation};
use crate::train::evaluate::{Predictions, depth_png, predict, run_metrics};
use crate::train::fingerprint::cpu_fingerprint;
use crate::train::inputs::RunInputs;
use crate::train::mask_truth::MaskMeasure;
use crate::train::model::Model;
use crate::train::reference::{layout_prior_errors, truth_regions};
use crate::train::run_folder::{check_run_dir, start_run_dir};
pub use crate::train::run_options::{Checkpoints, LearningCurve, RunOptions};
use crate::train::spent::{Spent, Stopwatch};
use crate::train::supervision::{NamedTerm, Supervision, total};
use crate::train::test_pass::{TestMeasure, test_pass};
use crate::train::warmup::{StartingPoint, initial_model};

/// The learning curve of a run being trained: the validation split and the points so far.
struct Curve {
    /// Every how many steps, on which split; `None`: no curve.
    due: Option<(u64, KittiDataset)>,
    points: Vec<CurvePoint>,
    run: RunDir,
}

impl Curve {
    /// Opens the validation split when the run records a curve; a resumed run keeps the
    /// points up to its checkpoint (later ones are recomputed, with the same values).
    fn start(
        inputs: &RunInputs,
        options: &RunOptions,
        run: &RunDir,
        next_step: u64,
    ) -> Result<Curve> {
        let run = run.clone();
        let (LearningCurve::Every(every), Some(validation)) = (options.curve, &inputs.validation)
        else {
            return Ok(Curve { due: None, points: Vec::new(), run });
        };
        let validation = validation.clone();
        let points = if next_step > 0 && run.curve().is_file() {
            let mut points = run.read_curve()?;
            points.retain(|p| p.step <= next_step);
            points
        } else {
            Vec::new()
        };
        Ok(Curve { due: Some((every.max(1), validation)), points, run })
    }

    /// Evaluates after `done` steps on `device` when a point is due there and not yet recorded.
    fn evaluate_due(
        &mut self,
        model: &Model,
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
        self.run.write_curve(&self.points)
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

/// `<runs>/<group>/<row>` (see [`TrainConfig::run_group`]).
pub fn run_dir(runs_dir: &Path, config: &TrainConfig) -> PathBuf {
    runs_dir.join(config.run_group().to_string()).join(&config.row)
}

/// A run's networks, optimiser and state at its first step of this invocation.
struct Trainer {
    model: Model,
    optim: ModuleOptimizer,
    state: TrainingState,
}

impl Trainer {
    /// The last checkpoint when resuming, else the networks at step 0 from `start`.
    fn start(
        config: &TrainConfig,
        options: &RunOptions,
        dir: &Path,
        start: &StartingPoint,
        device: &Device,
    ) -> Result<Trainer> {
        let optim = adam(config);
        let resuming = options.resume && !options.force;
        let (model, optim, state) = match checkpoint::latest(dir) {
            Some(ckpt) if resuming => checkpoint::load(&ckpt, config, optim, device)?,
            _ => (
                initial_model(config, start, device)?,
                optim,
                TrainingState { next_step: 0, losses: Vec::new(), spent: Some(Spent::NONE) },
            ),
        };
        Ok(Trainer { model, optim, state })
    }
}

/// How the training loop of one invocation ended.
enum Trained {
    /// At the last step: the model, this invocation's training wall time and its first step.
    Done(Box<Model>, f64, u64),
    /// Stopped by [`RunOptions::stop_after`] after this many steps.
    Stopped(u64),
}

/// Trains and evaluates one run in the run directory `dir` (a row's, or a warm-up's), its
/// networks starting from `start` ([`crate::train::prerequisites::prepare`] trains what it
/// needs first: this function never trains anything but `config`). The caller holds the lock
/// of `dir` (as [`run_row`](crate::train::prerequisites::run_row) and the warm-up's `build_once` do) or is alone.
///
/// Nothing is written into `dir` until every input is checked ([`RunInputs::open`]) and the
/// initial networks are ready: a run refused for bad data (or anything else before training)
/// leaves no folder behind. A `--force` run over an existing one trains beside it and
/// replaces it only once it has ended ([`replace_run`]).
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
    check_run_dir(&RunDir::new(dir), config, options)?;
    if options.force && dir.exists() {
        return replace_run(config, options, dir, start);
    }
    train_in(config, options, dir, start)
}

/// `--force` over an existing run, as a transaction: the new run trains in a hidden sibling
/// folder ([`replacement_dir`]) and replaces the old one only when it has ended (finished,
/// or diverged: a deterministic outcome of this configuration). A run refused or failing for
/// any other reason removes its own folder and leaves the old run as it was; one stopped by
/// [`RunOptions::stop_after`] or killed stays in the hidden folder, which the next `--force`
/// starts over.
fn replace_run(
    config: &TrainConfig,
    options: &RunOptions,
    dir: &Path,
    start: &StartingPoint,
) -> Result<RunStatus> {
    let work = replacement_dir(dir);
    if work.exists() {
        std::fs::remove_dir_all(&work).map_err(|e| Error::io(&work, "removing", e))?;
    }
    let fresh = RunOptions { force: false, resume: false, ..options.clone() };
    let status = train_in(config, &fresh, &work, start);
    let ended = match &status {
        Ok(RunStatus::Finished { .. }) | Err(Error::Diverged { .. }) => true,
        Ok(RunStatus::Stopped { .. }) => return status,
        Err(_) => false,
    };
    if !ended {
        std::fs::remove_dir_all(&work).ok();
        return status.map_err(|e| e.with_path_prefix(&work, dir));
    }
    let old = dir.with_file_name(format!(".{}.replaced", file_name(dir)));
    std::fs::rename(dir, &old).map_err(|e| Error::io(dir, "moving the replaced run aside", e))?;
    std::fs::rename(&work, dir).map_err(|e| Error::io(dir, "moving the new run into place", e))?;
    std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "removing the replaced run", e))?;
    match status {
        Ok(RunStatus::Finished { checksums, metrics, timing, .. }) => {
            Ok(RunStatus::Finished { dir: dir.to_path_buf(), checksums, metrics, timing })
        }
        other => other.map_err(|e| e.with_path_prefix(&work, dir)),
    }
}

/// The hidden sibling folder a `--force` run of `dir` trains in: `.<name>.replacing`.
pub fn replacement_dir(dir: &Path) -> PathBuf {
    dir.with_file_name(format!(".{}.replacing", file_name(dir)))
}

fn file_name(dir: &Path) -> String {
    dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Trains and evaluates one run in `dir` ([`run_row_in`] without the replacement).
fn train_in(
    config: &TrainConfig,
    options: &RunOptions,
    dir: &Path,
    start: &StartingPoint,
) -> Result<RunStatus> {
    let run = RunDir::new(dir);
    let inputs = RunInputs::open(config, options)?;
    // The device once: on a GPU backend each lookup enumerates the machine's devices.
    let eval_device = config.device.device()?;
    let device = eval_device.clone().autodiff();
    let trainer = Trainer::start(config, options, dir, start, &device)?;
    // What the kept steps cost before this invocation, and this invocation's clock.
    let spent_before = trainer.state.spent;
    let clock = Stopwatch::start();
    start_run_dir(&run, config, options)?;
    let mut curve = Curve::start(&inputs, options, &run, trainer.state.next_step)?;
    curve.evaluate_due(&trainer.model, config, trainer.state.next_step, &eval_device)?;
    let (model, train_seconds, first_step) = match train_steps(
        &inputs,
        options,
        &run,
        trainer,
        &mut curve,
        (spent_before, clock),
        (&device, &eval_device),
    )? {
        Trained::Done(model, seconds, first) => (*model, seconds, first),
        Trained::Stopped(steps) => return Ok(RunStatus::Stopped { steps }),
    };
    let eval_started = Instant::now();
    let model = model.valid();
    let predictions = predict(&model, config, &inputs.test, &eval_device)?;
    let metrics = run_metrics(config, &inputs.test, &predictions)?;
    let metrics_json = run.write_metrics(&metrics)?;
    run.write_diagnostics(&diagnose(&inputs, &model, &predictions, &eval_device)?)?;
    for (i, disp) in predictions.disparity.iter().take(config.depth_pngs).enumerate() {
        crate::data::io::write_atomic(&run.depth_png(i), &depth_png(disp)?)?;
    }
    let checksums = checksums(config, &model, &predictions, &metrics_json);
    let steps_run = config.steps - first_step;
    let timing = Timing {
        steps_run,
        train_seconds,
        seconds_per_step: if steps_run > 0 { train_seconds / steps_run as f64 } else { 0.0 },
        eval_seconds: eval_started.elapsed().as_secs_f64(),
        spent: spent_before.map(|before| before.then(clock.elapsed())),
    };
    run.write_timing(&timing)?;
    run.write_checksums(&checksums)?;
    Ok(RunStatus::Finished {
        dir: dir.to_path_buf(),
        checksums,
        metrics: Box::new(metrics),
        timing: Box::new(timing),
    })
}

/// The seeded loop from the trainer's next step to the last (or to
/// [`RunOptions::stop_after`]): each step's loss, the divergence guard, Adam, the curve's
/// evaluations, checkpoints and `loss.csv`.
/// `spent` is the time of the kept steps before this invocation and this invocation's clock;
/// `devices` the training (autodiff) and evaluation devices.
fn train_steps(
    inputs: &RunInputs,
    options: &RunOptions,
    run: &RunDir,
    trainer: Trainer,
    curve: &mut Curve,
    (spent_before, clock): (Option<Spent>, Stopwatch),
    (device, eval_device): (&Device, &Device),
) -> Result<Trained> {
    let config = inputs.config;
    let Trainer { mut model, mut optim, mut state } = trainer;
    let names = Supervision::term_names(config);
    let bar = progress_bar(config, state.next_step, options.progress);
    let started = Instant::now();
    let first_step = state.next_step;
    while state.next_step < config.steps {
        let step = state.next_step;
        let (frames, oracle) =
            step_frames(&inputs.train, &inputs.supervision, config, step, device)?;
        let terms = inputs.supervision.loss(&model, config, &frames, step, &oracle)?;
        let values = match finite_terms(config, run.path(), step, &terms) {
            Ok(values) => values,
            Err(error) => {
                bar.abandon_with_message(format!("diverged at step {step}"));
                run.write_loss(&names, &state.losses)?;
                if let Error::Diverged { step, term, value, .. } = &error {
                    let record =
                        Divergence { step: *step, term: term.clone(), value: value.to_string() };
                    run.write_divergence(&record)?;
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
        curve.evaluate_due(&model, config, done, eval_device)?;
        if done % config.checkpoint_every == 0 || done == config.steps || stopping {
            if options.checkpoints == Checkpoints::Periodic {
                state.spent = spent_before.map(|before| before.then(clock.elapsed()));
                checkpoint::save(run.path(), &model, &optim, &state)?;
            }
            run.write_loss(&names, &state.losses)?;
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
            return Ok(Trained::Stopped(done));
        }
    }
    let train_seconds = started.elapsed().as_secs_f64();
    bar.finish_with_message("trained; evaluating");
    Ok(Trained::Done(Box::new(model), train_seconds, first_step))
}

/// `diagnostics.json` of the trained `model`: the predictions against the representation's
/// bounds, the layout prior, the truth regions, and from one pass over the test triplets
/// ([`test_pass`]) the components and the masks.
fn diagnose(
    inputs: &RunInputs,
    model: &Model,
    predictions: &Predictions,
    device: &Device,
) -> Result<RunDiagnostics> {
    let config = inputs.config;
    let mut components = ComponentMeasure::new(config, &inputs.root);
    let mut masks = MaskMeasure::new(config);
    let mut measures: Vec<&mut dyn TestMeasure> = Vec::new();
    if let Some(measure) = components.as_mut() {
        measures.push(measure);
    }
    if let Some(measure) = masks.as_mut() {
        measures.push(measure);
    }
    if !measures.is_empty() {
        let triplets = triplets(config, &inputs.root, &inputs.splits.test)?;
        test_pass(model, config, &triplets, &mut measures, device)?;
    }
    Ok(RunDiagnostics {
        row: config.row.clone(),
        bounds: config.plan.representation.bounds(),
        saturation: predictions_saturation(config, predictions),
        layout_prior: layout_prior_errors(&inputs.train, &inputs.test)?,
        regions: truth_regions(&inputs.test, predictions)?,
        components: components.map(ComponentMeasure::finish),
        masks: masks.and_then(MaskMeasure::finish),
    })
}

/// `checksums.json` of a finished run: weights, predictions, the metrics file's bytes, the
/// CPU, and the ImageNet weights files it started from.
fn checksums(
    config: &TrainConfig,
    model: &Model,
    predictions: &Predictions,
    metrics_json: &[u8],
) -> RunChecksums {
    RunChecksums {
        weights: model.weights_checksum().0,
        predictions: predictions.checksum(),
        metrics: checksum_bytes(metrics_json),
        cpu: cpu_fingerprint(),
        depth_encoder_weights: match &config.encoder_init {
            EncoderInit::Pretrained(weights) => Some(weights.sha256.clone()),
            EncoderInit::Seeded | EncoderInit::WarmUp => None,
        },
        pose_encoder_weights: match &config.pose_init {
            PoseInit::Pretrained(weights) => Some(weights.sha256.clone()),
            _ => None,
        },
        schema: crate::record::RecordSchema::CURRENT,
    }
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
