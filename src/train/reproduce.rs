//! `monodepth-repro reproduce`: train the selected rows in turn, or print them as a plan of
//! independent jobs. The binary parses the command line into [`ReproduceOptions`].

use std::path::PathBuf;

use crate::backend::ComputeDevice;
use crate::data::layout::ImageFormat;
use crate::data::split_files::SplitFiles;
use crate::error::{Error, Result};
use crate::experiment::TableRow;
use crate::record::{Expected, RunChecksums, RunDir, RunMetrics, RunState, Timing};
use crate::train::choices::RunChoices;
use crate::train::config::{
    DEFAULT_RUN_SEED, EncoderInit, TrainConfig, TrainProfile, TrainingSignal, WeightsFile,
};
use crate::train::prerequisites::run_row;
use crate::train::rows::{find_rows, table_rows};
use crate::train::run::{Checkpoints, LearningCurve, RunOptions, RunStatus, run_dir};
use crate::train::spent::Spent;

/// What a `reproduce` invocation does.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum ReproduceMode {
    /// Train the selected rows in turn ([`reproduce`]).
    #[default]
    Train,
    /// Print the campaign as independent jobs and train nothing ([`plan`]).
    Plan,
}

/// The options of `reproduce`, as the command line gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceOptions {
    /// Row ids (`M3`, `ResNet-50`, ...); see `--table` for whole tables.
    pub rows: Vec<String>,
    /// Every row of paper table 2 or 3.
    pub table: Option<u32>,
    /// Run size: smoke (seconds), mini (the reproduction), full (paper settings, real KITTI).
    pub profile: TrainProfile,
    /// Run seed (initialisation, data order, augmentation, tie noise); runs of another seed
    /// than the default are in runs/<profile>-seed<N>/.
    pub seed: u64,
    /// Data root (default: data/<preset>-<W>x<H>-seed<N>, generated when missing).
    pub data: Option<PathBuf>,
    /// Where runs/<profile>/<row>/ are written.
    pub runs: PathBuf,
    /// Train this many steps (at least 1) instead of the profile's (results go to
    /// runs/<profile>-<N>steps/).
    pub steps: Option<u64>,
    /// Continue unfinished runs from their last checkpoint.
    pub resume: bool,
    /// Train again even if a run directory exists (it is replaced).
    pub force: bool,
    /// Train, or print the campaign as independent jobs instead (`--plan`): one line per row
    /// and seed, each a complete `reproduce` command (with `--resume`), for a job array or
    /// any runner that executes lines (see docs/training.md, "Campaigns on a scheduler").
    pub mode: ReproduceMode,
    /// With `--plan`: this many run seeds, from `--seed` upward (`--seed`, `--seed` + 1, ...).
    pub seeds: u64,
    /// Evaluate on the validation split at step 0 and every this many steps, into the run's
    /// `curve.csv` (the learning curve; training is unchanged by it).
    pub curve_every: Option<u64>,
    /// Train the rows from this signal: the paper's self-supervision, or an oracle reference
    /// point (runs go to runs/<group>-exact-poses/ or runs/<group>-supervised/).
    pub signal: TrainingSignal,
    /// The split files (`--split`: a folder in our or monodepth2's layout, or
    /// `TRAIN,VAL,TEST`); default the data root's `splits/`.
    pub split: Option<String>,
    /// How the RGB frames are stored (`--ext png|jpg`).
    pub image_format: ImageFormat,
    /// Training resolution instead of the profile's.
    pub resolution: Option<(u32, u32)>,
    /// Samples per step instead of the profile's.
    pub batch_size: Option<usize>,
    /// ImageNet weights of the depth encoder (a torchvision or efficientnet_pytorch state
    /// dict, `.pth` or `.safetensors`).
    pub encoder_weights: Option<PathBuf>,
    /// ImageNet weights of the pose encoder (a torchvision ResNet-18 state dict); default
    /// `encoder_weights` for a ResNet-18 depth encoder.
    pub pose_encoder_weights: Option<PathBuf>,
    /// Where the rows train (`--device`): the CPU unless a GPU backend compiled in is named;
    /// a GPU run's group has `-<device>` (runs/<profile>-cuda/).
    pub device: ComputeDevice,
}

impl Default for ReproduceOptions {
    /// No rows, the mini profile and seed, `runs/`, one seed, the paper's self-supervision,
    /// no choice beyond the profile's: what the command line gives when only rows are named.
    fn default() -> Self {
        ReproduceOptions {
            rows: Vec::new(),
            table: None,
            profile: TrainProfile::Mini,
            seed: DEFAULT_RUN_SEED,
            data: None,
            runs: PathBuf::from("runs"),
            steps: None,
            resume: false,
            force: false,
            mode: ReproduceMode::Train,
            seeds: 1,
            curve_every: None,
            signal: TrainingSignal::SelfSupervised,
            split: None,
            image_format: ImageFormat::Png,
            resolution: None,
            batch_size: None,
            encoder_weights: None,
            pose_encoder_weights: None,
            device: ComputeDevice::Cpu,
        }
    }
}

impl ReproduceOptions {
    /// The command line's [`RunChoices`], with the sha256 of each weights file.
    ///
    /// # Errors
    /// A weights file that cannot be read.
    pub fn choices(&self) -> Result<RunChoices> {
        let read = |path: &Option<PathBuf>| path.as_deref().map(WeightsFile::read).transpose();
        Ok(RunChoices {
            steps: self.steps,
            signal: self.signal,
            resolution: self.resolution,
            batch_size: self.batch_size,
            encoder_weights: read(&self.encoder_weights)?,
            pose_encoder_weights: read(&self.pose_encoder_weights)?,
            image_format: self.image_format,
            device: self.device,
        })
    }
}

/// Resolves the rows a `reproduce` invocation names.
///
/// # Errors
/// No row and no table, an unknown row id (the valid ids are listed), a bad table number.
pub fn selected_rows(args: &ReproduceOptions) -> Result<Vec<TableRow>> {
    let mut rows = find_rows(&args.rows)?;
    if let Some(table) = args.table {
        rows.extend(table_rows(table)?);
    }
    if rows.is_empty() {
        return Err(Error::invalid(
            "reproduce",
            "expected at least one row id (for example M3) or --table 2|3",
        ));
    }
    Ok(rows)
}

/// Runs `reproduce`: every selected row in turn. A finished row is skipped (its results are
/// kept) unless `--force`; an unfinished one needs `--resume` or `--force`.
///
/// # Errors
/// The first row that fails for another reason stops the invocation; a diverging row is
/// reported at once, the others still run, and the invocation then fails naming every
/// diverged row.
pub fn reproduce(args: &ReproduceOptions) -> Result<()> {
    refuse_plan_options(args)?;
    let rows = selected_rows(args)?;
    let choices = args.choices()?;
    // Before any data is rendered or any row trains: the backend and its device exist.
    args.device.device()?;
    let options = run_options(args)?;
    let mut diverged = Vec::new();
    let mut stale = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let config = choices.apply(TrainConfig::resolve(row, args.profile, args.seed)?)?;
        let dir = run_dir(&args.runs, &config);
        let progress = format!("[{}/{}] {}", i + 1, rows.len(), row.id);
        if let Some(base) = &row.same_run_as {
            eprintln!(
                "{progress}: the settings of {base} (the paper prints {base}'s numbers for it): its run is {base}'s, in {}",
                dir.display()
            );
        }
        match earlier_run(args, &row.id, &config, &dir, &progress)? {
            Some(EarlierRun::Kept) => continue,
            Some(EarlierRun::Stale) => {
                stale.push(row.id.clone());
                continue;
            }
            Some(EarlierRun::Diverged) => {
                diverged.push(row.id.clone());
                continue;
            }
            None => {}
        }
        if config.profile == TrainProfile::Full
            && !matches!(config.encoder_init, EncoderInit::Pretrained(_))
        {
            eprintln!(
                "{progress}: warning: the full profile trains from randomly initialised encoders here; the paper starts from ImageNet weights: pass --encoder-weights FILE (torchvision's ResNet-18 state dict; docs/training.md, GPU backends)"
            );
        }
        eprintln!(
            "{progress}: {} steps of batch {} at {}x{} ({} profile, seed {})",
            config.steps,
            config.batch_size,
            config.resolution.0,
            config.resolution.1,
            config.profile.name(),
            config.seed
        );
        match run_row(&config, &options) {
            Ok(RunStatus::Finished { dir, checksums, metrics, timing }) => {
                print_finished(row, &dir, &checksums, &metrics, &timing)
            }
            Ok(RunStatus::Stopped { steps }) => println!("{}: stopped after {steps} steps", row.id),
            Err(error @ Error::Diverged { .. }) => {
                eprintln!("error: {error}");
                diverged.push(row.id.clone());
            }
            Err(error) => return Err(error),
        }
    }
    failures(rows.len(), &diverged, &stale)
}

/// `--plan` and `--seeds` belong to [`plan`]: refused here, saying so.
fn refuse_plan_options(args: &ReproduceOptions) -> Result<()> {
    if args.mode == ReproduceMode::Plan {
        return Err(Error::invalid(
            "--plan",
            "expected `plan` to be called for --plan: it prints jobs and trains nothing",
        ));
    }
    if args.seeds != 1 {
        return Err(Error::invalid(
            "--seeds",
            format!(
                "--seeds {} plans jobs: add --plan to print them (one `reproduce` trains one seed, --seed)",
                args.seeds
            ),
        ));
    }
    Ok(())
}

/// How every row of the invocation is carried out.
fn run_options(args: &ReproduceOptions) -> Result<RunOptions> {
    Ok(RunOptions {
        data_dir: args.data.clone(),
        splits: args.split.as_deref().map(SplitFiles::from_arg).transpose()?,
        runs_dir: args.runs.clone(),
        resume: args.resume,
        force: args.force,
        stop_after: None,
        progress: true,
        checkpoints: Checkpoints::Periodic,
        curve: match args.curve_every {
            Some(every) => LearningCurve::Every(every),
            None => LearningCurve::Off,
        },
    })
}

/// What an earlier run in a row's folder decides, when it is not trained (again).
enum EarlierRun {
    /// A finished run of this configuration, kept.
    Kept,
    /// An ended run of another configuration, kept and not retrained.
    Stale,
    /// A run of this configuration that diverged: it would again.
    Diverged,
}

/// The earlier run in `dir` that keeps `row` from training (`None`: train it), each case
/// reported on stderr after `progress` with the command that trains it again.
fn earlier_run(
    args: &ReproduceOptions,
    row: &str,
    config: &TrainConfig,
    dir: &std::path::Path,
    progress: &str,
) -> Result<Option<EarlierRun>> {
    if args.force {
        return Ok(None);
    }
    let run = RunDir::new(dir);
    let again = rerun_command(args, row, "--force");
    Ok(match run.state(Expected::Config(config))? {
        RunState::Stale if run.ended() => {
            eprintln!(
                "{progress}: the run in {} was made with another configuration than this code resolves (an older version); retrain it with `{again}`",
                dir.display()
            );
            Some(EarlierRun::Stale)
        }
        RunState::Finished(_) => {
            eprintln!(
                "{progress}: finished run kept in {} (to train it again: `{again}`)",
                dir.display()
            );
            Some(EarlierRun::Kept)
        }
        RunState::Diverged(_) => {
            eprintln!(
                "{progress}: diverged in an earlier run (see {}; the run is deterministic, so it would again); to train it again: `{again}`",
                run.diverged().display()
            );
            Some(EarlierRun::Diverged)
        }
        RunState::Empty | RunState::Unfinished | RunState::Stale => None,
    })
}

/// A finished row's metrics beside the paper's and the baseline's, its times and checksums.
fn print_finished(
    row: &TableRow,
    dir: &std::path::Path,
    checksums: &RunChecksums,
    metrics: &RunMetrics,
    timing: &Timing,
) {
    let m = metrics.metrics;
    let p = row.paper;
    println!("{} ({}):", row.id, dir.display());
    println!("         abs_rel  sq_rel    rmse  rmse_log      a1      a2      a3");
    println!(
        "  paper {:8.3} {:7.3} {:7.3} {:9.3} {:7.3} {:7.3} {:7.3}",
        p.abs_rel, p.sq_rel, p.rmse, p.rmse_log, p.a1, p.a2, p.a3
    );
    println!(
        "  ours  {:8.3} {:7.3} {:7.3} {:9.3} {:7.3} {:7.3} {:7.3}",
        m.abs_rel, m.sq_rel, m.rmse, m.rmse_log, m.a1, m.a2, m.a3
    );
    let b = metrics.constant_depth_baseline;
    println!(
        "  const {:8.3} {:7.3} {:7.3} {:9.3} {:7.3} {:7.3} {:7.3}  (constant-depth baseline)",
        b.abs_rel, b.sq_rel, b.rmse, b.rmse_log, b.a1, b.a2, b.a3
    );
    println!(
        "  scale ratio median {:.3}, std {:.3}; {:.1} s training ({:.2} s/step), {:.1} s evaluation",
        metrics.ratio_median,
        metrics.ratio_std,
        timing.train_seconds,
        timing.seconds_per_step,
        timing.eval_seconds
    );
    if let Some(spent) = timing.spent {
        println!("  {}", spent_line(&spent));
    }
    println!("  sha256 weights     {}", checksums.weights);
    println!("  sha256 predictions {}", checksums.predictions);
    println!("  sha256 metrics     {}", checksums.metrics);
}

/// The invocation's outcome: an error naming every diverged and every stale row.
fn failures(rows: usize, diverged: &[String], stale: &[String]) -> Result<()> {
    let mut failures = Vec::new();
    if !diverged.is_empty() {
        failures.push(format!(
            "{} of {rows} rows diverged (a non-finite loss; see diverged.json in their run directories): {}",
            diverged.len(),
            diverged.join(", ")
        ));
    }
    if !stale.is_empty() {
        failures.push(format!(
            "{} of {rows} rows have a run of another configuration, kept and not retrained (use --force): {}",
            stale.len(),
            stale.join(", ")
        ));
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(Error::RunsFailed { message: failures.join("; ") })
    }
}

/// The `reproduce` command line that trains `row` as `args` does, with `flag` added: every
/// option that decides the run's folder or data is repeated, so the command works as printed
/// and touches only that row's run.
pub fn rerun_command(args: &ReproduceOptions, row: &str, flag: &str) -> String {
    job_command(args, row, args.seed, flag)
}

/// The most seeds one `--plan` prints jobs for.
pub const MAX_PLAN_SEEDS: u64 = 100_000;

/// The campaign of `args` as independent jobs ([`ReproduceOptions::plan`]): for each of the
/// `--seeds` seeds from `--seed` upward, every selected row, each line a complete command
/// that trains that row with that seed (`--resume`, or `--force` when given). Lines are seed
/// by seed in table order, so the first finished jobs make whole tables of the first seed.
/// A row whose run is another selected row's ([`TableRow::run_id`]: ResNet-18 beside M3) has
/// no job of its own: two jobs would train one run folder.
///
/// The lines are made as they are read, so a campaign of many seeds starts printing at once
/// and holds one line in memory.
///
/// # Errors
/// As [`selected_rows`]; more than [`MAX_PLAN_SEEDS`] seeds, or a seed range past `u64::MAX`.
pub fn plan(args: &ReproduceOptions) -> Result<impl Iterator<Item = String> + '_> {
    let rows = selected_rows(args)?;
    let flag = if args.force { "--force" } else { "--resume" };
    if args.seeds > MAX_PLAN_SEEDS {
        return Err(Error::invalid(
            "--seeds",
            format!(
                "expected at most {MAX_PLAN_SEEDS} seeds (each one a run of every selected row), found {}",
                args.seeds
            ),
        ));
    }
    let last = args.seed.checked_add(args.seeds - 1).ok_or_else(|| {
        Error::invalid(
            "--seeds",
            format!(
                "expected seeds from --seed {} that fit in 64 bits, found {} of them",
                args.seed, args.seeds
            ),
        )
    })?;
    let mut jobs: Vec<TableRow> = Vec::new();
    for row in rows {
        if !jobs.iter().any(|job| job.run_id() == row.run_id()) {
            jobs.push(row);
        }
    }
    Ok((args.seed..=last).flat_map(move |seed| {
        jobs.clone().into_iter().map(move |row| job_command(args, &row.id, seed, flag))
    }))
}

/// The `reproduce` command of `row` with `seed` and `flag`, repeating the options of `args`
/// that decide the run's folder or data ([`job_args`], each word quoted for a shell).
fn job_command(args: &ReproduceOptions, row: &str, seed: u64, flag: &str) -> String {
    let words: Vec<String> =
        job_args(args, row, seed, flag).iter().map(|w| shell_word(w)).collect();
    format!("monodepth-repro {}", words.join(" "))
}

/// The arguments after the program's name of the `reproduce` command that trains `row` with
/// `seed` and `flag` (`--resume` or `--force`) as `args` would: every option that decides the
/// run's folder or data, spelled as the command line reads it (the binary's tests parse them
/// back into `args`).
pub fn job_args(args: &ReproduceOptions, row: &str, seed: u64, flag: &str) -> Vec<String> {
    let mut words: Vec<String> =
        ["reproduce", row, "--profile", args.profile.name()].map(String::from).into();
    let mut option = |name: &str, value: String| words.extend([name.to_string(), value]);
    if seed != DEFAULT_RUN_SEED {
        option("--seed", seed.to_string());
    }
    if let Some(steps) = args.steps {
        option("--steps", steps.to_string());
    }
    if let Some(every) = args.curve_every {
        option("--curve-every", every.to_string());
    }
    if !args.signal.is_self_supervised() {
        option("--reference", args.signal.name().to_string());
    }
    if let Some(data) = &args.data {
        option("--data", data.display().to_string());
    }
    if let Some(split) = &args.split {
        option("--split", split.clone());
    }
    if !args.image_format.is_png() {
        option("--ext", args.image_format.extension().to_string());
    }
    if let Some((width, height)) = args.resolution {
        option("--resolution", format!("{width}x{height}"));
    }
    if let Some(batch_size) = args.batch_size {
        option("--batch-size", batch_size.to_string());
    }
    if let Some(path) = &args.encoder_weights {
        option("--encoder-weights", path.display().to_string());
    }
    if let Some(path) = &args.pose_encoder_weights {
        option("--pose-encoder-weights", path.display().to_string());
    }
    if args.runs != std::path::Path::new("runs") {
        option("--runs", args.runs.display().to_string());
    }
    if !args.device.is_cpu() {
        option("--device", args.device.name().to_string());
    }
    words.push(flag.to_string());
    words
}

/// `word` quoted for a POSIX shell when it holds anything but safe characters.
fn shell_word(word: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "-_./=:@+,".contains(c);
    if !word.is_empty() && word.chars().all(safe) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// `reproduce`'s line of a finished run's [`Spent`]: wall and CPU time over its invocations.
fn spent_line(spent: &Spent) -> String {
    let cpu = match spent.cpu_seconds {
        Some(cpu) => format!("{cpu:.0} s of CPU"),
        None => "CPU time not measured on this platform".to_string(),
    };
    format!(
        "the run in all: {:.0} s wall, {cpu}, in {} invocation{}",
        spent.wall_seconds,
        spent.invocations,
        if spent.invocations == 1 { "" } else { "s" }
    )
}
