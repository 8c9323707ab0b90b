//! The `monodepth-repro` command line.

use clap::Parser;

#[derive(Debug, Parser)]
#[command(
    name = "monodepth-repro",
    version,
    about = "Reproducibility harness for Kim & Kim (2021)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Synthetic dataset: generate, verify, preview.
    #[command(subcommand)]
    Data(monodepth_repro::data::cli::DataCommand),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Data(cmd) => monodepth_repro::data::cli::run(cmd)?,
    }
    Ok(())
}
