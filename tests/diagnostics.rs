//! Truth diagnostics on hand-made cases whose answers are counted by hand.

use monodepth_repro::data::drive_files::{read_camera_positions, read_exposure, read_poses};
use monodepth_repro::diagnostics::occlusion::{
    FrameDepth, Visibility, target_to_source, true_visibility,
};
use monodepth_repro::diagnostics::{
    DepthBounds, FrameClass, depth_edges, frame_class, mask_agreement, region_errors, saturation,
};

#[test]
fn frame_classes_follow_the_exposures_of_the_triplet_and_the_cameras_motion() {
    // Five frames: the camera stands still over frames 1-3, then moves 1 m per frame; only
    // frame 4 has another exposure.
    let positions =
        [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0005], [0.0, 0.0, 1.0]];
    let exposures = [(1.0, 0.0), (1.0, 0.0), (1.0, 0.0), (1.0, 0.0), (1.1, -0.02)];
    let class = |f| frame_class(&positions, &exposures, f);
    assert_eq!(class(1), Some(FrameClass { exposure_change: false, camera_still: true }));
    // 0.5 mm from frame 1 to 3: still; frame 4 is frame 3's neighbour.
    assert_eq!(class(2), Some(FrameClass { exposure_change: false, camera_still: true }));
    assert_eq!(class(3), Some(FrameClass { exposure_change: true, camera_still: false }));
    assert_eq!(class(0), None, "no frame before");
    assert_eq!(class(4), None, "no frame after");
    assert_eq!(frame_class(&positions, &exposures[..3], 2), None, "exposures too short");
}

#[test]
fn the_drive_files_read_back_and_a_damaged_line_names_the_file_and_the_line() {
    let root = tempfile::tempdir().unwrap();
    let folder = "2030_01_01/2030_01_01_drive_0001_sync";
    let dir = root.path().join(folder);
    std::fs::create_dir_all(&dir).unwrap();
    assert_eq!(read_camera_positions(root.path(), folder).unwrap(), None, "real KITTI: absent");
    assert_eq!(read_exposure(root.path(), folder).unwrap(), None);
    std::fs::write(dir.join("poses_02.txt"), "1 0 0 0.5 0 1 0 -1 0 0 1 2\n").unwrap();
    std::fs::write(dir.join("exposure_02.txt"), "1 0\n1.25 -0.05\n").unwrap();
    assert_eq!(read_camera_positions(root.path(), folder).unwrap(), Some(vec![[0.5, -1.0, 2.0]]));
    let pose = [[1.0, 0.0, 0.0, 0.5], [0.0, 1.0, 0.0, -1.0], [0.0, 0.0, 1.0, 2.0]];
    assert_eq!(read_poses(root.path(), folder).unwrap(), Some(vec![pose]), "row-major rows");
    assert_eq!(read_exposure(root.path(), folder).unwrap(), Some(vec![(1.0, 0.0), (1.25, -0.05)]));
    std::fs::write(dir.join("poses_02.txt"), "1 0 0 0.5 0 1 0 -1 0 0 1 2\n1 0 0 x\n").unwrap();
    let e = read_camera_positions(root.path(), folder).unwrap_err().to_string();
    assert!(e.contains("poses_02.txt") && e.contains("line 2") && e.contains("12 numbers"), "{e}");
    std::fs::write(dir.join("exposure_02.txt"), "0 0.1\n").unwrap();
    let e = read_exposure(root.path(), folder).unwrap_err().to_string();
    assert!(e.contains("exposure_02.txt") && e.contains("gain > 0"), "{e}");
}

#[test]
fn mask_agreement_counts_the_four_cases_and_scores_them() {
    let predicted = [true, true, false, false, true];
    let truth = [true, false, true, false, true];
    let a = mask_agreement(&predicted, &truth);
    assert_eq!(
        (a.true_positive, a.false_positive, a.false_negative, a.true_negative),
        (2, 1, 1, 1)
    );
    assert_eq!(a.precision(), Some(2.0 / 3.0));
    assert_eq!(a.recall(), Some(2.0 / 3.0));
    assert_eq!(a.iou(), Some(0.5));
    // Nothing predicted: precision undefined, recall 0; nothing true either: IoU undefined.
    let none = mask_agreement(&[false, false], &[true, false]);
    assert_eq!((none.precision(), none.recall(), none.iou()), (None, Some(0.0), Some(0.0)));
    let empty = mask_agreement(&[false], &[false]);
    assert_eq!((empty.precision(), empty.recall(), empty.iou()), (None, None, None));
    let both = a.combine(none);
    assert_eq!((both.true_positive, both.false_negative, both.true_negative), (2, 2, 2));
}

#[test]
fn region_errors_split_the_valid_pixels() {
    let gt = [1.0, 2.0, 4.0, 8.0, 3.0];
    let pred = [1.0, 2.0, 2.0, 8.0, 30.0];
    let valid = [true, true, true, true, false];
    let region = [false, false, true, false, true];
    let r = region_errors(&gt, &pred, &valid, &region);
    assert_eq!((r.inside_pixels, r.outside_pixels), (1, 3), "the invalid pixel counts nowhere");
    let inside = r.inside.unwrap();
    // One pixel, depth 4 predicted as 2: |4 - 2| / 4, ratio 2 is above 1.25^3 = 1.95.
    assert_eq!((inside.abs_rel, inside.a1, inside.a3), (0.5, 0.0, 0.0));
    let outside = r.outside.unwrap();
    assert_eq!((outside.abs_rel, outside.rmse, outside.a1), (0.0, 0.0, 1.0));
    let nothing = region_errors(&gt, &pred, &valid, &[false, false, false, false, true]);
    assert!(nothing.inside.is_none() && nothing.inside_pixels == 0);
}

#[test]
fn depth_edges_mark_both_sides_of_a_discontinuity() {
    // 2 x 4: a step from 1 to 5 between columns 1 and 2, a 5% change between 2 and 3, and a
    // pixel without depth (0) in the corner.
    let depth = [1.0, 1.0, 5.0, 5.25, 1.0, 1.0, 5.0, 0.0];
    let edges = depth_edges(&depth, 2, 4, 1.1);
    assert_eq!(edges, vec![false, true, true, false, false, true, true, false]);
    // A lower threshold also marks the 5% step.
    assert!(depth_edges(&depth, 2, 4, 1.04)[3]);
}

#[test]
fn saturation_counts_the_pixels_within_the_tolerance_of_either_bound() {
    let bounds = DepthBounds { floor: Some(0.1), ceiling: Some(100.0) };
    // 0.1 and 0.104 lie within 5% of the floor (<= 0.105), 0.106 does not; 96 lies within
    // 5% of the ceiling (>= 95.24), 95 does not.
    let depth = [0.1, 0.104, 0.106, 1.0, 95.0, 96.0];
    let s = saturation(&depth, bounds, 0.05);
    assert_eq!(s.pixels, 6);
    assert_eq!(s.bound_share, 3.0 / 6.0);
    // The lower median of six sorted values is the third: 0.106.
    assert_eq!(s.median_depth, 0.106);
    assert_eq!(s.median_over_floor, Some(0.106 / 0.1));
    // Plain disparity has only a floor: 96 is no longer at a bound.
    let floor_only = saturation(&depth, DepthBounds { floor: Some(0.1), ceiling: None }, 0.05);
    assert_eq!(floor_only.bound_share, 2.0 / 6.0);
    // Unbounded softplus: nothing saturates, and there is no floor to compare the median with.
    let free = saturation(&depth, DepthBounds { floor: None, ceiling: None }, 0.05);
    assert_eq!((free.bound_share, free.median_over_floor), (0.0, None));
}

#[test]
#[should_panic(expected = "finite positive depths")]
fn saturation_refuses_a_depth_that_is_not_positive() {
    saturation(&[1.0, 0.0], DepthBounds { floor: Some(1.0), ceiling: None }, 0.05);
}

#[test]
fn the_layout_prior_averages_each_pixel_over_the_maps_that_have_it() {
    use monodepth_repro::train::reference::PixelMean;
    let mut mean = PixelMean::default();
    assert_eq!(mean.finish(), None, "no map, no prior");
    mean.add(&[2.0, 0.0, 0.0]);
    mean.add(&[4.0, 6.0, 0.0]);
    // Pixel 0: (2 + 4) / 2; pixel 1: only the second map has it; pixel 2: none has it, so it
    // gets the mean of all valid values, (2 + 4 + 6) / 3.
    assert_eq!(mean.finish(), Some(vec![3.0, 6.0, 4.0]));
}

/// A 4x3 image with a pinhole at its centre column, focal length 1 pixel per unit.
const SIZE: (usize, usize) = (4, 3);
const CAMERA: (f64, f64, f64, f64) = (1.0, 1.0, 1.5, 1.0);
const IDENTITY: [[f64; 4]; 3] = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]];

fn visibility(
    target: (&[f32], &[bool]),
    source: (&[f32], &[bool]),
    transform: [[f64; 4]; 3],
) -> Vec<Visibility> {
    true_visibility(
        FrameDepth { depth: target.0, moving: target.1 },
        FrameDepth { depth: source.0, moving: source.1 },
        SIZE,
        CAMERA,
        transform,
    )
}

#[test]
fn true_visibility_finds_the_occluded_the_out_of_view_and_the_unknown_pixels() {
    use Visibility::*;
    let still = [false; 12];
    let wall = [10.0f32; 12];
    // The same camera: every pixel is seen where it is.
    assert_eq!(visibility((&wall, &still), (&wall, &still), IDENTITY), vec![Visible; 12]);
    // A nearer surface in the source at pixels 5 and 6 (4.0, and 9.6 within the 5% margin).
    let mut covered = wall;
    covered[5] = 4.0;
    covered[6] = 9.6;
    let seen = visibility((&wall, &still), (&covered, &still), IDENTITY);
    assert_eq!(seen[5], Occluded);
    assert_eq!(seen[6], Visible, "4% nearer is the same surface");
    assert_eq!(seen.iter().filter(|v| **v == Occluded).count(), 1);
    // The source camera 10 units to the right (x + 10 in its coordinates is x here): the
    // wall at depth 10 shifts by one pixel to the left, so column 0 leaves the view.
    let mut right = IDENTITY;
    right[0][3] = -10.0;
    let seen = visibility((&wall, &still), (&wall, &still), right);
    for (p, v) in seen.iter().enumerate() {
        assert_eq!(*v, if p % 4 == 0 { OutOfView } else { Visible }, "pixel {p}");
    }
    // A source 20 units ahead: the wall is behind its camera.
    let mut ahead = IDENTITY;
    ahead[2][3] = -20.0;
    assert_eq!(visibility((&wall, &still), (&wall, &still), ahead), vec![OutOfView; 12]);
    // No truth: sky in the target (pixel 0), a moving target pixel (1), a moving source pixel
    // (2), sky in the source (3).
    let (mut target, mut moving, mut source, mut source_moving) = (wall, still, wall, still);
    target[0] = 0.0;
    moving[1] = true;
    source_moving[2] = true;
    source[3] = 0.0;
    let seen = visibility((&target, &moving), (&source, &source_moving), IDENTITY);
    assert_eq!(&seen[..5], &[Unknown, Unknown, Unknown, Unknown, Visible]);
    assert!(Occluded.hidden() && OutOfView.hidden() && !Visible.hidden() && !Unknown.hidden());
}

#[test]
fn target_to_source_composes_the_inverse_source_pose_with_the_target_pose() {
    // The target at the origin, the source 1 unit further along z and turned 90 degrees
    // about y (its z axis along the world's x).
    let target = IDENTITY;
    let source = [[0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 1.0]];
    let m = target_to_source(target, source);
    // The world point (0, 0, 5) (the target's camera coordinates): relative to the source,
    // (0, 0, 4) in the world, which is the source's (-4, 0, 0).
    let x = [0.0, 0.0, 5.0];
    let mapped: Vec<f64> =
        m.iter().map(|r| r[0] * x[0] + r[1] * x[1] + r[2] * x[2] + r[3]).collect();
    for (a, e) in mapped.iter().zip([-4.0, 0.0, 0.0]) {
        assert!((a - e).abs() < 1e-12, "{mapped:?}");
    }
    assert_eq!(target_to_source(source, source), IDENTITY, "a frame to itself");
}

#[test]
#[should_panic(expected = "the source has 11 depths")]
fn true_visibility_refuses_frames_of_another_size() {
    let (wall, short) = ([10.0f32; 12], [10.0f32; 11]);
    visibility((&wall, &[false; 12]), (&short, &[false; 11]), IDENTITY);
}

#[test]
fn auto_mask_tally_splits_the_removed_pixels_by_truth_class() {
    use monodepth_repro::diagnostics::masks::{AutoMaskTally, Tally};
    let mut tally = AutoMaskTally::default();
    // A moving camera: two moving pixels (one removed), three static ones (one removed).
    tally.add_image(&[0.0, 1.0, 1.0, 0.0, 1.0], &[true, true, false, false, false], false);
    // A still camera: one moving pixel (removed), two static ones (both removed).
    tally.add_image(&[0.0, 0.0, 0.0], &[true, false, false], true);
    assert_eq!(tally.moving, Tally { pixels: 3, hits: 2 });
    assert_eq!(tally.still_frame, Tally { pixels: 2, hits: 2 });
    assert_eq!(tally.other, Tally { pixels: 3, hits: 1 });
    assert_eq!(tally.moving.share(), Some(2.0 / 3.0));
    assert_eq!(tally.other.share(), Some(1.0 / 3.0));
    assert_eq!(AutoMaskTally::default().still_frame.share(), None, "no pixel: no share");
}

#[test]
fn source_choice_counts_only_the_pixels_exactly_one_source_sees() {
    use Visibility::{Occluded, OutOfView, Unknown, Visible};
    use monodepth_repro::diagnostics::masks::{Tally, source_choice};
    let first = [Visible, Occluded, Visible, Visible, Unknown, OutOfView];
    let second = [Occluded, Visible, Visible, OutOfView, Visible, Occluded];
    // Pixel 0: only source 0 sees it, picked 0 (hit). Pixel 1: only source 1, picked 0
    // (miss). Pixel 2: both see it (not counted). Pixel 3: only source 0, picked 0 (hit).
    // Pixel 4: no truth for source 0 (not counted). Pixel 5: neither sees it (not counted).
    let picked = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0];
    let tally = source_choice(&picked, [&first, &second]);
    assert_eq!(tally, Tally { pixels: 3, hits: 2 });
    let coin = source_choice(&[1.0, 1.0], [&[Visible, Occluded], &[OutOfView, Visible]]);
    assert_eq!(coin.share(), Some(0.5));
    // Two images add up: 3 + 2 pixels, 2 + 1 hits.
    assert_eq!(tally.combine(coin), Tally { pixels: 5, hits: 3 });
}

#[test]
fn rejection_agreement_scores_the_rejected_sources_against_the_hidden_ones() {
    use Visibility::{Occluded, OutOfView, Unknown, Visible};
    use monodepth_repro::diagnostics::masks::rejection_agreement;
    // Rejected (kept 0): an occluded pixel (TP), a visible one (FP), an unknown one (not
    // counted). Kept: an out-of-view pixel (FN), two visible ones (TN).
    let kept = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
    let visibility = [Occluded, Visible, Unknown, OutOfView, Visible, Visible];
    let a = rejection_agreement(&kept, &visibility);
    assert_eq!(
        (a.true_positive, a.false_positive, a.false_negative, a.true_negative),
        (1, 1, 1, 2)
    );
    assert_eq!((a.precision(), a.recall()), (Some(0.5), Some(0.5)));
}

#[test]
fn motion_agreement_thresholds_the_lengths_into_a_mask() {
    use monodepth_repro::diagnostics::masks::motion_agreement;
    // Threshold 0.1: moving 0.3 and 0.2 are found, 0.05 and 0.1 (not above) are missed;
    // of the static pixels 0.5 is a false alarm, the other three are not.
    let a = motion_agreement(&[0.3, 0.05, 0.2, 0.1], &[0.0, 0.5, 0.09, 0.1], 0.1);
    assert_eq!(
        (a.true_positive, a.false_negative, a.false_positive, a.true_negative),
        (2, 2, 1, 3)
    );
    assert_eq!((a.precision(), a.recall(), a.iou()), (Some(2.0 / 3.0), Some(0.5), Some(0.4)));
    // A motion map that does not act finds nothing: recall 0, precision undefined.
    let idle = motion_agreement(&[1e-4, 2e-4], &[1e-4], 0.012);
    assert_eq!((idle.precision(), idle.recall()), (None, Some(0.0)));
}

#[test]
#[should_panic(expected = "the mask has 2 pixels, the moving mask 3")]
fn auto_mask_tally_refuses_masks_of_another_size() {
    monodepth_repro::diagnostics::masks::AutoMaskTally::default().add_image(
        &[1.0, 0.0],
        &[true, false, false],
        false,
    );
}
