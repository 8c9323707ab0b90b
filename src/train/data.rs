//! The training data of a run: the synthetic preset generated on first use, checked against
//! its manifest before every run; real KITTI used as found.

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use crate::data::generate::{DatasetInfo, generate_locked};
use crate::data::io::build_once;
use crate::data::manifest::{MANIFEST_NAME, verify};
use crate::data::spec::DatasetSpec;
use crate::error::{Error, Result};
use crate::train::config::TrainConfig;

/// The default data root of `config`: `data/<preset>-<W>x<H>-seed<N>` (synthetic) or
/// `data/kitti` (full profile).
pub fn default_data_dir(config: &TrainConfig) -> PathBuf {
    match config.data.synthetic {
        Some(profile) => {
            let (w, h) = config.data.stored_resolution;
            PathBuf::from("data").join(format!(
                "{}-{w}x{h}-seed{}",
                profile.name(),
                config.data.dataset_seed
            ))
        }
        None => PathBuf::from("data").join("kitti"),
    }
}

/// Returns the data root for `config`, generating the synthetic preset when the directory
/// does not exist.
///
/// # Errors
/// A missing KITTI directory; a synthetic directory of another preset, seed or resolution; a
/// manifest that does not match the files (checked before training starts).
pub fn prepare_data(
    config: &TrainConfig,
    data_dir: Option<&Path>,
    progress: bool,
) -> Result<PathBuf> {
    let root = data_dir.map(Path::to_path_buf).unwrap_or_else(|| default_data_dir(config));
    let Some(profile) = config.data.synthetic else {
        if !root.is_dir() {
            return Err(Error::invalid(
                root.display().to_string(),
                "expected KITTI raw in its standard layout (the full profile never generates data); pass --data DIR",
            ));
        }
        if root.join(MANIFEST_NAME).exists() {
            verify(&root)?;
        }
        return Ok(root);
    };
    let spec = profile.spec(config.data.dataset_seed, Some(config.data.stored_resolution))?;
    // Two `reproduce` processes may start at once: the second waits for the first's dataset
    // instead of building (and clearing) the same partial directory.
    let wait = || {
        if progress {
            eprintln!("waiting for another process that is generating {}", root.display());
        }
    };
    build_once(&root, || root.exists(), wait, || generate_with_progress(&spec, &root, progress))?;
    let info_path = root.join("dataset.json");
    let bytes = crate::data::io::read(&info_path).map_err(|e| match e {
        // Only a file that is not there is "missing": permission denied is said as such.
        Error::Io { cause, .. } if cause.kind() == std::io::ErrorKind::PermissionDenied => {
            Error::io(&info_path, "reading", cause)
        }
        _ => Error::invalid(
            root.display().to_string(),
            "expected a synthetic dataset (dataset.json is missing); pass --data with a directory made by `data generate`, or a new directory",
        ),
    })?;
    let info: DatasetInfo = serde_json::from_slice(&bytes).map_err(|e| {
        Error::parse(&info_path, format!("expected the generator's dataset.json: {e}"))
    })?;
    if info.spec != spec {
        return Err(Error::invalid(
            info_path.display().to_string(),
            format!(
                "expected the {} preset (seed {}, {}x{}), found profile {} seed {} at {}x{}",
                profile.name(),
                spec.seed,
                spec.width,
                spec.height,
                info.spec.profile,
                info.spec.seed,
                info.spec.width,
                info.spec.height
            ),
        ));
    }
    verify(&root)?;
    Ok(root)
}

/// Generates the synthetic dataset of `spec` at `root`, with a progress bar when `progress`
/// (the caller holds the lock of `root`).
fn generate_with_progress(spec: &DatasetSpec, root: &Path, progress: bool) -> Result<()> {
    let bar = if progress {
        let bar = ProgressBar::new(spec.frame_count() as u64);
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} frames, ETA {eta}")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_message(format!("generating {} data at {}", spec.profile, root.display()));
        bar
    } else {
        ProgressBar::hidden()
    };
    generate_locked(spec, root, &|| bar.inc(1))?;
    bar.finish_and_clear();
    Ok(())
}
