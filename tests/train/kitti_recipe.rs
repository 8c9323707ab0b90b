//! The real-KITTI recipe end to end, through the binary, on a small tree fabricated here in
//! KITTI raw layout: calibration files in the format KITTI ships (a `calib_time:` line,
//! blank lines, trailing spaces), JPEG frames as monodepth2 advises converting them,
//! velodyne scans, monodepth2's split folders (`eigen_zhou` for training and validation with
//! unpadded frame numbers, `eigen` for the test with padded ones), and ImageNet-layout
//! ResNet-18 weights. The full profile runs at 128x64, batch 2, for one step: seconds.

use std::path::{Path, PathBuf};

use image::codecs::jpeg::JpegEncoder;
use monodepth_repro::nn::resnet::BlockKind;
use sha2::{Digest, Sha256};

use crate::common::state_dict::{torchvision_keys, write_safetensors};
use crate::hostile::{assert_exit, run_in, text};

pub(crate) const DRIVE: &str = "2011_09_26/2011_09_26_drive_0001_sync";
const SIZE: (u32, u32) = (256, 80);
const FRAMES: u32 = 6;

fn write(path: &Path, bytes: &[u8]) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap();
}

/// `calib_cam_to_cam.txt` as KITTI writes it: numbers in `%e`, a text line, blank lines and
/// trailing spaces.
fn cam_to_cam() -> String {
    let (w, h) = SIZE;
    let mut text = String::from("calib_time: 09-Jan-2012 13:57:47\ncorner_dist: 9.950000e-02\n\n");
    text += "R_rect_00: 1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 \n";
    for (cam, tx) in [(2, 4.485728e+01), (3, -3.395242e+02)] {
        text += &format!("S_rect_0{cam}: {:e} {:e} \n", w as f64, h as f64);
        text += &format!(
            "P_rect_0{cam}: 1.200000e+02 0.000000e+00 1.280000e+02 {tx:e} 0.000000e+00 1.200000e+02 4.000000e+01 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n\n"
        );
    }
    text
}

fn velo_to_cam() -> &'static str {
    "calib_time: 15-Mar-2012 11:37:16\nR: 0.000000e+00 -1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 -1.000000e+00 1.000000e+00 0.000000e+00 0.000000e+00 \nT: 0.000000e+00 -8.000000e-02 -2.700000e-01\ndelta_f: 0.000000e+00 0.000000e+00\ndelta_c: 0.000000e+00 0.000000e+00\n"
}

/// Frame `f` as JPEG: a smooth pattern that moves with the frame.
fn jpeg(f: u32) -> Vec<u8> {
    let (w, h) = SIZE;
    let mut rgb = Vec::with_capacity((w * h * 3) as usize);
    for v in 0..h {
        for u in 0..w {
            rgb.push(((u * 3 + f * 5) % 256) as u8);
            rgb.push(((v * 7 + u) % 256) as u8);
            rgb.push((128 + (u + v + f) % 64) as u8);
        }
    }
    let mut bytes = Vec::new();
    JpegEncoder::new_with_quality(&mut bytes, 90)
        .encode(&rgb, w, h, image::ExtendedColorType::Rgb8)
        .unwrap();
    bytes
}

/// 200 points in front of the car, 5-24 m away (x forward, y left, z up).
fn scan() -> Vec<u8> {
    let mut bytes = Vec::new();
    for i in 0..200u32 {
        let point = [
            5.0 + (i % 20) as f32,
            ((i * 7) % 40) as f32 * 0.15 - 3.0,
            -1.0 + (i % 5) as f32 * 0.2,
            0.5,
        ];
        for v in point {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    bytes
}

/// The KITTI raw tree at `root` and monodepth2's `splits/` folder at `splits`.
fn fabricate(root: &Path, splits: &Path) {
    let date = root.join("2011_09_26");
    write(&date.join("calib_cam_to_cam.txt"), cam_to_cam().as_bytes());
    write(&date.join("calib_velo_to_cam.txt"), velo_to_cam().as_bytes());
    for f in 0..FRAMES {
        let name = format!("{f:010}");
        write(&root.join(DRIVE).join(format!("image_02/data/{name}.jpg")), &jpeg(f));
        write(&root.join(DRIVE).join(format!("velodyne_points/data/{name}.bin")), &scan());
    }
    let lines =
        |frames: &[&str]| frames.iter().map(|f| format!("{DRIVE} {f} l\n")).collect::<String>();
    write(&splits.join("eigen_zhou/train_files.txt"), lines(&["1", "2", "3", "4"]).as_bytes());
    write(&splits.join("eigen_zhou/val_files.txt"), lines(&["2"]).as_bytes());
    write(&splits.join("eigen/test_files.txt"), lines(&["0000000002", "0000000003"]).as_bytes());
}

/// A full-width ResNet-18 state dict in torchvision's layout: batch norms at identity,
/// convolutions uniform in +-0.05 (a plausible scale; the values only need to be the file's).
pub(crate) fn resnet18_weights(path: &Path) {
    let entries = torchvision_keys(BlockKind::Basic, [2, 2, 2, 2], 64);
    let values = |name: &str, count: usize| -> Vec<f32> {
        let batch_norm =
            name.contains(".bn") || name.starts_with("bn") || name.contains("downsample.1");
        match name.rsplit('.').next().unwrap() {
            "running_var" => vec![1.0; count],
            "running_mean" | "bias" => vec![0.0; count],
            "weight" if batch_norm => vec![1.0; count],
            _ => (0..count).map(|i| ((i * 7919 % 1000) as f32 / 1000.0 - 0.5) * 0.1).collect(),
        }
    };
    write_safetensors(path, &entries, &values);
}

fn sha256(path: &Path) -> String {
    Sha256::digest(std::fs::read(path).unwrap()).iter().map(|b| format!("{b:02x}")).collect()
}

/// A fabricated KITTI tree ([`fabricate`]) with weights and a runs folder, in a scratch folder.
pub(crate) struct Tree {
    pub(crate) _dir: tempfile::TempDir,
    pub(crate) root: PathBuf,
    pub(crate) splits: PathBuf,
    pub(crate) weights: PathBuf,
    pub(crate) runs: PathBuf,
}

pub(crate) fn tree() -> Tree {
    let dir = tempfile::tempdir().unwrap();
    let (root, splits) = (dir.path().join("kitti_raw"), dir.path().join("monodepth2/splits"));
    fabricate(&root, &splits);
    let weights = dir.path().join("resnet18.safetensors");
    resnet18_weights(&weights);
    let runs = dir.path().join("runs");
    Tree { root, splits, weights, runs, _dir: dir }
}

/// `reproduce M3 --profile full` on the tree: 128x64, batch 2, one step (seconds).
pub(crate) fn reproduce(tree: &Tree, weights: &Path, ext: &str) -> std::process::Output {
    reproduce_with(tree, weights, ext, &[])
}

/// The arguments of [`reproduce`]: the tree's M3, full profile, 128x64, batch 2, one step,
/// starting from `weights` (none: random encoders).
pub(crate) fn reproduce_args(tree: &Tree, weights: Option<&Path>, ext: &str) -> Vec<String> {
    let mut args: Vec<String> = ["reproduce", "M3", "--profile", "full"].map(String::from).into();
    let mut option = |name: &str, value: &str| args.extend([name.to_string(), value.to_string()]);
    option("--data", tree.root.to_str().unwrap());
    option("--split", tree.splits.to_str().unwrap());
    option("--ext", ext);
    if let Some(weights) = weights {
        option("--encoder-weights", weights.to_str().unwrap());
    }
    option("--resolution", "128x64");
    option("--batch-size", "2");
    option("--steps", "1");
    option("--runs", tree.runs.to_str().unwrap());
    args
}

/// [`reproduce`] with `extra` arguments appended.
pub(crate) fn reproduce_with(
    tree: &Tree,
    weights: &Path,
    ext: &str,
    extra: &[&str],
) -> std::process::Output {
    let args = reproduce_args(tree, Some(weights), ext);
    let args: Vec<&str> = args.iter().map(String::as_str).chain(extra.iter().copied()).collect();
    run_in(&crate::common::repo_root(), &args)
}

#[test]
fn m3_trains_on_kitti_layout_with_monodepth2_splits_jpeg_and_imagenet_weights() {
    let tree = tree();
    let output = reproduce(&tree, &tree.weights, "jpg");
    assert_exit(&output, 0);
    let dir = tree.runs.join("full-1steps-128x64-b2-pretrained/M3");
    assert!(dir.join("checksums.json").is_file(), "{}", text(&output));
    let config: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("config.json")).unwrap()).unwrap();
    let named = serde_json::json!({"file": tree.weights.to_str().unwrap(), "sha256": sha256(&tree.weights)});
    assert_eq!(config["encoder_init"], serde_json::json!({"pretrained": named}), "{config:#}");
    assert_eq!(
        config["pose_init"],
        serde_json::json!({"pretrained": named}),
        "the pose encoder defaults to the depth encoder's file"
    );
    assert_eq!(config["data"]["image_format"], "jpeg");
    assert_eq!(config["resolution"], serde_json::json!([128, 64]));
    let checksums =
        monodepth_repro::record::RunChecksums::read(&dir.join("checksums.json")).unwrap();
    assert_eq!(checksums.depth_encoder_weights, Some(sha256(&tree.weights)));
    assert_eq!(checksums.pose_encoder_weights, Some(sha256(&tree.weights)));
    // The stored choices resolve back to the same file: the run is current for `report`.
    assert!(
        monodepth_repro::record::RunDir::new(&dir)
            .holds(monodepth_repro::record::Expected::Resolved)
            .unwrap()
    );
    let metrics: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("metrics.json")).unwrap()).unwrap();
    assert!(metrics.to_string().contains("abs_rel"), "{metrics}");
}

#[test]
fn weights_that_do_not_fit_are_refused_naming_the_file_and_leave_no_run_behind() {
    let tree = tree();
    let small = crate::common::repo_root().join("fixtures/weights/resnet18_w4.pth");
    let output = reproduce(&tree, &small, "jpg");
    assert_exit(&output, 2);
    let message = text(&output);
    assert!(message.contains("resnet18_w4.pth"), "{message}");
    assert!(
        message.contains(
            "mis-shaped key conv1.weight: expected shape [64, 3, 7, 7], found [4, 3, 7, 7]"
        ),
        "{message}"
    );
    assert!(!tree.runs.join("full-1steps-128x64-b2-pretrained/M3").exists(), "{message}");
}

#[test]
fn png_frames_asked_for_where_jpeg_ones_are_say_to_pass_ext_jpg() {
    let tree = tree();
    let output = reproduce(&tree, &tree.weights, "png");
    assert_exit(&output, 2);
    let message = text(&output);
    assert!(
        message.contains("0000000000.png does not exist (a .jpg file is there: pass --ext jpg)"),
        "{message}"
    );
    assert!(message.contains("eigen_zhou/train_files.txt line 1"), "{message}");
}

#[test]
fn the_full_profile_without_imagenet_weights_says_so_before_training() {
    let tree = tree();
    let args = reproduce_args(&tree, None, "jpg");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let output = run_in(&crate::common::repo_root(), &args);
    assert!(
        text(&output)
            .contains("warning: the full profile trains from randomly initialised encoders"),
        "{}",
        text(&output)
    );
    // With the weights there is no warning.
    let with = reproduce(&tree, &tree.weights, "jpg");
    assert_exit(&with, 0);
    assert!(!text(&with).contains("randomly initialised"), "{}", text(&with));
}
