//! Every bad input named in issue 4 gives an error that names the file (and line), and
//! nothing is left half-written.

use std::path::{Path, PathBuf};

use monodepth_repro::data::generate::generate;
use monodepth_repro::data::io::{temporary_path, write_atomic};
use monodepth_repro::data::loader::{
    AugmentMode, FrameSet, GroundTruthSource, ImageFormat, KittiDataset, LoaderOptions,
};
use monodepth_repro::data::profile::Profile;

use super::{fixture, scratch};

const DRIVE: &str = "2011_09_26/2011_09_26_drive_0001_sync";

use crate::common::copy_dir;

/// A private copy of the fixture.
fn fixture_copy(name: &str) -> PathBuf {
    let dir = scratch(name).join("kitti");
    copy_dir(&fixture(), &dir);
    dir
}

fn image(root: &Path, frame: u32) -> PathBuf {
    root.join(DRIVE).join(format!("image_02/data/{frame:010}.png"))
}

fn open(root: &Path) -> monodepth_repro::Result<KittiDataset> {
    let options =
        LoaderOptions { width: 12, height: 4, frames: FrameSet::Triplet, images: ImageFormat::Png };
    KittiDataset::open(root, &root.join("splits/train_files.txt"), options)
}

fn load_all(root: &Path) -> String {
    let data = open(root).unwrap();
    let err = (0..data.len()).find_map(|i| data.sample(i, 0, 0, AugmentMode::Off).err());
    err.expect("loading fails").to_string()
}

#[test]
fn missing_image_at_load_time_names_the_file() {
    let root = fixture_copy("missing");
    let data = open(&root).unwrap();
    std::fs::remove_file(image(&root, 2)).unwrap();
    let err = data.sample(0, 0, 0, AugmentMode::Off).unwrap_err().to_string();
    assert!(err.contains("0000000002.png") && err.contains("reading"), "{err}");
}

#[test]
fn truncated_image_names_the_file() {
    let root = fixture_copy("truncated");
    let bytes = std::fs::read(image(&root, 1)).unwrap();
    std::fs::write(image(&root, 1), &bytes[..bytes.len() / 2]).unwrap();
    let err = load_all(&root);
    assert!(err.contains("0000000001.png") && err.contains("truncated or corrupt"), "{err}");
}

#[test]
fn corrupt_png_names_the_file() {
    let root = fixture_copy("corrupt");
    std::fs::write(image(&root, 0), b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    let err = load_all(&root);
    assert!(err.contains("0000000000.png") && err.contains("PNG"), "{err}");
}

#[test]
fn image_of_the_wrong_size_names_the_file_and_both_sizes() {
    let root = fixture_copy("size");
    image::RgbImage::new(25, 8).save(image(&root, 2)).unwrap();
    let err = load_all(&root);
    assert!(
        err.contains("0000000002.png") && err.contains("24x8") && err.contains("25x8"),
        "{err}"
    );
}

#[test]
fn split_line_naming_a_missing_frame_names_file_and_line() {
    let root = fixture_copy("split");
    let split = root.join("splits/train_files.txt");
    let mut text = std::fs::read_to_string(&split).unwrap();
    text += &format!("{DRIVE} 3 l\n");
    std::fs::write(&split, text).unwrap();
    let err = open(&root).unwrap_err().to_string();
    assert!(err.contains("train_files.txt line 3") && err.contains("0000000004.png"), "{err}");
}

#[test]
fn calibration_with_a_missing_key_names_file_and_key() {
    let root = fixture_copy("calib");
    let path = root.join("2011_09_26/calib_cam_to_cam.txt");
    let text: String = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("P_rect_02"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&path, text).unwrap();
    let err = open(&root).unwrap_err().to_string();
    assert!(err.contains("calib_cam_to_cam.txt") && err.contains("P_rect_02"), "{err}");
    // A wrong number of values names the line.
    let text =
        std::fs::read_to_string(&path).unwrap().replace("S_rect_02: 2.400000e+01", "S_rect_02:");
    std::fs::write(&path, text).unwrap();
    let err = open(&root).unwrap_err().to_string();
    assert!(
        err.contains("line") && err.contains("S_rect_02") && err.contains("expected 2 numbers"),
        "{err}"
    );
}

#[test]
fn velodyne_file_of_a_bad_size_names_the_file() {
    let root = fixture_copy("velodyne");
    let path = root.join(DRIVE).join("velodyne_points/data/0000000001.bin");
    let mut bytes = std::fs::read(&path).unwrap();
    bytes.push(0);
    std::fs::write(&path, bytes).unwrap();
    let data = open(&root).unwrap();
    let err = data.ground_truth(0, GroundTruthSource::Velodyne).unwrap_err().to_string();
    assert!(err.contains("0000000001.bin") && err.contains("81 bytes"), "{err}");
}

#[test]
fn unwritable_output_directory_fails_cleanly() {
    let dir = scratch("unwritable");
    let blocker = dir.join("a_file");
    std::fs::write(&blocker, b"x").unwrap();
    let out = blocker.join("dataset");
    let spec = Profile::Smoke.spec(1, None).unwrap();
    let err = generate(&spec, &out, &|| {}).unwrap_err().to_string();
    assert!(err.contains("a_file"), "{err}");
    assert!(!out.exists());
    // A non-empty existing directory is refused, not overwritten.
    let err = generate(&spec, &dir, &|| {}).unwrap_err().to_string();
    assert!(err.contains("non-empty"), "{err}");
    assert_eq!(std::fs::read(&blocker).unwrap(), b"x");
}

#[test]
fn atomic_writes_replace_whole_files_and_leave_no_temporaries() {
    let dir = scratch("atomic");
    let path = dir.join("sub/file.txt");
    write_atomic(&path, b"first").unwrap();
    write_atomic(&path, b"second").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"second");
    assert!(!temporary_path(&path).exists());
    // Writing where a directory stands fails and keeps the directory.
    std::fs::create_dir_all(dir.join("taken")).unwrap();
    assert!(write_atomic(&dir.join("taken"), b"x").is_err());
    assert!(dir.join("taken").is_dir());
    assert!(!temporary_path(&dir.join("taken")).exists());
    let names: Vec<_> =
        std::fs::read_dir(dir.join("sub")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("file.txt")]);
}
