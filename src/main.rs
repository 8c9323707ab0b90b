//! The monodepth-repro command line.

use anyhow::{Result, bail};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "monodepth-repro",
    version,
    about = "Reproducibility harness for Kim & Kim (2021)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print one of the paper's tables as reproduced by the crate (ours vs the paper).
    Table {
        /// Table number (1: architectures, parameter and MAC counts).
        number: u32,
    },
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Table { number: 1 } => print!("{}", monodepth_repro::nn::table1::table1_report()),
        Command::Table { number } => bail!("table {number}: only table 1 is implemented so far"),
    }
    Ok(())
}
