//! The tie between the synthetic data and the crate's geometry (issue 4, item 6): warping
//! frame t-1 or t+1 into frame t with the exact ground-truth depth and pose, through
//! `ops::geometry::inverse_warp`, reproduces frame t on static, visible pixels. The renderer
//! has its own f64 camera code, so a convention bug on either side (pose direction,
//! intrinsics, pixel centres) shows up here.

use burn::tensor::{Tensor, TensorData};
use monodepth_repro::backend::default_device;
use monodepth_repro::data::profile::{DEFAULT_SEED, Profile};
use monodepth_repro::data::truth::{FrameTruth, frame_truth};
use monodepth_repro::ops::geometry::{
    CornerAlignment, backproject_depth, inverse_warp, kitti_intrinsics, project_3d,
};

use crate::common::values;

/// Surfaces fade into the sky from 72 m on (render::FOG_START_M): keep nearer pixels only.
const MAX_DEPTH_M: f32 = 60.0;

struct WarpError {
    median: f32,
    mean: f32,
    pixels: usize,
}

fn mat(m: [f32; 16]) -> Tensor<3> {
    Tensor::from_data(TensorData::new(m.to_vec(), [1, 4, 4]), &default_device())
}

fn image(rgb: &[[u8; 3]], h: usize, w: usize) -> Tensor<4> {
    let mut data = vec![0.0f32; 3 * h * w];
    for (i, px) in rgb.iter().enumerate() {
        for c in 0..3 {
            data[c * h * w + i] = px[c] as f32 / 255.0;
        }
    }
    Tensor::from_data(TensorData::new(data, [1, 3, h, w]), &default_device())
}

/// Warps source `offset` into the target and returns the per-pixel L1 error statistics over
/// static pixels nearer than [`MAX_DEPTH_M`] whose projection lands inside the source.
fn warp_error(
    truth: &FrameTruth,
    offset: i32,
    transform: [f32; 16],
    k: ([f32; 16], [f32; 16]),
) -> WarpError {
    let (w, h) = (truth.intrinsics.width as usize, truth.intrinsics.height as usize);
    let device = default_device();
    let depth: Vec<f32> = truth.depth.iter().map(|&d| if d > 0.0 { d } else { 1000.0 }).collect();
    let depth = Tensor::<4>::from_data(TensorData::new(depth, [1, 1, h, w]), &device);
    let source = image(&truth.rgb[if offset < 0 { 0 } else { 2 }], h, w);
    let target = values(image(&truth.rgb[1], h, w));
    let warped = values(inverse_warp(
        source,
        depth.clone(),
        mat(transform),
        mat(k.0),
        mat(k.1),
        CornerAlignment::Aligned,
    ));
    let (grid, z) = project_3d(backproject_depth(depth, mat(k.1)), mat(k.0), mat(transform), h, w);
    let (grid, z) = (values(grid), values(z));
    let mut errors: Vec<f32> = (0..h * w)
        .filter(|&i| {
            let d = truth.depth[i];
            let inside = grid[2 * i].abs() < 1.0 && grid[2 * i + 1].abs() < 1.0 && z[i] > 0.0;
            d > 0.0 && d < MAX_DEPTH_M && !truth.moving[i] && inside
        })
        .map(|i| {
            (0..3).map(|c| (warped[c * h * w + i] - target[c * h * w + i]).abs()).sum::<f32>() / 3.0
        })
        .collect();
    errors.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    WarpError { median: errors[errors.len() / 2], mean, pixels: errors.len() }
}

fn to_f32(m: [[f64; 4]; 4]) -> [f32; 16] {
    let mut out = [0.0; 16];
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            out[4 * i + j] = *v as f32;
        }
    }
    out
}

#[test]
fn the_crates_intrinsics_are_the_renderers() {
    let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
    let truth = frame_truth(&spec, 0, 4).unwrap();
    let i = truth.intrinsics;
    let (k, _) = kitti_intrinsics(i.width as usize, i.height as usize);
    for (ours, theirs) in [(k[0], i.fx), (k[5], i.fy), (k[2], i.cx), (k[6], i.cy)] {
        assert!((ours as f64 - theirs).abs() < 1e-4, "{ours} vs {theirs}");
    }
}

#[test]
fn warping_neighbours_with_true_depth_and_pose_reproduces_the_target() {
    let spec = Profile::Smoke.spec(DEFAULT_SEED, Some((224, 64))).unwrap();
    // At the mini resolution 224x64. Drive 0, frame 4: the camera moves and no frame of the triplet changes exposure.
    let truth = frame_truth(&spec, 0, 4).unwrap();
    assert!(!truth.has_exposure_change());
    let (w, h) = (truth.intrinsics.width as usize, truth.intrinsics.height as usize);
    let k = kitti_intrinsics(w, h);
    let mut report = String::new();
    for offset in [-1, 1] {
        let good =
            warp_error(&truth, offset, to_f32(truth.target_to_source(offset).to_matrix()), k);
        // The pose direction flipped: the source-to-target transform instead.
        let flipped = warp_error(
            &truth,
            offset,
            to_f32(truth.target_to_source(offset).inverse().to_matrix()),
            k,
        );
        // The intrinsics convention broken: K of the ground truth's resolution (twice the
        // input) used for the input images, so the principal point sits at the lower right.
        // (Swapping fx and fy would not show: for forward motion the focal length cancels.)
        let wrong_k = kitti_intrinsics(2 * w, 2 * h);
        let swapped =
            warp_error(&truth, offset, to_f32(truth.target_to_source(offset).to_matrix()), wrong_k);
        report.push_str(&format!(
            "offset {offset:+}: true median {:.4} mean {:.4} ({} px); pose flipped median {:.4} mean {:.4}; K of the wrong size median {:.4} mean {:.4}\n",
            good.median, good.mean, good.pixels, flipped.median, flipped.mean, swapped.median, swapped.mean
        ));
        // Bounds: the RGB is 2x2 supersampled while the depth is the pixel-centre value, and
        // occlusions are not masked, so the error is small but not zero. Measured (flex, this
        // machine): true median 0.0026 / 0.0024 and mean 0.018 / 0.019 for t-1 / t+1; pose
        // flipped median 0.018; wrong-size K median 0.023 / 0.026.
        assert!(good.median < 0.005 && good.mean < 0.03, "{report}");
        assert!(good.pixels > w * h / 4, "too few pixels compared: {report}");
        assert!(flipped.median > 4.0 * good.median && flipped.mean > good.mean + 0.005, "{report}");
        assert!(swapped.median > 4.0 * good.median && swapped.mean > good.mean + 0.005, "{report}");
    }
    println!("{report}");
}
