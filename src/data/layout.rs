//! The on-disk layout of KITTI raw (and of the synthetic dataset, which follows it).
//!
//! ```text
//! <root>/<date>/calib_cam_to_cam.txt, calib_velo_to_cam.txt
//! <root>/<date>/<date>_drive_<nnnn>_sync/image_02/data/<10 digits>.png          RGB (left)
//! <root>/<date>/<date>_drive_<nnnn>_sync/velodyne_points/data/<10 digits>.bin   LiDAR
//! ```
//! The synthetic dataset adds, per drive (names follow the KITTI depth benchmark where one
//! exists):
//! ```text
//! proj_depth/groundtruth/image_02/<10 digits>.png   sparse LiDAR depth (uint16, m x 256)
//! proj_depth/dense/image_02/<10 digits>.png         dense depth (uint16, m x 256)
//! moving_mask/image_02/<10 digits>.png              moving objects (8-bit, 255 = moving)
//! poses_02.txt       camera-to-world pose per frame: 12 numbers (rows of [R | t])
//! exposure_02.txt    `gain bias` per frame
//! ```
//! and at the root `dataset.json` (the generator's spec), `manifest.json` (sha256 of every
//! other file) and `splits/{train,val,test}_files.txt`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Which camera of the stereo pair a split line names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Side {
    /// `l`: camera 02.
    Left,
    /// `r`: camera 03.
    Right,
}

impl Side {
    /// KITTI camera number.
    pub fn camera(self) -> u8 {
        match self {
            Side::Left => 2,
            Side::Right => 3,
        }
    }

    /// The split-file letter.
    pub fn letter(self) -> char {
        match self {
            Side::Left => 'l',
            Side::Right => 'r',
        }
    }
}

/// How the RGB frames are stored: KITTI raw ships PNG; monodepth2 advises converting them to
/// JPEG (same names, `.jpg`).
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum ImageFormat {
    /// `<frame>.png` (KITTI raw, the synthetic dataset).
    #[default]
    Png,
    /// `<frame>.jpg` (monodepth2's converted KITTI).
    Jpeg,
}

impl ImageFormat {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png => "png",
            ImageFormat::Jpeg => "jpg",
        }
    }

    /// Whether this is PNG (`config.json` then leaves the format out).
    pub fn is_png(&self) -> bool {
        *self == ImageFormat::Png
    }
}

fn frame_name(frame: u32, ext: &str) -> String {
    format!("{frame:010}.{ext}")
}

/// The date folder of a drive folder (`2011_09_26/2011_09_26_drive_0001_sync` -> `2011_09_26`).
pub fn date_dir(root: &Path, folder: &str) -> PathBuf {
    let date = folder.split('/').next().unwrap_or(folder);
    root.join(date)
}

/// `image_0{2,3}/data/<frame>.png` (or `.jpg`, as `format` says).
pub fn image_path(
    root: &Path,
    folder: &str,
    frame: u32,
    side: Side,
    format: ImageFormat,
) -> PathBuf {
    root.join(folder)
        .join(format!("image_0{}", side.camera()))
        .join("data")
        .join(frame_name(frame, format.extension()))
}

/// `velodyne_points/data/<frame>.bin`.
pub fn velodyne_path(root: &Path, folder: &str, frame: u32) -> PathBuf {
    root.join(folder).join("velodyne_points/data").join(frame_name(frame, "bin"))
}

/// `proj_depth/groundtruth/image_0{2,3}/<frame>.png` (sparse LiDAR ground truth).
pub fn sparse_depth_path(root: &Path, folder: &str, frame: u32, side: Side) -> PathBuf {
    root.join(folder)
        .join(format!("proj_depth/groundtruth/image_0{}", side.camera()))
        .join(frame_name(frame, "png"))
}

/// `proj_depth/dense/image_0{2,3}/<frame>.png` (dense ground truth, synthetic only).
pub fn dense_depth_path(root: &Path, folder: &str, frame: u32, side: Side) -> PathBuf {
    root.join(folder)
        .join(format!("proj_depth/dense/image_0{}", side.camera()))
        .join(frame_name(frame, "png"))
}

/// `moving_mask/image_0{2,3}/<frame>.png` (synthetic only).
pub fn moving_mask_path(root: &Path, folder: &str, frame: u32, side: Side) -> PathBuf {
    root.join(folder)
        .join(format!("moving_mask/image_0{}", side.camera()))
        .join(frame_name(frame, "png"))
}

/// `poses_02.txt` of a drive (synthetic only).
pub fn poses_path(root: &Path, folder: &str) -> PathBuf {
    root.join(folder).join("poses_02.txt")
}

/// `exposure_02.txt` of a drive (synthetic only).
pub fn exposure_path(root: &Path, folder: &str) -> PathBuf {
    root.join(folder).join("exposure_02.txt")
}

/// `splits/<name>_files.txt`.
pub fn split_path(root: &Path, name: &str) -> PathBuf {
    root.join("splits").join(format!("{name}_files.txt"))
}
