//! The synthetic LiDAR: a scan-line pattern of returns, their velodyne coordinates, and the
//! calibration that maps them back onto the ground-truth pixels.
//!
//! # Pattern
//! Returns lie on the rays through ground-truth pixel centres: every [`ROW_STEP`]-th row from
//! 2 degrees above the optical axis down to the bottom (a velodyne HDL-64 looks +2 to -24.8
//! degrees), every [`COLUMN_STEP`]-th column with a phase that shifts per row, over a
//! horizontal field of view twice the image's (returns outside the image are written to the
//! `.bin` and dropped by the projection, as on KITTI). Only hits up to 80 m return. About 5%
//! of ground-truth pixels get a return.
//!
//! # Calibration
//! The velodyne frame is KITTI's (x forward, y left, z up), 0.08 m above the camera, with no
//! rotation beyond the axis permutation: `x_velo = z_cam` exactly, so monodepth2's
//! `vel_depth=True` depth (the LiDAR forward coordinate) equals the camera depth. The
//! calibration's principal point is written in KITTI's 1-based convention (`cx + 1`,
//! `cy + 1`), so `generate_depth_map`'s `round(.) - 1` lands on the 0-based pixel whose centre
//! ray produced the return.

use crate::data::camera::Intrinsics;
use crate::data::kitti_format::format_calib_number;
use crate::data::math::Vec3;
use crate::data::render::{FrameScene, Sample};

/// Scan-line spacing in ground-truth rows.
pub const ROW_STEP: usize = 2;
/// Return spacing along a scan line, in ground-truth columns.
pub const COLUMN_STEP: usize = 5;
/// Height of the velodyne above the camera, metres.
pub const VELODYNE_ABOVE_CAMERA_M: f64 = 0.08;

/// One LiDAR return.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarReturn {
    /// Hit point in camera coordinates (x right, y down, z forward).
    pub camera: Vec3,
    /// Reflectance in [0, 1].
    pub reflectance: f64,
    /// The ground-truth pixel `(u, v)` of the ray, when it lies inside the image.
    pub pixel: Option<(u32, u32)>,
}

impl LidarReturn {
    /// The point in velodyne coordinates as stored in a KITTI `.bin` (float32).
    ///
    /// # Formula
    /// ```text
    /// x_velo = z_cam,  y_velo = -x_cam,  z_velo = -(y_cam + 0.08)
    /// ```
    pub fn velodyne(&self) -> [f32; 4] {
        let c = self.camera;
        [c.z as f32, -c.x as f32, -(c.y + VELODYNE_ABOVE_CAMERA_M) as f32, self.reflectance as f32]
    }
}

/// True when ground-truth row `v` is a scan line of a camera with `gt` intrinsics.
fn first_scan_row(gt: Intrinsics) -> usize {
    let tan_up = 0.034_920_769_491_747_9; // tan(2 degrees)
    (gt.cy - gt.fy * tan_up).ceil().max(0.0) as usize
}

/// The LiDAR returns of one frame. `grid` holds the samples of the extended ground-truth
/// grid (index = pixel + 1) of `fs`.
pub fn scan(fs: &FrameScene<'_>, grid: &[Sample], gt: Intrinsics) -> Vec<LidarReturn> {
    let (w, h) = (gt.width as i64, gt.height as i64);
    let grid_w = gt.width as usize + 2;
    let mut out = Vec::new();
    let first = first_scan_row(gt);
    for (line, v) in (first..h as usize).step_by(ROW_STEP).enumerate() {
        let phase = (line * 2) % COLUMN_STEP;
        let mut u = -(w / 2) + phase as i64;
        while u < w + w / 2 {
            let inside = u >= 0 && u < w;
            let sample = if inside {
                grid[(v + 1) * grid_w + u as usize + 1]
            } else {
                fs.sample(u as f64, v as f64)
            };
            if sample.depth > 0.0 {
                let ray = gt.ray(u as f64, v as f64);
                out.push(LidarReturn {
                    camera: ray * sample.depth,
                    reflectance: sample.reflectance,
                    pixel: inside.then_some((u as u32, v as u32)),
                });
            }
            u += COLUMN_STEP as i64;
        }
    }
    out
}

fn join(values: &[f64]) -> String {
    values.iter().map(|&v| format_calib_number(v)).collect::<Vec<_>>().join(" ")
}

/// `calib_cam_to_cam.txt` for cameras 00 and 02 (identical, rectified, no distortion) with
/// ground-truth intrinsics `gt`.
pub fn cam_to_cam_text(gt: Intrinsics) -> String {
    let (w, h) = (gt.width as f64, gt.height as f64);
    let k = [gt.fx, 0.0, gt.cx + 1.0, 0.0, gt.fy, gt.cy + 1.0, 0.0, 0.0, 1.0];
    let p = [gt.fx, 0.0, gt.cx + 1.0, 0.0, 0.0, gt.fy, gt.cy + 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let mut text = String::from("calib_time: 01-Jan-2030 00:00:00\ncorner_dist: 9.950000e-02\n");
    for cam in ["00", "02"] {
        text += &format!("S_{cam}: {}\n", join(&[w, h]));
        text += &format!("K_{cam}: {}\n", join(&k));
        text += &format!("D_{cam}: {}\n", join(&[0.0; 5]));
        text += &format!("R_{cam}: {}\n", join(&identity));
        text += &format!("T_{cam}: {}\n", join(&[0.0; 3]));
        text += &format!("S_rect_{cam}: {}\n", join(&[w, h]));
        text += &format!("R_rect_{cam}: {}\n", join(&identity));
        text += &format!("P_rect_{cam}: {}\n", join(&p));
    }
    text
}

/// `calib_velo_to_cam.txt` (see the module docs).
pub fn velo_to_cam_text() -> String {
    let r = [0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0];
    let t = [0.0, -VELODYNE_ABOVE_CAMERA_M, 0.0];
    format!(
        "calib_time: 01-Jan-2030 00:00:00\nR: {}\nT: {}\ndelta_f: {}\ndelta_c: {}\n",
        join(&r),
        join(&t),
        join(&[0.0, 0.0]),
        join(&[0.0, 0.0])
    )
}
