//! Bad golden input for this family becomes the crate error, naming case and field.

use std::collections::BTreeMap;

use monodepth_repro::backend::default_device;
use monodepth_repro::conformance::format::ParamValue;
use monodepth_repro::conformance::registry::lookup;
use monodepth_repro::host::HostTensor;

fn error(id: &str, inputs: &[(&str, Vec<usize>)], params: &[(&str, ParamValue)]) -> String {
    let spec = lookup(id, "test").unwrap();
    let inputs: BTreeMap<String, HostTensor> = inputs
        .iter()
        .map(|(name, shape)| {
            let n = shape.iter().product();
            (name.to_string(), HostTensor::new(shape.clone(), vec![0.5; n]))
        })
        .collect();
    let params: BTreeMap<String, ParamValue> =
        params.iter().map(|(k, v)| (k.to_string(), v.clone())).collect();
    match spec.evaluate("case-1", &params, &inputs, &default_device()) {
        Ok(_) => panic!("{id}: bad input was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn mismatched_shapes_name_both() {
    let e = error("ssim_loss", &[("x", vec![1, 3, 4, 4]), ("y", vec![1, 3, 4, 5])], &[]);
    assert!(
        e.contains("case-1") && e.contains("[1, 3, 4, 4]") && e.contains("[1, 3, 4, 5]"),
        "{e}"
    );
}

#[test]
fn a_wrong_channel_count_is_reported() {
    let e = error(
        "photometric_error",
        &[("pred", vec![1, 1, 4, 4]), ("target", vec![1, 1, 4, 4])],
        &[],
    );
    assert!(e.contains("inputs.pred.shape") && e.contains("[_, 3, _, _]"), "{e}");
    let e = error("mean_normalize", &[("disp", vec![1, 2, 4, 4])], &[]);
    assert!(e.contains("inputs.disp.shape"), "{e}");
}

#[test]
fn images_too_small_for_the_window_are_reported() {
    let e = error("ssim_loss", &[("x", vec![1, 1, 1, 4]), ("y", vec![1, 1, 1, 4])], &[]);
    assert!(e.contains(">= 2"), "{e}");
    let shape = vec![1, 1, 2, 5];
    let e = error(
        "weighted_ssim",
        &[("x", shape.clone()), ("y", shape.clone()), ("weight", shape)],
        &[],
    );
    assert!(e.contains(">= 3"), "{e}");
}

#[test]
fn parameters_out_of_range_are_reported() {
    let shape = vec![1, 3, 3, 3];
    let e = error(
        "photometric_error",
        &[("pred", shape.clone()), ("target", shape)],
        &[("alpha", ParamValue::Number(1.5))],
    );
    assert!(e.contains("params.alpha") && e.contains("1.5"), "{e}");
    let s = vec![1, 1, 3, 3];
    let e = error(
        "weighted_ssim",
        &[("x", s.clone()), ("y", s.clone()), ("weight", s)],
        &[("c2", ParamValue::Number(0.0))],
    );
    assert!(e.contains("c2 > 0"), "{e}");
}

#[test]
fn a_mask_that_is_not_zero_or_one_is_reported() {
    let s = vec![1, 1, 2, 2];
    let e = error(
        "depth_error_weight",
        &[("warped_depth", s.clone()), ("sampled_depth", s.clone()), ("valid", s)],
        &[],
    );
    assert!(e.contains("inputs.valid.data[0]") && e.contains("0.5"), "{e}");
}

#[test]
fn a_gain_of_the_wrong_shape_is_reported() {
    let e = error(
        "brightness_affine",
        &[("image", vec![2, 3, 2, 2]), ("a", vec![1, 1, 1, 1]), ("b", vec![2, 1, 1, 1])],
        &[],
    );
    assert!(e.contains("inputs.a.shape") && e.contains("[2, 1, 1, 1]"), "{e}");
}
