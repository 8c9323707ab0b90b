//! The paper's ablations: each pair changes what it names, and the verdict reads the signs.

use std::collections::BTreeSet;

use monodepth_repro::train::comparisons::{COMPARISONS, Verdict};

/// The settings (field names of the row files) that `change` switches.
fn switched(change: &str) -> &'static [&'static str] {
    match change {
        "min reprojection"
        | "depth consistency for min reprojection"
        | "both for min reprojection" => &["occlusion"],
        "auto-mask" => &["auto_mask"],
        "brightness transform" => &["brightness_transform"],
        "DW-SSIM" => &["dw_ssim"],
        "brightness transform + DW-SSIM" => &["brightness_transform", "dw_ssim"],
        "scaled disparity for disparity" | "softplus for scaled disparity" => &["representation"],
        "uncertainty" => &["uncertainty"],
        "motion map" => &["motion_map"],
        _ => &["depth_encoder"],
    }
}

#[test]
fn each_ablation_changes_exactly_what_it_names() {
    for c in COMPARISONS {
        let settings = |id: &str| serde_json::to_value(super::row(id).settings).unwrap();
        let (base, with) = (settings(c.base), settings(c.with));
        let differing: BTreeSet<&str> = base
            .as_object()
            .unwrap()
            .iter()
            .filter(|(key, value)| with.get(key.as_str()) != Some(value))
            .map(|(key, _)| key.as_str())
            .collect();
        let expected: BTreeSet<&str> = switched(c.change).iter().copied().collect();
        assert_eq!(differing, expected, "{} -> {} ({})", c.base, c.with, c.change);
    }
}

#[test]
fn the_verdict_compares_signs() {
    assert_eq!(Verdict::of(-0.002, Some(-0.05)), Verdict::Agrees);
    assert_eq!(Verdict::of(0.004, Some(0.01)), Verdict::Agrees);
    assert_eq!(Verdict::of(-0.002, Some(0.001)), Verdict::Disagrees);
    assert_eq!(Verdict::of(0.004, Some(-0.01)), Verdict::Disagrees);
    assert_eq!(Verdict::of(0.0, Some(-0.01)), Verdict::PaperUnchanged);
    assert_eq!(Verdict::of(-0.01, Some(0.0)), Verdict::OursUnchanged);
    assert_eq!(Verdict::of(-0.01, None), Verdict::NotRun);
}
