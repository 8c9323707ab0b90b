//! Every input a run reads is checked before its folder is created: a bad frame, scan,
//! calibration, split line or weights file is refused with exit code 2, naming the file (and
//! line, key or tensor), and leaves no run folder behind, so the next good run starts. Each
//! case fails on the behaviour of ac17b3b, which found it only during or after training.
//!
//! The runs are `reproduce M3 --profile full` on a fabricated KITTI tree (JPEG frames,
//! monodepth2's split folders; `crate::train::kitti_recipe`): one step at 128x64.

use std::path::{Path, PathBuf};

use crate::hostile::{assert_exit, text};
use crate::train::kitti_recipe::{DRIVE, Tree, reproduce, reproduce_args, tree};

/// The run folder of the tree's M3 run.
fn run_folder(tree: &Tree) -> PathBuf {
    tree.runs.join("full-1steps-128x64-b2-pretrained/M3")
}

fn frame(tree: &Tree, f: u32) -> PathBuf {
    tree.root.join(DRIVE).join(format!("image_02/data/{f:010}.jpg"))
}

fn scan(tree: &Tree, f: u32) -> PathBuf {
    tree.root.join(DRIVE).join(format!("velodyne_points/data/{f:010}.bin"))
}

/// Runs the tree's M3 and checks that it was refused as bad input naming every one of
/// `named`, before any run folder was created; then that the run starts once `repair` undoes
/// the damage (the refusal left no stub that would block it).
#[track_caller]
fn refused_before_the_run(tree: &Tree, named: &[&str], repair: impl FnOnce()) {
    let output = reproduce(tree, &tree.weights, "jpg");
    assert_exit(&output, 2);
    for name in named {
        assert!(text(&output).contains(name), "no {name:?} in: {}", text(&output));
    }
    assert!(!run_folder(tree).exists(), "the refused run left {}", run_folder(tree).display());
    repair();
    assert_exit(&reproduce(tree, &tree.weights, "jpg"), 0);
}

/// Replaces `path`'s bytes by `bytes` and returns a closure that puts the original back.
fn damage(path: &Path, bytes: &[u8]) -> impl FnOnce() + use<> {
    let original = std::fs::read(path).unwrap();
    std::fs::write(path, bytes).unwrap();
    let path = path.to_path_buf();
    move || std::fs::write(&path, original).unwrap()
}

#[test]
fn a_jpeg_frame_cut_in_half_is_refused_before_training() {
    let tree = tree();
    let path = frame(&tree, 1);
    let bytes = std::fs::read(&path).unwrap();
    let repair = damage(&path, &bytes[..bytes.len() / 2]);
    refused_before_the_run(&tree, &[path.to_str().unwrap(), "cut short"], repair);
}

#[test]
fn a_frame_that_does_not_decode_is_refused_before_training() {
    let tree = tree();
    let path = frame(&tree, 4);
    let repair = damage(&path, b"\xff\xd8 not an image at all \xff\xd9");
    refused_before_the_run(&tree, &[path.to_str().unwrap(), "readable PNG or JPEG"], repair);
}

#[test]
fn an_empty_frame_is_refused_before_training() {
    let tree = tree();
    let path = frame(&tree, 3);
    let repair = damage(&path, b"");
    refused_before_the_run(&tree, &[path.to_str().unwrap()], repair);
}

#[test]
fn a_frame_of_the_wrong_size_is_refused_before_training() {
    let tree = tree();
    let path = frame(&tree, 5);
    let mut small = Vec::new();
    image::codecs::jpeg::JpegEncoder::new(&mut small)
        .encode(&[128u8; 32 * 16 * 3], 32, 16, image::ExtendedColorType::Rgb8)
        .unwrap();
    let repair = damage(&path, &small);
    refused_before_the_run(&tree, &[path.to_str().unwrap(), "found 32x16"], repair);
}

#[test]
fn a_truncated_test_scan_is_refused_before_training() {
    let tree = tree();
    let path = scan(&tree, 2);
    let bytes = std::fs::read(&path).unwrap();
    let repair = damage(&path, &bytes[..bytes.len() - 5]);
    refused_before_the_run(&tree, &[path.to_str().unwrap(), "truncated"], repair);
}

#[test]
fn an_empty_test_scan_is_refused_before_training() {
    let tree = tree();
    let path = scan(&tree, 3);
    let repair = damage(&path, b"");
    refused_before_the_run(&tree, &["test_files.txt line 2", "no valid pixel"], repair);
}

#[test]
fn a_test_scan_of_nans_is_refused_before_training() {
    let tree = tree();
    let path = scan(&tree, 2);
    let nans: Vec<u8> = (0..64).flat_map(|_| f32::NAN.to_le_bytes()).collect();
    let repair = damage(&path, &nans);
    refused_before_the_run(&tree, &["test_files.txt line 1", "no valid pixel"], repair);
}

#[test]
fn an_empty_test_split_is_refused_before_training() {
    let tree = tree();
    let path = tree.splits.join("eigen/test_files.txt");
    let repair = damage(&path, b"");
    refused_before_the_run(&tree, &[path.to_str().unwrap(), "at least one test image"], repair);
}

#[test]
fn a_negative_focal_length_is_refused_naming_the_file_line_and_key() {
    let tree = tree();
    let path = tree.root.join("2011_09_26/calib_cam_to_cam.txt");
    let original = std::fs::read_to_string(&path).unwrap();
    let line = original.lines().position(|l| l.starts_with("P_rect_02:")).unwrap() + 1;
    let edited = original.replacen("P_rect_02: 1.200000e+02", "P_rect_02: -1.200000e+02", 1);
    assert_ne!(edited, original);
    let repair = damage(&path, edited.as_bytes());
    let at = format!("calib_cam_to_cam.txt line {line}, key `P_rect_02`");
    refused_before_the_run(&tree, &[&at, "positive focal lengths"], repair);
}

#[test]
fn a_split_line_that_leaves_the_data_root_is_refused_naming_the_split_file_and_line() {
    let tree = tree();
    let path = tree.splits.join("eigen_zhou/train_files.txt");
    let original = std::fs::read_to_string(&path).unwrap();
    let edited = format!("{original}../../etc 1 l\n");
    let line = edited.lines().count();
    let repair = damage(&path, edited.as_bytes());
    let at = format!("{}: line {line}", path.display());
    refused_before_the_run(&tree, &[&at, "leaves it"], repair);
}

#[test]
fn a_frame_that_is_a_directory_is_named_as_one_without_the_ext_hint() {
    let tree = tree();
    let path = frame(&tree, 4);
    let original = std::fs::read(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    std::fs::create_dir(&path).unwrap();
    let output = reproduce(&tree, &tree.weights, "jpg");
    assert_exit(&output, 2);
    assert!(text(&output).contains("is a directory"), "{}", text(&output));
    assert!(!text(&output).contains("--ext"), "{}", text(&output));
    assert!(!run_folder(&tree).exists());
    std::fs::remove_dir(&path).unwrap();
    std::fs::write(&path, original).unwrap();
}

/// The tree's M3 run with the value of each `(flag, value)` of `edits` replaced.
fn reproduce_edited(tree: &Tree, edits: &[(&str, &str)]) -> std::process::Output {
    let mut args = reproduce_args(tree, Some(&tree.weights), "jpg");
    for (flag, value) in edits {
        let at = args.iter().position(|a| a == flag).expect("a flag reproduce passes") + 1;
        args[at] = value.to_string();
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    crate::hostile::run_in(&crate::common::repo_root(), &args)
}

#[test]
fn a_validation_split_file_named_but_missing_is_refused() {
    let tree = tree();
    let split = |name: &str| tree.splits.join(name).display().to_string();
    let missing = split("eigen_zhou/no_such_val_files.txt");
    let files = format!(
        "{},{missing},{}",
        split("eigen_zhou/train_files.txt"),
        split("eigen/test_files.txt")
    );
    let output = reproduce_edited(&tree, &[("--split", &files)]);
    assert_exit(&output, 2);
    assert!(text(&output).contains(&missing), "{}", text(&output));
    assert!(!run_folder(&tree).exists());
}

#[test]
fn float16_weights_are_refused_naming_a_tensor_before_training() {
    let tree = tree();
    let half = tree.root.with_file_name("resnet18-half.safetensors");
    let entries = crate::common::state_dict::torchvision_keys(
        monodepth_repro::nn::resnet::BlockKind::Basic,
        [2, 2, 2, 2],
        64,
    );
    crate::common::state_dict::write_float16_safetensors(&half, &entries);
    let output = reproduce(&tree, &half, "jpg");
    assert_exit(&output, 2);
    let message = text(&output);
    assert!(message.contains(half.to_str().unwrap()), "{message}");
    assert!(message.contains("conv1.weight: expected float32, found F16"), "{message}");
    assert!(!run_folder(&tree).exists());
}

#[test]
fn weights_holding_a_nan_are_refused_naming_the_tensor_before_training() {
    let tree = tree();
    let bad = tree.root.with_file_name("resnet18-nan.safetensors");
    let entries = crate::common::state_dict::torchvision_keys(
        monodepth_repro::nn::resnet::BlockKind::Basic,
        [2, 2, 2, 2],
        64,
    );
    let values = |name: &str, count: usize| -> Vec<f32> {
        let mut v = vec![0.01; count];
        if name == "layer2.0.conv1.weight" {
            v[7] = f32::NAN;
        }
        v
    };
    crate::common::state_dict::write_safetensors(&bad, &entries, &values);
    let output = reproduce(&tree, &bad, "jpg");
    assert_exit(&output, 2);
    let message = text(&output);
    assert!(
        message.contains("layer2.0.conv1.weight: expected finite values, found 1"),
        "{message}"
    );
    assert!(!run_folder(&tree).exists());
}

#[test]
fn a_step_larger_than_the_memory_is_refused_before_anything_is_read_or_created() {
    let tree = tree();
    let output = reproduce_edited(&tree, &[("--batch-size", "256"), ("--resolution", "2048x1024")]);
    assert_exit(&output, 2);
    assert!(text(&output).contains("GiB of memory"), "{}", text(&output));
    assert!(!tree.runs.exists(), "{}", text(&output));
}

#[test]
fn a_resolution_beyond_the_maximum_is_refused_naming_it() {
    let tree = tree();
    let output = reproduce_edited(&tree, &[("--resolution", "4096x4096")]);
    assert_exit(&output, 2);
    assert!(text(&output).contains("at most 2048x1024"), "{}", text(&output));
    assert!(!tree.runs.exists());
}

#[test]
fn a_byte_order_mark_before_a_split_file_is_not_part_of_its_first_folder() {
    let path = Path::new("train_files.txt");
    let entries = monodepth_repro::data::splits::parse_split(
        path,
        "\u{feff}2011_09_26/2011_09_26_drive_0001_sync 1 l\n",
    )
    .unwrap();
    assert_eq!(entries[0].folder, "2011_09_26/2011_09_26_drive_0001_sync");
}
