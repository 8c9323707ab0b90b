//! The `data` commands: `generate`, `verify` and `preview`. The binary parses the command
//! line into a [`DataCommand`].

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use crate::data::generate::generate;
use crate::data::profile::Profile;
use crate::error::Result;

/// The dataset a command renders: profile, seed and resolution.
#[derive(Debug, Clone)]
pub struct DatasetOptions {
    /// Preset.
    pub profile: Profile,
    /// Dataset seed.
    pub seed: u64,
    /// RGB resolution WIDTHxHEIGHT (multiples of 32); ground truth is twice that.
    pub resolution: Option<(u32, u32)>,
}

/// `monodepth-repro data <command>`.
#[derive(Debug, Clone)]
pub enum DataCommand {
    /// Render a synthetic KITTI-format dataset.
    Generate {
        /// Which dataset.
        dataset: DatasetOptions,
        /// Output directory (must not exist, or be empty).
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
        dataset: DatasetOptions,
        /// Output directory for the PNGs.
        out: PathBuf,
        /// Number of drives to preview (one frame each).
        count: usize,
        /// Frame index to show of each drive.
        frame: u32,
    },
}

/// Runs a `data` command; progress goes to stderr, results to stdout.
pub fn run(cmd: DataCommand) -> Result<()> {
    match cmd {
        DataCommand::Generate { dataset: DatasetOptions { profile, seed, resolution }, out } => {
            let spec = profile.spec(seed, resolution)?;
            let bar = ProgressBar::new(spec.frame_count() as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{msg} [{bar:40}] {pos}/{len} frames, {elapsed} (eta {eta})",
                )
                .expect("a valid template")
                .progress_chars("=> "),
            );
            bar.set_message(format!("rendering {}", profile.name()));
            let start = std::time::Instant::now();
            let report = generate(&spec, &out, &|| bar.inc(1));
            bar.finish_and_clear();
            let report = report?;
            println!(
                "wrote {} ({} frames at {}x{}, ground truth {}x{}) in {:.1} s",
                report.root.display(),
                report.frames,
                spec.width,
                spec.height,
                spec.gt_width(),
                spec.gt_height(),
                start.elapsed().as_secs_f64()
            );
            for (split, n) in &report.split_sizes {
                println!("  {}: {n} targets", split.name());
            }
            println!(
                "  manifest: {} files, sha256 {}",
                report.manifest.entries.len(),
                report.manifest_sha256
            );
            Ok(())
        }
        DataCommand::Verify { dir } => {
            let n = crate::data::manifest::verify(&dir)?;
            println!("{}: all {n} files match manifest.json", dir.display());
            Ok(())
        }
        DataCommand::Preview {
            dataset: DatasetOptions { profile, seed, resolution },
            out,
            count,
            frame,
        } => {
            let spec = profile.spec(seed, resolution)?;
            for path in crate::data::preview::write_previews(&spec, &out, count, frame)? {
                println!("{}", path.display());
            }
            Ok(())
        }
    }
}
