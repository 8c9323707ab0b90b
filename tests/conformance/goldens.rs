//! Every committed golden passes on every active backend, and writing is reproducible.

use monodepth_repro::backend;
use monodepth_repro::conformance::format::GoldenFile;
use monodepth_repro::conformance::registry::{FAMILIES, all_functions};
use monodepth_repro::conformance::{check, table, write};

use crate::common::goldens_dir;

#[test]
fn every_golden_case_passes_on_every_backend() {
    for (name, device) in backend::golden_backends() {
        // A GPU backend compiled in without a device here fails: its goldens did not run.
        let device = device.unwrap_or_else(|why| panic!("backend {name}: not run: {why}"));
        let reports =
            check::check_dir(&goldens_dir(), &FAMILIES, &device).expect("goldens read and run");
        assert!(!reports.is_empty());
        let failed: Vec<_> = reports.iter().filter(|r| !r.passed()).collect();
        assert!(failed.is_empty(), "backend {name}:\n{}", table::render(&reports, &[], &[], 50));
    }
}

#[test]
fn every_registered_function_has_a_golden_file_entry() {
    let device = backend::default_device();
    for family in FAMILIES {
        let Some(generated) = write::generate_family(family, &device).unwrap() else { continue };
        let committed = GoldenFile::read(&goldens_dir().join(format!("{family}.json")))
            .unwrap_or_else(|e| {
                panic!("{family} has functions but its golden file does not read: {e}")
            });
        let ids = |file: &GoldenFile| file.cases.iter().map(|c| c.id.clone()).collect::<Vec<_>>();
        assert_eq!(
            ids(&committed),
            ids(&generated),
            "{family}: the committed cases differ from the registry's; run `goldens write`"
        );
        // Inputs are drawn on the host from ChaCha8 and must match to the bit.
        for (a, b) in committed.cases.iter().zip(&generated.cases) {
            assert_eq!(a.inputs, b.inputs, "{}: inputs differ", a.id);
            assert_eq!(a.params, b.params, "{}: params differ", a.id);
        }
    }
    for spec in all_functions() {
        assert!(FAMILIES.contains(&spec.family), "{} has unknown family {}", spec.id, spec.family);
    }
}

#[test]
fn writing_twice_gives_identical_bytes_that_read_back_to_the_same_file() {
    let device = backend::default_device();
    let dir = tempfile::tempdir().unwrap();
    for family in FAMILIES {
        let Some(first) = write::generate_family(family, &device).unwrap() else { continue };
        let second = write::generate_family(family, &device).unwrap().unwrap();
        assert_eq!(first.to_json(), second.to_json(), "{family}");
        let path = write::write_file(&first, dir.path()).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes, first.to_json().into_bytes());
        assert_eq!(
            GoldenFile::read(&path).unwrap(),
            first,
            "{family}: written file reads back differently"
        );
    }
}

#[test]
fn number_formatting_reads_back_exactly() {
    use monodepth_repro::conformance::json_text::number_f32;
    let samples =
        [0.1f32, 1.0 / 3.0, 1e-10, 3.4e38, f32::MIN_POSITIVE, 1.4e-45, -0.0, 123456.79, 0.01];
    for v in samples {
        let text = number_f32(v);
        assert_eq!((text.parse::<f64>().unwrap() as f32).to_bits(), v.to_bits(), "{v} -> {text}");
    }
    let mut rng = monodepth_repro::determinism::rng(0, "number-format", 0);
    for _ in 0..20_000 {
        let v = f32::from_bits(rand_bits(&mut rng));
        if v.is_finite() {
            let text = number_f32(v);
            assert_eq!(
                (text.parse::<f64>().unwrap() as f32).to_bits(),
                v.to_bits(),
                "{v:e} -> {text}"
            );
        }
    }
}

fn rand_bits(rng: &mut monodepth_repro::determinism::SeedRng) -> u32 {
    (monodepth_repro::determinism::uniform_f64(rng) * u32::MAX as f64) as u32
}

/// The function ids of the five families v1 started with, in file order, written by hand:
/// additions to v1 (such as family `loss`) must leave them as they are.
const V1_FUNCTION_IDS: [(&str, &[&str]); 5] = [
    (
        "depth_repr",
        &[
            "scaled_disparity_to_depth",
            "disparity_to_depth",
            "softplus_depth",
            "depth_variance_loss",
        ],
    ),
    (
        "photometric",
        &[
            "ssim_loss",
            "photometric_error",
            "brightness_affine",
            "weighted_ssim",
            "depth_error_weight",
            "mean_normalize",
            "edge_aware_smoothness",
        ],
    ),
    (
        "geometry",
        &[
            "rot_from_axisangle",
            "transformation_from_parameters",
            "backproject_depth",
            "transform_points",
            "project_3d",
            "bilinear_sample",
            "inverse_warp",
        ],
    ),
    (
        "masks",
        &[
            "min_reprojection",
            "auto_mask",
            "depth_consistency_mask",
            "uncertainty_loss",
            "sqrt_sparsity",
            "motion_smoothness",
        ],
    ),
    ("metrics", &["eval_mask", "median_scaling", "depth_errors"]),
];

/// The function ids of family `loss`, the addition to v1, written by hand.
const LOSS_FUNCTION_IDS: [&str; 8] = [
    "invert_brightness",
    "brightness_regularizer",
    "dw_photometric_error",
    "consistency_masked_mean",
    "penalized_min_reprojection",
    "normalize_motion_field",
    "projection_validity",
    "row_loss",
];

/// The distinct function ids of a golden file, in order of first appearance.
fn file_function_ids(family: &str) -> Vec<String> {
    let file = GoldenFile::read(&goldens_dir().join(format!("{family}.json"))).unwrap();
    let mut ids: Vec<String> = Vec::new();
    for case in &file.cases {
        if !ids.contains(&case.function) {
            ids.push(case.function.clone());
        }
    }
    ids
}

#[test]
fn additions_to_v1_leave_the_original_function_ids_unchanged() {
    let original: Vec<&str> = V1_FUNCTION_IDS.iter().map(|(family, _)| *family).collect();
    assert_eq!(FAMILIES[..5], original[..], "the first five families, in file order");
    assert_eq!(FAMILIES[5..], ["loss"], "families added to v1 come after the original five");
    for (family, ids) in V1_FUNCTION_IDS {
        assert_eq!(file_function_ids(family), ids, "{family}.json: the function ids of v1 changed");
        let registered: Vec<&str> =
            all_functions().iter().filter(|f| f.family == family).map(|f| f.id).collect();
        assert_eq!(registered, ids, "{family}: the registry's ids of v1 changed");
    }
    assert_eq!(file_function_ids("loss"), LOSS_FUNCTION_IDS, "loss.json");
    // No id is registered twice (an addition may not reuse an id of v1).
    let mut every: Vec<&str> = all_functions().iter().map(|f| f.id).collect();
    let total = every.len();
    every.sort_unstable();
    every.dedup();
    assert_eq!(every.len(), total, "a function id is registered twice");
    assert_eq!(total, 27 + LOSS_FUNCTION_IDS.len());
}
