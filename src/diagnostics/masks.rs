//! The loss's masks scored against the renderer's truth, one image at a time: what auto-masking removes per truth class, which source the per-pixel minimum
//! picks where only one source sees the point, the sources depth consistency rejects against
//! those that do not see it, and the motion map thresholded into a mask against the moving
//! mask. Host values in, counts out: `train::mask_truth` and `train::components` run the
//! networks and add each image here. [`MaskTruth`] is the record of the whole test split
//! (`diagnostics.json`'s `masks`).

use crate::diagnostics::agreement::{MaskAgreement, mask_agreement};
use crate::diagnostics::occlusion::Visibility;
use serde::{Deserialize, Serialize};

/// A value of a `{0, 1}` mask below which the pixel counts as masked out (the masks are
/// exact 0 and 1; the midpoint keeps the test exact).
pub const MASKED_BELOW: f32 = 0.5;

/// Pixels of one class and how many of them a mask hits.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    /// Pixels counted.
    pub pixels: u64,
    /// Of them, those the mask hits.
    pub hits: u64,
}

impl Tally {
    /// Counts one pixel.
    pub fn add(&mut self, hit: bool) {
        self.pixels += 1;
        self.hits += u64::from(hit);
    }

    /// The counts of two images (or classes) together.
    pub fn combine(self, other: Tally) -> Tally {
        Tally { pixels: self.pixels + other.pixels, hits: self.hits + other.hits }
    }

    /// `hits / pixels`; `None` when no pixel was counted.
    pub fn share(&self) -> Option<f64> {
        (self.pixels > 0).then(|| self.hits as f64 / self.pixels as f64)
    }
}

/// What auto-masking removes, per truth class, summed over images.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AutoMaskTally {
    /// Moving-object pixels (the objects that may move with the camera).
    pub moving: Tally,
    /// Static pixels of frames where the camera stands still.
    pub still_frame: Tally,
    /// The static scene seen from a moving camera, which auto-masking should keep.
    pub other: Tally,
}

impl AutoMaskTally {
    /// Adds one target image: its auto-mask `kept` (1 kept, 0 removed), its true moving
    /// mask, and whether its camera stands still.
    ///
    /// # Formula
    /// ```text
    /// removed(p) = kept(p) < 0.5
    /// class(p)   = moving       if moving(p)
    ///              still frame  if not moving(p) and camera_still
    ///              other        otherwise
    /// ```
    ///
    /// # Shapes
    /// `kept` and `moving`: one image, `H * W` row-major.
    ///
    /// # Panics
    /// If `kept` and `moving` differ in length.
    ///
    /// # Reference
    /// None: a diagnostic of the harness (monodepth2's auto-mask is meant for objects that
    /// move with the camera and a static camera; the paper does not measure what it removes).
    ///
    /// # Difference
    /// None.
    pub fn add_image(&mut self, kept: &[f32], moving: &[bool], camera_still: bool) {
        assert_eq!(
            kept.len(),
            moving.len(),
            "auto-mask tally: the mask has {} pixels, the moving mask {}",
            kept.len(),
            moving.len()
        );
        for (&k, &m) in kept.iter().zip(moving) {
            let removed = k < MASKED_BELOW;
            match (m, camera_still) {
                (true, _) => self.moving.add(removed),
                (false, true) => self.still_frame.add(removed),
                (false, false) => self.other.add(removed),
            }
        }
    }
}

/// Where exactly one of the two sources sees a target pixel's point, whether the per-pixel
/// minimum picks that source.
///
/// # Formula
/// ```text
/// counted(p) = exactly one of visibility[0](p), visibility[1](p) is Visible and the other
///              is hidden (Occluded or OutOfView); Unknown pixels are never counted
/// hit(p)     = picked(p) == the index of the source that sees the point
/// ```
///
/// # Shapes
/// `picked` (the minimum's source index, 0.0 or 1.0) and both visibilities: one image,
/// `H * W` row-major.
///
/// # Panics
/// If the three differ in length.
///
/// # Reference
/// None: a diagnostic of the harness (min reprojection is meant to pick the source that
/// sees the point; the paper does not measure how often it does).
///
/// # Difference
/// None.
pub fn source_choice(picked: &[f32], visibility: [&[Visibility]; 2]) -> Tally {
    assert!(
        visibility.iter().all(|v| v.len() == picked.len()),
        "source choice: the minimum's map has {} pixels, the visibilities {} and {}",
        picked.len(),
        visibility[0].len(),
        visibility[1].len()
    );
    let mut tally = Tally::default();
    for (p, &pick) in picked.iter().enumerate() {
        let seen = match (visibility[0][p], visibility[1][p]) {
            (Visibility::Visible, other) if other.hidden() => 0.0,
            (other, Visibility::Visible) if other.hidden() => 1.0,
            _ => continue,
        };
        tally.add(pick == seen);
    }
    tally
}

/// Depth consistency's rejections of one source against the truth of what that source
/// sees: predicted = rejected, true = hidden, over the pixels with truth.
///
/// # Formula
/// ```text
/// over p with visibility(p) != Unknown:
///   predicted(p) = kept(p) < 0.5      truth(p) = visibility(p) is Occluded or OutOfView
/// ```
///
/// # Shapes
/// `kept` (the source's consistency mask, 1 kept) and `visibility`: one image, `H * W`.
///
/// # Panics
/// If the two differ in length.
///
/// # Reference
/// None: a diagnostic of the harness (the depth-consistency test stands for occlusion; the
/// paper does not measure its agreement with it).
///
/// # Difference
/// None.
pub fn rejection_agreement(kept: &[f32], visibility: &[Visibility]) -> MaskAgreement {
    assert_eq!(
        kept.len(),
        visibility.len(),
        "rejection agreement: the mask has {} pixels, the visibility {}",
        kept.len(),
        visibility.len()
    );
    let (predicted, hidden): (Vec<bool>, Vec<bool>) = kept
        .iter()
        .zip(visibility)
        .filter(|(_, v)| **v != Visibility::Unknown)
        .map(|(&k, v)| (k < MASKED_BELOW, v.hidden()))
        .unzip();
    mask_agreement(&predicted, &hidden)
}

/// The motion map thresholded into a mask against the moving mask: a pixel is predicted
/// moving when its residual translation's length exceeds `threshold`.
///
/// # Formula
/// ```text
/// TP = #(moving > threshold)   FN = #moving - TP
/// FP = #(still > threshold)    TN = #still - FP
/// ```
///
/// # Shapes
/// `moving`, `still`: the lengths at the true moving pixels and at the static ones, any
/// number of each.
///
/// # Panics
/// Never.
///
/// # Reference
/// None: a diagnostic of the harness (the motion map stands for the objects' own motion; the
/// paper does not measure its agreement with it).
///
/// # Difference
/// None.
pub fn motion_agreement(moving: &[f64], still: &[f64], threshold: f64) -> MaskAgreement {
    let above = |values: &[f64]| values.iter().filter(|&&v| v > threshold).count() as u64;
    let (tp, fp) = (above(moving), above(still));
    MaskAgreement {
        true_positive: tp,
        false_negative: moving.len() as u64 - tp,
        false_positive: fp,
        true_negative: still.len() as u64 - fp,
    }
}

/// The masks of a row against the truth (absent: the row has no such mask).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaskTruth {
    /// What auto-masking removes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub auto_mask: Option<AutoMaskRemoval>,
    /// Which source the minimum picks where only one sees the point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_reprojection: Option<SourceChoice>,
    /// The rejected sources against the hidden ones (predicted: rejected; true: hidden).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_consistency: Option<MaskAgreement>,
}

/// Share of target pixels auto-masking removes, per truth class (`None`: no such pixel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutoMaskRemoval {
    /// Moving-object pixels measured.
    pub moving_pixels: u64,
    /// The share of them removed.
    pub moving_removed: Option<f64>,
    /// Pixels (not moving) of frames where the camera stands still.
    pub still_frame_pixels: u64,
    /// The share of them removed.
    pub still_frame_removed: Option<f64>,
    /// The other pixels: the static scene from a moving camera.
    pub other_pixels: u64,
    /// The share of them removed.
    pub other_removed: Option<f64>,
}

/// The minimum's choice where exactly one source sees the point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceChoice {
    /// Pixels that one source sees and the other has occluded or out of view.
    pub pixels: u64,
    /// The share of them where the minimum picks the source that sees the point.
    pub picks_visible: Option<f64>,
}
