//! The determinism primitives.

use monodepth_repro::determinism::{self, ChecksumManifest};

#[test]
fn a_stream_is_a_pure_function_of_seed_name_and_index() {
    let draw = |seed, stream: &str, index| {
        let mut rng = determinism::rng(seed, stream, index);
        determinism::uniform_vec(&mut rng, 4, 0.0, 1.0)
    };
    assert_eq!(draw(7, "augment", 3), draw(7, "augment", 3));
    assert_ne!(draw(7, "augment", 3), draw(8, "augment", 3));
    assert_ne!(draw(7, "augment", 3), draw(7, "augment", 4));
    assert_ne!(draw(7, "augment", 3), draw(7, "tie-noise", 3));
}

#[test]
fn the_length_prefix_separates_stream_names_from_indices() {
    assert_ne!(determinism::derive_seed(1, "ab", 0), determinism::derive_seed(1, "a", 0));
}

#[test]
fn the_first_draws_of_a_stream_are_pinned() {
    // Pins the seed derivation and the float conversion: if either changes, every dataset,
    // golden input and training run changes with it.
    let mut rng = determinism::rng(2021, "goldens/example", 0);
    let drawn: Vec<String> =
        determinism::uniform_vec(&mut rng, 3, 0.0, 1.0).iter().map(|v| v.to_string()).collect();
    crate::snapshot!("determinism_first_draws", drawn.join(" "));
}

#[test]
fn uniform_draws_stay_in_range_and_normals_are_standard() {
    let mut rng = determinism::rng(0, "test", 0);
    let n = 20_000;
    let uniforms: Vec<f32> = (0..n).map(|_| determinism::uniform_f32(&mut rng)).collect();
    assert!(uniforms.iter().all(|u| (0.0..1.0).contains(u)));
    let normals: Vec<f64> = (0..n).map(|_| determinism::standard_normal(&mut rng)).collect();
    let mean = normals.iter().sum::<f64>() / n as f64;
    let var = normals.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
    // 5 standard errors: a wrong transform (e.g. a missing sqrt) is far outside.
    assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
    assert!((var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(), "variance {var}");
}

#[test]
fn checksums_see_shape_values_and_the_sign_of_zero() {
    let base = determinism::checksum_f32(&[2, 2], &[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(base, determinism::checksum_f32(&[2, 2], &[1.0, 2.0, 3.0, 4.0]));
    assert_ne!(base, determinism::checksum_f32(&[4], &[1.0, 2.0, 3.0, 4.0]));
    assert_ne!(base, determinism::checksum_f32(&[2, 2], &[1.0, 2.0, 3.0, 4.000001]));
    assert_ne!(determinism::checksum_f32(&[1], &[0.0]), determinism::checksum_f32(&[1], &[-0.0]));
}

#[test]
fn a_tensor_checksum_equals_the_checksum_of_its_values() {
    let device = monodepth_repro::backend::default_device();
    let tensor = crate::common::tensor4([1, 1, 2, 2], vec![1.0, 2.0, 3.0, 4.0], &device);
    assert_eq!(
        determinism::tensor_checksum(&tensor),
        determinism::checksum_f32(&[1, 1, 2, 2], &[1.0, 2.0, 3.0, 4.0])
    );
}

#[test]
fn manifests_serialise_in_name_order_and_report_differences() {
    let mut a = ChecksumManifest::default();
    a.insert("weights", "aa");
    a.insert("metrics", "bb");
    assert_eq!(serde_json::to_string(&a).unwrap(), r#"{"metrics":"bb","weights":"aa"}"#);
    let mut b = a.clone();
    b.insert("weights", "cc");
    b.insert("predictions", "dd");
    assert_eq!(a.differences(&b), vec!["predictions".to_string(), "weights".to_string()]);
    assert!(a.differences(&a).is_empty());
}
