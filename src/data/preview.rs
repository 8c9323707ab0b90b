//! Preview images for people: RGB frames, colour-mapped depth and moving-object masks.
//!
//! Depth is shown as disparity (1 / depth, the quantity the networks predict) through a
//! fixed dark-purple-orange-yellow ramp (a "magma"-like map written from its anchor colours);
//! invalid pixels are black.

use std::path::{Path, PathBuf};

use crate::data::camera::exposure;
use crate::data::io::write_atomic;
use crate::data::kitti_format::{encode_grey_png, encode_rgb_png};
use crate::data::render::{MAX_DEPTH_M, render_frame};
use crate::data::scene::build_scene;
use crate::data::spec::DatasetSpec;
use crate::error::{Error, Result};

const RAMP: [[f64; 3]; 5] = [
    [0.0, 0.0, 0.02],
    [0.32, 0.07, 0.50],
    [0.72, 0.21, 0.47],
    [0.98, 0.55, 0.25],
    [0.99, 0.99, 0.75],
];

/// Colour of `t` in [0, 1] on the ramp.
pub fn colour_map(t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0) * (RAMP.len() - 1) as f64;
    let i = (t.floor() as usize).min(RAMP.len() - 2);
    let f = t - i as f64;
    std::array::from_fn(|c| {
        ((RAMP[i][c] + (RAMP[i + 1][c] - RAMP[i][c]) * f) * 255.0).round() as u8
    })
}

/// Depth shown in the brightest colour; anything nearer saturates.
const PREVIEW_NEAR_M: f64 = 3.0;

/// Colour-maps depths (metres, 0 = invalid) as disparity: `t = (1/d - 1/80) / (1/3 - 1/80)`.
pub fn colour_depth(depth: &[f64]) -> Vec<[u8; 3]> {
    let (lo, hi) = (1.0 / MAX_DEPTH_M, 1.0 / PREVIEW_NEAR_M);
    depth
        .iter()
        .map(
            |&d| if d > 0.0 { colour_map((1.0 / d - lo) / (hi - lo).max(1e-9)) } else { [0, 0, 0] },
        )
        .collect()
}

/// Renders frame `frame` of the first `count` drives and writes
/// `<drive>_<frame>_{rgb,depth,mask}.png` into `out`. Returns the files.
///
/// # Errors
/// `count` of 0 or more than the dataset's drives, `frame` not below the length of every
/// previewed drive (nothing is written then), or a file that cannot be written.
pub fn write_previews(
    spec: &DatasetSpec,
    out: &Path,
    count: usize,
    frame: u32,
) -> Result<Vec<PathBuf>> {
    let drives = spec.sequences.len();
    if count == 0 || count > drives {
        return Err(Error::invalid(
            "--count",
            format!("expected a number of drives from 1 to {drives}, found {count}"),
        ));
    }
    let shortest = spec.sequences[..count].iter().map(|s| s.frames).min().unwrap_or(0);
    if frame >= shortest {
        return Err(Error::invalid(
            "--frame",
            format!(
                "expected a frame index below {shortest} (the shortest of the {count} previewed drives has {shortest} frames), found {frame}"
            ),
        ));
    }
    let mut written = Vec::new();
    for seq in spec.sequences.iter().take(count) {
        let f = frame;
        let scene = build_scene(spec.seed, seq);
        let r = render_frame(&scene, f, spec.width, spec.height, exposure(spec.seed, seq, f));
        let stem = format!("drive_{:04}_{:010}", seq.index + 1, f);
        let rgb = out.join(format!("{stem}_rgb.png"));
        write_atomic(&rgb, &encode_rgb_png(spec.width, spec.height, &r.rgb)?)?;
        let depth = out.join(format!("{stem}_depth.png"));
        write_atomic(
            &depth,
            &encode_rgb_png(spec.gt_width(), spec.gt_height(), &colour_depth(&r.depth_gt))?,
        )?;
        let mask = out.join(format!("{stem}_mask.png"));
        let m: Vec<u8> = r.moving.iter().map(|&b| if b { 255 } else { 0 }).collect();
        write_atomic(&mask, &encode_grey_png(spec.width, spec.height, &m)?)?;
        written.extend([rgb, depth, mask]);
    }
    Ok(written)
}
