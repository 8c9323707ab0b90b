//! Writes a synthetic dataset to disk: every frame's files, calibration, poses, splits,
//! `dataset.json` and the manifest. The reproduction trains and evaluates on this dataset
//! in place of KITTI raw, in KITTI raw's layout (DIFFERENCE(synthetic-dataset)).
//!
//! Frames are rendered in parallel (rayon); each frame is a pure function of the spec, so
//! the bytes do not depend on the thread count. The dataset is assembled in a hidden sibling
//! directory (`.<name>.partial`) and renamed into place when complete: an interrupted or
//! failed run never leaves a half-written dataset under the requested name.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::data::camera::{Intrinsics, exposure};
use crate::data::io::{create_dir_all, lock_or_refuse, write_atomic};
use crate::data::kitti_format::{
    encode_depth_png, encode_grey_png, encode_rgb_png, format_calib_number, quantise_depth,
    write_velodyne,
};
use crate::data::layout::{self, Side};
use crate::data::lidar::{cam_to_cam_text, velo_to_cam_text};
use crate::data::manifest;
use crate::data::render::render_frame;
use crate::data::scene::{Scene, build_scene};
use crate::data::spec::{DatasetSpec, GT_SCALE, SequenceSpec, Split};
use crate::data::splits::{build_splits, format_split};
use crate::determinism::{ChecksumManifest, checksum_bytes};
use crate::error::{Error, Result};

/// Format tag written to `dataset.json`.
pub const FORMAT: &str = "monodepth-repro synthetic KITTI v1";

/// The contents of `dataset.json`.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct DatasetInfo {
    /// [`FORMAT`].
    pub format: String,
    /// Ground truth is at this multiple of the RGB resolution.
    pub gt_scale: u32,
    /// The generator's complete input.
    pub spec: DatasetSpec,
}

/// What a generation produced.
#[derive(Debug, Clone)]
pub struct GenerateReport {
    /// The dataset root.
    pub root: PathBuf,
    /// Number of frames rendered.
    pub frames: usize,
    /// Split sizes (targets) in `Split::ALL` order.
    pub split_sizes: Vec<(Split, usize)>,
    /// The manifest.
    pub manifest: ChecksumManifest,
    /// sha256 of `manifest.json`.
    pub manifest_sha256: String,
}

/// Renders and writes one frame.
fn write_frame(
    root: &Path,
    spec: &DatasetSpec,
    seq: &SequenceSpec,
    scene: &Scene,
    frame: u32,
) -> Result<()> {
    let (w, h) = (spec.width, spec.height);
    let (gw, gh) = (spec.gt_width(), spec.gt_height());
    let rendered = render_frame(scene, frame, w, h, exposure(spec.seed, seq, frame));
    let folder = seq.folder();
    let side = Side::Left;
    write_atomic(
        &layout::image_path(root, &folder, frame, side, layout::ImageFormat::Png),
        &encode_rgb_png(w, h, &rendered.rgb)?,
    )?;
    let dense: Vec<u16> = rendered.depth_gt.iter().map(|&d| quantise_depth(d)).collect();
    write_atomic(
        &layout::dense_depth_path(root, &folder, frame, side),
        &encode_depth_png(gw, gh, &dense)?,
    )?;
    let mut sparse = vec![0u16; dense.len()];
    let mut points = Vec::with_capacity(rendered.lidar.len());
    for ret in &rendered.lidar {
        let p = ret.velodyne();
        if let Some((u, v)) = ret.pixel {
            // The stored depth is what generate_depth_map reads back: x_velo in float32.
            sparse[(v * gw + u) as usize] = quantise_depth(p[0] as f64);
        }
        points.push(p);
    }
    write_atomic(
        &layout::sparse_depth_path(root, &folder, frame, side),
        &encode_depth_png(gw, gh, &sparse)?,
    )?;
    write_velodyne(&layout::velodyne_path(root, &folder, frame), &points)?;
    let mask: Vec<u8> = rendered.moving.iter().map(|&m| if m { 255 } else { 0 }).collect();
    write_atomic(
        &layout::moving_mask_path(root, &folder, frame, side),
        &encode_grey_png(w, h, &mask)?,
    )?;
    Ok(())
}

/// The `poses_02.txt` text of a drive: per frame the 12 numbers of `[R | t]` (camera-to-world).
pub fn poses_text(scene: &Scene, frames: u32) -> String {
    let mut text = String::new();
    for f in 0..frames {
        let m = scene.camera.pose(f).to_matrix();
        let numbers: Vec<String> =
            m[..3].iter().flatten().map(|&x| format_calib_number(x)).collect();
        text += &numbers.join(" ");
        text.push('\n');
    }
    text
}

fn exposure_text(spec: &DatasetSpec, seq: &SequenceSpec) -> String {
    (0..seq.frames)
        .map(|f| {
            let e = exposure(spec.seed, seq, f);
            format!("{} {}\n", format_calib_number(e.gain), format_calib_number(e.bias))
        })
        .collect()
}

fn partial_dir(out: &Path) -> Result<PathBuf> {
    let name = out.file_name().ok_or_else(|| {
        Error::invalid(out.display().to_string(), "expected a directory name to create")
    })?;
    Ok(out.with_file_name(format!(".{}.partial", name.to_string_lossy())))
}

/// Generates the dataset of `spec` at `out`, calling `on_frame` after every rendered frame.
///
/// Holds the lock of `out` ([`lock_or_refuse`]) throughout: a second generation into the
/// same `--out` (or a `reproduce` generating it) is refused at once and touches nothing,
/// so the partial dataset of the first cannot be removed or mixed under it.
///
/// # Errors
/// If another process is generating `out`, `out` exists and is not an empty directory, or
/// any file cannot be written (named by its path under `out`). On error `out` is not created.
pub fn generate(
    spec: &DatasetSpec,
    out: &Path,
    on_frame: &(dyn Fn() + Sync),
) -> Result<GenerateReport> {
    let _lock = lock_or_refuse(out, "generating a dataset in")?;
    generate_locked(spec, out, on_frame)
}

/// [`generate`] for a caller that holds the lock of `out` already (`data::io::build_once`).
///
/// # Errors
/// As [`generate`].
pub(crate) fn generate_locked(
    spec: &DatasetSpec,
    out: &Path,
    on_frame: &(dyn Fn() + Sync),
) -> Result<GenerateReport> {
    // The finished dataset is renamed onto `out`, which a symbolic link cannot take: refused
    // before anything is rendered, naming where it points.
    if std::fs::symlink_metadata(out).is_ok_and(|m| m.file_type().is_symlink()) {
        let target = std::fs::read_link(out).map(|t| t.display().to_string()).unwrap_or_default();
        return Err(Error::invalid(
            out.display().to_string(),
            format!(
                "--out: expected a new path or an empty directory, found a symbolic link (to {target}); pass the directory itself"
            ),
        ));
    }
    if out.exists() {
        let empty = out.is_dir()
            && std::fs::read_dir(out)
                .map_err(|e| Error::io(out, "listing directory", e))?
                .next()
                .is_none();
        if !empty {
            return Err(Error::invalid(
                out.display().to_string(),
                "expected a new or empty output directory, found an existing file or non-empty directory \
                 (remove it or choose another --out)",
            ));
        }
    }
    let work = partial_dir(out)?;
    // Under the lock, a partial directory is the leftover of a killed generation.
    if work.exists() {
        std::fs::remove_dir_all(&work).map_err(|e| {
            Error::io(&work, "removing the partial dataset of an interrupted generation", e)
        })?;
    }
    create_dir_all(&work)?;
    let result =
        generate_into(spec, &work, on_frame).and_then(|sizes| Ok((sizes, manifest::write(&work)?)));
    let ((frames, split_sizes), manifest) = match result {
        Ok(v) => v,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&work);
            return Err(e.with_path_prefix(&work, out));
        }
    };
    let manifest_sha256 = checksum_bytes(&manifest::to_bytes(&manifest));
    if out.exists() {
        std::fs::remove_dir(out)
            .map_err(|e| Error::io(out, "replacing the empty output directory", e))?;
    }
    std::fs::rename(&work, out)
        .map_err(|e| Error::io(out, "renaming the finished dataset into place", e))?;
    Ok(GenerateReport { root: out.to_path_buf(), frames, split_sizes, manifest, manifest_sha256 })
}

fn generate_into(
    spec: &DatasetSpec,
    root: &Path,
    on_frame: &(dyn Fn() + Sync),
) -> Result<(usize, Vec<(Split, usize)>)> {
    let info = DatasetInfo { format: FORMAT.to_string(), gt_scale: GT_SCALE, spec: spec.clone() };
    let mut json = serde_json::to_string_pretty(&info).expect("the spec serialises");
    json.push('\n');
    write_atomic(&root.join("dataset.json"), json.as_bytes())?;
    let gt = Intrinsics::for_size(spec.gt_width(), spec.gt_height());
    for split in Split::ALL {
        if spec.sequences.iter().any(|s| s.split == split) {
            let date = root.join(split.date());
            write_atomic(&date.join("calib_cam_to_cam.txt"), cam_to_cam_text(gt).as_bytes())?;
            write_atomic(&date.join("calib_velo_to_cam.txt"), velo_to_cam_text().as_bytes())?;
        }
    }
    let scenes: Vec<Scene> =
        spec.sequences.par_iter().map(|seq| build_scene(spec.seed, seq)).collect();
    for (seq, scene) in spec.sequences.iter().zip(&scenes) {
        let folder = seq.folder();
        write_atomic(&layout::poses_path(root, &folder), poses_text(scene, seq.frames).as_bytes())?;
        write_atomic(&layout::exposure_path(root, &folder), exposure_text(spec, seq).as_bytes())?;
    }
    let jobs: Vec<(usize, u32)> = spec
        .sequences
        .iter()
        .enumerate()
        .flat_map(|(i, s)| (0..s.frames).map(move |f| (i, f)))
        .collect();
    let results: Vec<Result<()>> = jobs
        .par_iter()
        .map(|&(i, frame)| {
            let r = write_frame(root, spec, &spec.sequences[i], &scenes[i], frame);
            on_frame();
            r
        })
        .collect();
    results.into_iter().collect::<Result<()>>()?;
    let mut sizes = Vec::new();
    for (split, entries) in build_splits(spec) {
        write_atomic(&layout::split_path(root, split.name()), format_split(&entries).as_bytes())?;
        sizes.push((split, entries.len()));
    }
    Ok((jobs.len(), sizes))
}
