//! Truth diagnostics on hand-made cases whose answers are counted by hand.

use monodepth_repro::diagnostics::{depth_edges, mask_agreement, region_errors};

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
