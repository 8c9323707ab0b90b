//! The per-drive truth files the generator writes beside the images (synthetic data only):
//! `poses_02.txt` (each frame's camera-to-world pose, the first three rows of the 4x4 matrix,
//! row-major)
//! and `exposure_02.txt` (each frame's `gain bias`). Real KITTI has neither: both readers
//! then return `None`.

use std::path::Path;

use crate::data::layout::{exposure_path, poses_path};
use crate::error::{Error, Result};

/// Per-frame `(gain, bias)` of a drive's `exposure_02.txt`; `None` when the file is absent.
///
/// # Errors
/// An unreadable file, or a line that is not `gain bias` with `gain > 0`.
pub fn read_exposure(root: &Path, folder: &str) -> Result<Option<Vec<(f64, f64)>>> {
    let path = exposure_path(root, folder);
    let Some(rows) = read_rows(&path, 2, "`gain bias`")? else { return Ok(None) };
    let mut out = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        if row[0] <= 0.0 {
            return Err(Error::parse(
                &path,
                format!(
                    "line {}: expected `gain bias` with gain > 0, found gain {}",
                    i + 1,
                    row[0]
                ),
            ));
        }
        out.push((row[0], row[1]));
    }
    Ok(Some(out))
}

/// Per-frame camera position (the translation column `t` of the camera-to-world pose) from a
/// drive's `poses_02.txt`; `None` when the file is absent.
///
/// # Errors
/// An unreadable file, or a line that is not 12 finite numbers.
pub fn read_camera_positions(root: &Path, folder: &str) -> Result<Option<Vec<[f64; 3]>>> {
    let poses = read_poses(root, folder)?;
    Ok(poses.map(|poses| poses.iter().map(|p| [p[0][3], p[1][3], p[2][3]]).collect()))
}

/// Per-frame camera-to-world pose `[R | t]` (the first three rows of the 4x4 matrix) from a
/// drive's `poses_02.txt`; `None` when the file is absent.
///
/// # Errors
/// An unreadable file, or a line that is not 12 finite numbers.
pub fn read_poses(root: &Path, folder: &str) -> Result<Option<Vec<[[f64; 4]; 3]>>> {
    let path = poses_path(root, folder);
    let rows = read_rows(&path, 12, "12 numbers (the pose's first three rows)")?;
    Ok(rows.map(|rows| {
        rows.iter()
            .map(|r| {
                let row = |i: usize| [r[4 * i], r[4 * i + 1], r[4 * i + 2], r[4 * i + 3]];
                [row(0), row(1), row(2)]
            })
            .collect()
    }))
}

/// The lines of `path` as `width` finite numbers each; `None` when the file is absent.
fn read_rows(path: &Path, width: usize, expected: &str) -> Result<Option<Vec<Vec<f64>>>> {
    if !path.is_file() {
        return Ok(None);
    }
    let text = crate::data::io::read_text(path)?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let numbers: Vec<f64> =
            line.split_whitespace().map(|v| v.parse::<f64>().unwrap_or(f64::NAN)).collect();
        if numbers.len() != width || numbers.iter().any(|v| !v.is_finite()) {
            return Err(Error::parse(
                path,
                format!("line {}: expected {expected}, found {line:?}", i + 1),
            ));
        }
        rows.push(numbers);
    }
    Ok(Some(rows))
}
