//! Function `row_loss`: on the maps of a real training step it gives exactly the training's
//! loss (so the golden cases pin the loss training uses), and it refuses inputs its params
//! do not use or need.

use std::collections::BTreeMap;

use burn::tensor::{Device, Tensor, TensorData};
use monodepth_repro::backend::default_device;
use monodepth_repro::conformance::families::row_loss::{CASE_ROWS, case_of};
use monodepth_repro::conformance::format::ParamValue;
use monodepth_repro::conformance::registry::{self, CaseSpec, Outputs};
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::error::Result;
use monodepth_repro::host::HostTensor;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::loss::{LossInputs, loss};
use monodepth_repro::train::model::Model;
use monodepth_repro::train::rows::find_rows;
use monodepth_repro::train::step::{Oracle, StepFrames, forward};
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn evaluate(case: &CaseSpec) -> Result<Outputs> {
    let spec = registry::lookup("row_loss", "test").unwrap();
    spec.evaluate(&case.name, &case.params, &case.inputs, &default_device())
}

fn frame(index: u64, [b, h, w]: [usize; 3], device: &Device) -> Tensor<4> {
    let mut r = rng(7, "tests/row_loss/frame", index);
    Tensor::from_data(
        TensorData::new(uniform_vec(&mut r, b * 3 * h * w, 0.0, 1.0), [b, 3, h, w]),
        device,
    )
}

#[test]
fn row_loss_on_the_maps_of_a_training_step_is_the_training_loss() {
    let device = default_device();
    for id in ["S2", "R4", "L5", "M2", "M3", "D1", "C4"] {
        let row = find_rows(&[id.to_string()]).unwrap().remove(0);
        let config = TrainConfig::resolve(&row, TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
        let (w, h) = (config.resolution.0 as usize, config.resolution.1 as usize);
        let model = Model::new(&config, &device);
        let color: Vec<Tensor<4>> = (0..3).map(|f| frame(f, [2, h, w], &device)).collect();
        let frames = StepFrames { color: color.clone(), color_aug: color };
        // Past the motion map's ramp: the motion net runs and the sources' depth is predicted.
        let step = 1_000_000;
        let outputs = forward(&model, &config.plan, &frames, step, &Oracle::default()).unwrap();
        let inputs = LossInputs::for_step(&config.plan, &frames, config.seed, step);
        let terms = loss(&config.plan, &outputs, &frames, &inputs, step).unwrap();
        let case = case_of(id, &config.plan, &outputs, &frames, &inputs);
        let found = evaluate(&case).unwrap();
        let mut expected: BTreeMap<String, f32> = terms
            .named()
            .into_iter()
            .map(|(name, value)| (name.to_string(), HostTensor::scalar_from_tensor(value).data[0]))
            .collect();
        expected.insert("total".into(), HostTensor::scalar_from_tensor(terms.total()).data[0]);
        let found: BTreeMap<String, f32> =
            found.into_iter().map(|(name, value)| (name, value.data[0])).collect();
        assert_eq!(found, expected, "row {id}: row_loss against the training's loss");
    }
}

/// The golden case of `row` as the generator builds it.
fn golden(row: &str) -> CaseSpec {
    let spec = registry::lookup("row_loss", "test").unwrap();
    let name = format!("random-seed2021-{row}-b2h16w16");
    (spec.cases)().into_iter().find(|case| case.name == name).unwrap()
}

fn fails(case: &CaseSpec, needles: &[&str]) {
    let error = evaluate(case).expect_err("bad input must be rejected").to_string();
    for needle in needles {
        assert!(error.contains(needle), "`{needle}` not in: {error}");
    }
}

#[test]
fn the_cases_cover_the_rows_the_issue_names() {
    assert_eq!(CASE_ROWS, ["S0", "S1", "S2", "R4", "L5", "M2", "M3", "D1", "C4"]);
    for row in CASE_ROWS {
        evaluate(&golden(row)).unwrap();
    }
}

#[test]
fn an_input_the_switches_need_or_do_not_use_is_an_error() {
    let mut m3 = golden("M3");
    m3.inputs.remove("motion");
    fails(&m3, &["missing field `inputs.motion`", "motion"]);

    let mut s2 = golden("S2");
    let sigma = golden("M2").inputs["sigma"].clone();
    s2.inputs.insert("sigma".into(), sigma);
    fails(&s2, &["unexpected field `inputs.sigma`", "uncertainty is off"]);

    let mut s2 = golden("S2");
    s2.inputs.remove("tie_noise");
    fails(&s2, &["missing field `inputs.tie_noise`", "auto_mask"]);

    // Depth consistency needs the sources' depth; a motion map only allows it.
    let mut r4 = golden("R4");
    r4.inputs.remove("source_depth");
    fails(&r4, &["missing field `inputs.source_depth`"]);
    let mut m3 = golden("M3");
    m3.inputs.remove("source_depth");
    evaluate(&m3).unwrap();
}

#[test]
fn bad_maps_and_params_are_errors_not_panics() {
    let mut case = golden("S2");
    case.inputs.get_mut("k").unwrap().data[1] = 0.5;
    fails(&case, &["field `inputs.k`", "pinhole"]);

    let mut case = golden("S2");
    case.inputs.get_mut("depth").unwrap().data[3] = 0.0;
    fails(&case, &["inputs.depth.data[3]", "depth > 0"]);

    let mut case = golden("S2");
    case.inputs.remove("disparity_3");
    fails(&case, &["missing field `inputs.disparity_3`"]);

    let mut case = golden("S2");
    case.params.insert("occlusion".into(), ParamValue::Str("median".into()));
    fails(&case, &["params.occlusion", "median"]);

    let mut case = golden("S2");
    let transform = case.inputs["transform"].clone();
    case.inputs.insert(
        "transform".into(),
        HostTensor::new(vec![1, 2, 4, 4], transform.data[..32].to_vec()),
    );
    fails(&case, &["inputs.transform.shape"]);
}

#[test]
fn the_cases_pin_how_the_tie_noise_is_added() {
    let case = golden("S2");
    let loss = |case: &CaseSpec| evaluate(case).unwrap()["photometric"].data[0];
    let given = loss(&case);
    let mut zeroed = case.clone();
    zeroed.inputs.get_mut("tie_noise").unwrap().data.iter_mut().for_each(|v| *v = 0.0);
    let mut swapped = case.clone();
    // [S, B, 2, H, W]: exchange the two sources' noise.
    let noise = swapped.inputs.get_mut("tie_noise").unwrap();
    let plane = noise.shape[3] * noise.shape[4];
    for pair in noise.data.chunks_mut(2 * plane) {
        let (first, second) = pair.split_at_mut(plane);
        first.swap_with_slice(second);
    }
    // The case's relative tolerance (1e-4) must see each change.
    for (what, other) in [("zeroed", loss(&zeroed)), ("swapped", loss(&swapped))] {
        assert!((given - other).abs() > 1e-3 * given, "{what}: {other} against {given}");
    }
}
