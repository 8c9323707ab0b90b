//! The loss's masks against the renderer's truth, measured after training
//! on the test drives' triplets at the finest scale, in validation mode, without tie noise:
//!
//! - **Auto-masking** (AM rows): the share of target pixels it removes (the un-warped
//!   source's error below the warped one), on moving-object pixels, in frames where the
//!   camera stands still, and on the other pixels. Auto-masking exists for the first two
//!   (objects that move with the camera, a static camera); the third is the static scene
//!   seen from a moving camera, which it should keep.
//! - **Min reprojection** (MR and M+D rows): on the pixels that exactly one source sees (the
//!   other has it occluded or out of view, [`true_visibility`] from the true depth and
//!   poses), the share where the per-pixel minimum picks the source that sees it (M+D: the
//!   minimum after its penalty). 0.5 is a coin.
//! - **Depth consistency** (DC and M+D rows): the sources its mask rejects against those that
//!   do not see the point, as precision, recall and IoU over both sources.
//!
//! Pixels without truth ([`Visibility::Unknown`]: sky, moving objects) are left out of the
//! last two. Not checksummed (`diagnostics.json`): a function of the final weights and the
//! data.

use burn::tensor::{Device, Tensor};

use crate::data::drive_files::read_poses;
use crate::data::kitti_format::read_depth_png;
use crate::data::layout::{dense_depth_path, moving_mask_path};
use crate::data::loader::KittiDataset;
use crate::diagnostics::masks::{
    AutoMaskRemoval, AutoMaskTally, MaskTruth, SourceChoice, Tally, rejection_agreement,
    source_choice,
};
use crate::diagnostics::occlusion::{FrameDepth, Visibility, target_to_source, true_visibility};
use crate::diagnostics::{FrameClass, MaskAgreement, frame_class};
use crate::error::Result;
use crate::host::HostTensor;
use crate::ops::masks::min_reprojection;
use crate::ops::sources::penalized_min_reprojection;
use crate::train::config::TrainConfig;
use crate::train::loss::{
    auto_masked, identity_errors, kitti_camera, motion_terms, reduce_sources, source_errors,
};
use crate::train::plan::{AutoMasking, OcclusionHandling};
use crate::train::step::{StepFrames, StepOutputs};
use crate::train::test_pass::TestMeasure;

/// The truth of one target image at the training resolution: each source's visibility and
/// the target's moving mask and frame class; `None` when the data has no such truth (real
/// KITTI) or its ground truth is not at twice the training resolution.
struct ImageTruth {
    visibility: [Vec<Visibility>; 2],
    moving: Vec<bool>,
    class: FrameClass,
}

/// A frame's dense depth and moving mask at `(w, h)`: the ground truth's pixel `(2u, 2v)`
/// lies on the ray of pixel `(u, v)`; `None` when a file is missing or another size.
fn frame_depth(
    test: &KittiDataset,
    folder: &str,
    frame: u32,
    index: usize,
    (w, h): (usize, usize),
) -> Result<Option<(Vec<f32>, Vec<bool>)>> {
    let entry = &test.entries()[index];
    let (depth_path, mask_path) = (
        dense_depth_path(test.root(), folder, frame, entry.side),
        moving_mask_path(test.root(), folder, frame, entry.side),
    );
    if !depth_path.is_file() || !mask_path.is_file() {
        return Ok(None);
    }
    let dense = read_depth_png(&depth_path)?;
    if (dense.width as usize, dense.height as usize) != (2 * w, 2 * h) {
        return Ok(None);
    }
    let depth = (0..w * h).map(|p| dense.data[(2 * (p / w)) * 2 * w + 2 * (p % w)]).collect();
    let mask = crate::data::loader::read_mask_png(&mask_path)?;
    if mask.1 != (w as u32, h as u32) {
        return Ok(None);
    }
    Ok(Some((depth, mask.0)))
}

fn image_truth(
    test: &KittiDataset,
    index: usize,
    size: (usize, usize),
) -> Result<Option<ImageTruth>> {
    let entry = &test.entries()[index];
    let Some(poses) = read_poses(test.root(), &entry.folder)? else { return Ok(None) };
    let Some(exposure) = crate::data::drive_files::read_exposure(test.root(), &entry.folder)?
    else {
        return Ok(None);
    };
    let t = entry.frame as usize;
    let positions: Vec<[f64; 3]> = poses.iter().map(|p| [p[0][3], p[1][3], p[2][3]]).collect();
    let Some(class) = frame_class(&positions, &exposure, t) else { return Ok(None) };
    let Some((depth, moving)) = frame_depth(test, &entry.folder, entry.frame, index, size)? else {
        return Ok(None);
    };
    let k = test.intrinsics();
    let mut visibility = Vec::new();
    for source in [t - 1, t + 1] {
        let Some((s_depth, s_moving)) =
            frame_depth(test, &entry.folder, source as u32, index, size)?
        else {
            return Ok(None);
        };
        visibility.push(true_visibility(
            FrameDepth { depth: &depth, moving: &moving },
            FrameDepth { depth: &s_depth, moving: &s_moving },
            size,
            (k.fx, k.fy, k.cx, k.cy),
            target_to_source(poses[t], poses[source]),
        ));
    }
    let visibility = [visibility.remove(0), visibility.remove(0)];
    Ok(Some(ImageTruth { visibility, moving, class }))
}

/// The values of a `[B, C, H, W]` tensor on the host.
fn host(t: Tensor<4>) -> Vec<f32> {
    HostTensor::from_tensor(t).data
}

/// The masks of a row against the truth, gathered batch by batch over the test pass
/// ([`crate::train::test_pass`]) and summed up by [`MaskMeasure::finish`]. A batch whose
/// images lack the truth (real KITTI, or ground truth at another size) ends the measure:
/// the row then has no mask record.
pub struct MaskMeasure<'a> {
    config: &'a TrainConfig,
    auto: bool,
    minimum: bool,
    consistency: bool,
    /// Whether every image so far had its truth.
    with_truth: bool,
    removal: AutoMaskTally,
    choice: Tally,
    agreement: Option<MaskAgreement>,
}

impl<'a> MaskMeasure<'a> {
    /// The measure of `config`'s row; `None` when the row has none of the three masks.
    pub fn new(config: &'a TrainConfig) -> Option<MaskMeasure<'a>> {
        let plan = &config.plan;
        let auto = matches!(plan.auto_mask, AutoMasking::On { .. });
        let minimum = matches!(
            plan.occlusion,
            OcclusionHandling::MinReprojection | OcclusionHandling::Both { .. }
        );
        let consistency = plan.occlusion.uses_depth_consistency();
        (auto || minimum || consistency).then(|| MaskMeasure {
            config,
            auto,
            minimum,
            consistency,
            with_truth: true,
            removal: AutoMaskTally::default(),
            choice: Tally::default(),
            agreement: None,
        })
    }

    /// The record; `None` when some image had no truth.
    pub fn finish(self) -> Option<MaskTruth> {
        let removal = &self.removal;
        self.with_truth.then(|| MaskTruth {
            auto_mask: self.auto.then(|| AutoMaskRemoval {
                moving_pixels: removal.moving.pixels,
                moving_removed: removal.moving.share(),
                still_frame_pixels: removal.still_frame.pixels,
                still_frame_removed: removal.still_frame.share(),
                other_pixels: removal.other.pixels,
                other_removed: removal.other.share(),
            }),
            min_reprojection: self.minimum.then(|| SourceChoice {
                pixels: self.choice.pixels,
                picks_visible: self.choice.share(),
            }),
            depth_consistency: self.agreement,
        })
    }

    /// Each image's masks, as the loss makes them at the finest scale: what auto-masking
    /// keeps, the source the minimum picks, the sources depth consistency rejects.
    fn masks(
        &self,
        frames: &StepFrames,
        out: &StepOutputs,
        batch: usize,
        device: &Device,
    ) -> Result<ImageMasks> {
        let (plan, steps) = (&self.config.plan, self.config.steps);
        let (width, height) = self.config.resolution;
        let (k, inv_k) = kitti_camera(batch, width as usize, height as usize, device);
        let (_, fields) = motion_terms(plan, out, steps, device)?;
        let (errors, consistent) = source_errors(plan, out, frames, (&k, &inv_k), &fields, 0)?;
        let kept = match identity_errors(plan, frames) {
            Some(identity) if self.auto => {
                let (reduced, _) =
                    reduce_sources(plan.occlusion, errors.clone(), consistent.clone());
                let noise = identity.zeros_like();
                Some(host(auto_masked(reduced, identity, noise).1))
            }
            _ => None,
        };
        let picked = self.minimum.then(|| {
            host(match (plan.occlusion, consistent.is_empty()) {
                (OcclusionHandling::Both { penalty }, false) => {
                    let mask = Tensor::cat(consistent.clone(), 1);
                    penalized_min_reprojection(errors.clone(), mask, penalty).2
                }
                _ => min_reprojection(errors.clone()).1,
            })
        });
        let rejected = (self.consistency && !consistent.is_empty())
            .then(|| consistent.iter().map(|m| host(m.clone())).collect::<Vec<_>>());
        Ok(ImageMasks { kept, picked, rejected })
    }
}

/// A batch's masks on the host, `[B, 1, H, W]` each (`rejected`: one per source).
struct ImageMasks {
    kept: Option<Vec<f32>>,
    picked: Option<Vec<f32>>,
    rejected: Option<Vec<Vec<f32>>>,
}

impl TestMeasure for MaskMeasure<'_> {
    fn add(
        &mut self,
        triplets: &KittiDataset,
        chunk: &[usize],
        frames: &StepFrames,
        out: &StepOutputs,
        device: &Device,
    ) -> Result<()> {
        if !self.with_truth {
            return Ok(());
        }
        let (width, height) = self.config.resolution;
        let size = (width as usize, height as usize);
        let mut truths = Vec::new();
        for &index in chunk {
            match image_truth(triplets, index, size)? {
                Some(truth) => truths.push(truth),
                None => {
                    self.with_truth = false;
                    return Ok(());
                }
            }
        }
        let masks = self.masks(frames, out, chunk.len(), device)?;
        let pixels = size.0 * size.1;
        for (b, truth) in truths.iter().enumerate() {
            let image = b * pixels..(b + 1) * pixels;
            if let Some(kept) = &masks.kept {
                let still = truth.class.camera_still;
                self.removal.add_image(&kept[image.clone()], &truth.moving, still);
            }
            if let Some(picked) = &masks.picked {
                let [a, c] = [&truth.visibility[0][..], &truth.visibility[1][..]];
                self.choice = self.choice.combine(source_choice(&picked[image.clone()], [a, c]));
            }
            if let Some(rejected) = &masks.rejected {
                for (j, mask) in rejected.iter().enumerate() {
                    let counts = rejection_agreement(&mask[image.clone()], &truth.visibility[j]);
                    self.agreement = Some(self.agreement.map_or(counts, |a| a.combine(counts)));
                }
            }
        }
        Ok(())
    }
}
