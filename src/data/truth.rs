//! Exact ground truth of a synthetic frame and its neighbours, straight from the renderer
//! (not from the quantised PNGs): what a geometry test needs to warp frame t-1 or t+1 into
//! frame t.

use crate::data::camera::{Exposure, Intrinsics, exposure};
use crate::data::math::Pose;
use crate::data::render::render_frame;
use crate::data::scene::build_scene;
use crate::data::spec::{DatasetSpec, GT_SCALE};
use crate::error::{Error, Result};

/// Ground truth of target frame t of a drive, with its neighbours t-1 and t+1.
///
/// Arrays are row-major; index 0, 1, 2 of the triples are frames t-1, t, t+1.
#[derive(Debug, Clone)]
pub struct FrameTruth {
    /// Intrinsics of the RGB images (input resolution), exactly those used to render them.
    pub intrinsics: Intrinsics,
    /// Intrinsics of the ground truth (twice the input resolution).
    pub gt_intrinsics: Intrinsics,
    /// Camera-to-world poses of frames t-1, t, t+1.
    pub poses: [Pose; 3],
    /// The exposure (gain, bias) applied to frames t-1, t, t+1.
    pub exposures: [Exposure; 3],
    /// RGB images of frames t-1, t, t+1 (8-bit, as written to disk).
    pub rgb: [Vec<[u8; 3]>; 3],
    /// Depth (camera z, metres, f32 of the exact f64 hit; 0 = sky or beyond 80 m) of frame t at
    /// input resolution: the ray through input pixel (u, v), which is ground-truth pixel (2u, 2v).
    pub depth: Vec<f32>,
    /// Depth of frame t at ground-truth resolution (same convention).
    pub depth_gt: Vec<f32>,
    /// Moving-object mask of frame t at input resolution (any supersample on a moving object).
    pub moving: Vec<bool>,
    /// Moving-object mask of frame t at ground-truth resolution (pixel-centre ray).
    pub moving_gt: Vec<bool>,
}

impl FrameTruth {
    /// True when any of the three frames has a non-identity exposure.
    pub fn has_exposure_change(&self) -> bool {
        self.exposures.iter().any(Exposure::is_change)
    }

    /// The transform from frame t's camera coordinates to frame `t + offset`'s camera
    /// coordinates (`offset` = -1 or +1): `T = pose(t+offset)^-1 * pose(t)` (monodepth2's
    /// `cam_T_cam` for a source frame).
    ///
    /// # Panics
    /// If `offset` is not -1 or +1.
    pub fn target_to_source(&self, offset: i32) -> Pose {
        let source = match offset {
            -1 => self.poses[0],
            1 => self.poses[2],
            _ => panic!("FrameTruth::target_to_source: offset must be -1 or +1, got {offset}"),
        };
        source.inverse().compose(&self.poses[1])
    }
}

/// Renders the exact ground truth of frame `frame` of drive `sequence` (global index) of
/// `spec`.
///
/// # Errors
/// If the drive does not exist or `frame` is the first or last frame of the drive.
pub fn frame_truth(spec: &DatasetSpec, sequence: u32, frame: u32) -> Result<FrameTruth> {
    let seq = spec
        .sequence(sequence)
        .ok_or_else(|| Error::invalid("frame_truth", format!("no drive with index {sequence}")))?;
    if frame == 0 || frame + 1 >= seq.frames {
        return Err(Error::invalid(
            "frame_truth",
            format!(
                "expected a frame in 1..={} of drive {sequence} (it needs both neighbours), found {frame}",
                seq.frames.saturating_sub(2)
            ),
        ));
    }
    let scene = build_scene(spec.seed, seq);
    let frames = [frame - 1, frame, frame + 1];
    let rendered = frames
        .map(|f| render_frame(&scene, f, spec.width, spec.height, exposure(spec.seed, seq, f)));
    let target = &rendered[1];
    let gw = spec.gt_width() as usize;
    let (w, h) = (spec.width as usize, spec.height as usize);
    let scale = GT_SCALE as usize;
    let depth = (0..h)
        .flat_map(|v| (0..w).map(move |u| (v, u)))
        .map(|(v, u)| target.depth_gt[scale * v * gw + scale * u] as f32)
        .collect();
    Ok(FrameTruth {
        intrinsics: Intrinsics::for_size(spec.width, spec.height),
        gt_intrinsics: Intrinsics::for_size(spec.gt_width(), spec.gt_height()),
        poses: [rendered[0].pose, rendered[1].pose, rendered[2].pose],
        exposures: [rendered[0].exposure, rendered[1].exposure, rendered[2].exposure],
        depth,
        depth_gt: target.depth_gt.iter().map(|&d| d as f32).collect(),
        moving: target.moving.clone(),
        moving_gt: target.moving_gt.clone(),
        rgb: rendered.map(|r| r.rgb),
    })
}
