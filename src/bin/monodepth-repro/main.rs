//! The `monodepth-repro` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use monodepth_repro::backend;
use monodepth_repro::conformance::registry::{FAMILIES, check_family};
use monodepth_repro::conformance::{backends, check, table, verify, write};
use monodepth_repro::error::EXIT_BAD_INPUT;

mod args;

/// Bit-deterministic reproduction harness for Kim & Kim (2021), "Revisiting Self-Supervised
/// Monocular Depth Estimation".
#[derive(Parser)]
#[command(name = "monodepth-repro", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print one of the paper's tables as reproduced by the crate (ours beside the paper's).
    Table {
        /// Table number (1: architectures with parameter and multiply-accumulate counts).
        number: u32,
    },
    /// Train and evaluate rows of the paper's Tables 2 and 3 (`reproduce M3`, `--table 2`).
    Reproduce(args::ReproduceArgs),
    /// Write the results of every run of a profile into REPRODUCING.md, beside the paper's.
    Report(args::ReportArgs),
    /// The synthetic KITTI-like dataset: generate, verify, preview.
    #[command(subcommand)]
    Data(args::DataArgs),
    /// Write or check the golden files of the conformance suite.
    Goldens {
        #[command(subcommand)]
        action: GoldensAction,
    },
    /// Check another implementation's output files (golden format, same case ids) against
    /// the reference goldens. Exit code 0 only when every case passes.
    Verify {
        /// Directory of the other implementation's `<family>.json` files.
        dir: PathBuf,
        /// Directory of the reference goldens.
        #[arg(long, default_value = "fixtures/goldens")]
        reference: PathBuf,
        /// Only this family.
        #[arg(long)]
        family: Option<String>,
        /// Only this function id.
        #[arg(long)]
        function: Option<String>,
    },
}

#[derive(Subcommand)]
enum GoldensAction {
    /// Compute every golden case with this crate and write `<dir>/<family>.json`.
    Write {
        /// Only this family.
        #[arg(long)]
        family: Option<String>,
        /// Output directory.
        #[arg(long, default_value = "fixtures/goldens")]
        dir: PathBuf,
    },
    /// Run this crate on every golden case and print the conformance table.
    Check {
        /// Only this family.
        #[arg(long)]
        family: Option<String>,
        /// Directory of the goldens.
        #[arg(long, default_value = "fixtures/goldens")]
        dir: PathBuf,
    },
}

fn families(family: &Option<String>) -> anyhow::Result<Vec<&'static str>> {
    match family {
        None => Ok(FAMILIES.to_vec()),
        Some(f) => {
            check_family(f)?;
            Ok(FAMILIES.iter().copied().filter(|x| x == f).collect())
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Table { number: 1 } => {
            print!("{}", monodepth_repro::nn::table1::table1_report());
            Ok(ExitCode::SUCCESS)
        }
        Command::Table { number } => {
            anyhow::bail!(
                "table {number}: expected 1; tables 2 and 3 come from training: run `reproduce --table {number} --profile mini`, then `report --profile mini`"
            )
        }
        Command::Reproduce(args) => {
            use monodepth_repro::train::reproduce::{ReproduceMode, ReproduceOptions, plan};
            let options = ReproduceOptions::from(args);
            match options.mode {
                ReproduceMode::Plan => {
                    use std::io::Write;
                    let mut out = std::io::stdout().lock();
                    for job in plan(&options)? {
                        match writeln!(out, "{job}") {
                            Ok(()) => {}
                            // A reader that stops early (`| head`) has what it wanted.
                            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => break,
                            Err(e) => return Err(e.into()),
                        }
                    }
                }
                ReproduceMode::Train => monodepth_repro::train::reproduce::reproduce(&options)?,
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Report(args) => {
            let outcome = monodepth_repro::results::report::report(&args.into())?;
            for change in &outcome.records {
                println!("{change}");
            }
            for figure in &outcome.figures {
                println!("wrote {}", figure.path);
            }
            println!("wrote the results section of {}", outcome.out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Data(command) => {
            monodepth_repro::data::commands::run(command.into())?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Goldens { action: GoldensAction::Write { family, dir } } => {
            let _lock =
                monodepth_repro::data::io::lock_or_refuse(&dir, "writing golden files into")?;
            let device = backend::default_device();
            for family in families(&family)? {
                match write::generate_family(family, &device)? {
                    Some(file) => {
                        let path = write::write_file(&file, &dir)?;
                        println!("wrote {} ({} cases)", path.display(), file.cases.len());
                    }
                    None => {
                        println!("skipped {family}: no function of this family is implemented yet")
                    }
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Goldens { action: GoldensAction::Check { family, dir } } => {
            let mut outcomes = Vec::new();
            for (name, device) in backend::golden_backends() {
                let reports = match device {
                    Ok(device) => Ok(check::check_dir(&dir, &families(&family)?, &device)
                        .with_context(|| format!("checking the goldens in {}", dir.display()))?),
                    Err(why) => Err(why),
                };
                if let Ok(reports) = &reports {
                    println!("backend {name}: goldens in {}\n", dir.display());
                    println!("{}", table::render(reports, &[], &[], 20));
                }
                outcomes.push((name, reports));
            }
            let columns: Vec<backends::BackendOutcome> = outcomes
                .iter()
                .map(|(name, r)| (*name, r.as_ref().map(Vec::as_slice).map_err(String::as_str)))
                .collect();
            println!("every backend of this build:\n{}", backends::render(&columns));
            Ok(if backends::all_passed(&columns) { ExitCode::SUCCESS } else { ExitCode::FAILURE })
        }
        Command::Verify { dir, reference, family, function } => {
            let filter = verify::Filter { family, function };
            let report = verify::verify(&dir, &reference, &filter)?;
            println!(
                "{} against the reference goldens in {}\n",
                dir.display(),
                reference.display()
            );
            println!("{}", table::render(&report.cases, &report.missing, &report.unknown, 20));
            Ok(if report.all_passed() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            // The crate's errors say which kind of failure they are; anything else here is a
            // bad argument (clap exits with 2 on its own).
            let code = error
                .downcast_ref::<monodepth_repro::error::Error>()
                .map_or(EXIT_BAD_INPUT, monodepth_repro::error::Error::exit_code);
            ExitCode::from(code)
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use clap::Parser;
    use monodepth_repro::backend::ComputeDevice;
    use monodepth_repro::data::layout::ImageFormat;
    use monodepth_repro::train::config::{TrainProfile, TrainingSignal};
    use monodepth_repro::train::reproduce::{ReproduceMode, ReproduceOptions, job_args};

    use super::{Cli, Command};

    /// The options that `words` (after the program's name) parse into.
    fn parsed(words: &[String]) -> ReproduceOptions {
        let argv = std::iter::once("monodepth-repro".to_string()).chain(words.iter().cloned());
        match Cli::try_parse_from(argv).unwrap_or_else(|e| panic!("{words:?}: {e}")).command {
            Command::Reproduce(args) => ReproduceOptions::from(args),
            _ => panic!("{words:?}: not a reproduce command"),
        }
    }

    /// A job's command line, as the library spells it, is read back by this command line into
    /// the options it was made from: the two spellings of the 13 options cannot drift apart.
    #[test]
    fn a_jobs_arguments_parse_back_into_its_options() {
        let every = ReproduceOptions {
            profile: TrainProfile::Smoke,
            seed: 7,
            data: Some(PathBuf::from("/data/kitti raw's")),
            runs: PathBuf::from("elsewhere/runs"),
            steps: Some(3),
            curve_every: Some(2),
            signal: TrainingSignal::ExactPoses,
            split: Some("a.txt,b.txt,c.txt".to_string()),
            image_format: ImageFormat::Jpeg,
            resolution: Some((128, 64)),
            batch_size: Some(2),
            encoder_weights: Some(PathBuf::from("w/resnet18.pth")),
            pose_encoder_weights: Some(PathBuf::from("w/pose.safetensors")),
            device: ComputeDevice::Wgpu,
            ..ReproduceOptions::default()
        };
        let supervised =
            ReproduceOptions { signal: TrainingSignal::SupervisedDepth, ..Default::default() };
        for options in [ReproduceOptions::default(), every, supervised] {
            for (flag, resume, force) in [("--resume", true, false), ("--force", false, true)] {
                let words = job_args(&options, "ResNet-50", options.seed, flag);
                let expected = ReproduceOptions {
                    rows: vec!["ResNet-50".to_string()],
                    resume,
                    force,
                    mode: ReproduceMode::Train,
                    ..options.clone()
                };
                assert_eq!(parsed(&words), expected, "{words:?}");
            }
        }
        let plan = parsed(&["reproduce", "M3", "--plan", "--seeds", "3"].map(String::from));
        assert_eq!((plan.mode, plan.seeds), (ReproduceMode::Plan, 3));
    }
}
