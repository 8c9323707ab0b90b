//! The loss's axes on hand-made predictions: each occlusion handling, the heads a plan
//! needs, and the CSV header from the same struct as the values.

use burn::tensor::{Device, Tensor, TensorData};
use monodepth_repro::backend::default_device;
use monodepth_repro::determinism::{rng, uniform_vec};
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::loss::{LossInputs, LossTerms, loss};
use monodepth_repro::train::plan::{
    AutoMasking, BrightnessTerm, LossPlan, MotionTerm, OcclusionHandling, PhotometricTerm,
    UncertaintyTerm,
};
use monodepth_repro::train::rows::all_rows;
use monodepth_repro::train::step::{ScaleOutputs, SourceOutputs, StepFrames, StepOutputs};
use monodepth_repro::train::{TrainConfig, TrainProfile};

const H: usize = 8;
const W: usize = 16;

fn image(index: u64, device: &Device) -> Tensor<4> {
    let values = uniform_vec(&mut rng(3, "test/loss_axes", index), 3 * H * W, 0.0, 1.0);
    Tensor::from_data(TensorData::new(values, [1, 3, H, W]), device)
}

fn constant(value: f32, device: &Device) -> Tensor<4> {
    Tensor::<4>::ones([1, 1, H, W], device).mul_scalar(value)
}

/// S0's plan (scaled disparity, SSIM + L1, nothing else) at one scale, with `occlusion`.
fn plan(occlusion: OcclusionHandling) -> LossPlan {
    let row = all_rows().into_iter().find(|r| r.id == "S0").unwrap();
    let config = TrainConfig::resolve(&row, TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    LossPlan { scales: 1, occlusion, ..config.plan }
}

/// Frames (-1, 0, +1) = `sources[0]`, image 0, `sources[1]`; identity poses; target depth 5;
/// source depths as given.
fn outputs(source_depth: [f32; 2], device: &Device) -> StepOutputs {
    let identity = || SourceOutputs {
        transform: Tensor::<2>::eye(4, device).reshape([1, 4, 4]),
        brightness: None,
    };
    let depth = [
        Some(constant(source_depth[0], device)),
        Some(constant(5.0, device)),
        Some(constant(source_depth[1], device)),
    ];
    let scale = ScaleOutputs { depth, disparity: constant(0.2, device), sigma: None };
    StepOutputs { scales: vec![scale], sources: [identity(), identity()], motion: None }
}

fn frames(sources: [u64; 2], device: &Device) -> StepFrames {
    let color = vec![image(sources[0], device), image(0, device), image(sources[1], device)];
    StepFrames { color_aug: color.clone(), color }
}

/// The photometric term; checks that the terms are the ones the header names.
fn photometric(plan: &LossPlan, outputs: &StepOutputs, frames: &StepFrames) -> f32 {
    let terms =
        loss(plan, outputs, frames, &LossInputs::for_step(plan, frames, DEFAULT_RUN_SEED, 0), 0)
            .unwrap();
    let names: Vec<&str> = terms.named().iter().map(|(name, _)| *name).collect();
    assert_eq!(names, LossTerms::names(plan));
    terms.photometric.into_scalar::<f32>()
}

#[test]
fn depth_consistency_with_one_occluded_source_averages_the_other() {
    let device = default_device();
    // Source -1 sees a surface at depth 1, in front of the target's point at 5: occluded.
    // Source +1 sees depth 10, behind it: kept.
    let one_occluded = outputs([1.0, 10.0], &device);
    let mixed = frames([1, 2], &device);
    let dc = photometric(&plan(OcclusionHandling::DepthConsistency), &one_occluded, &mixed);
    // Both sources kept and both the kept source's image: their mean is that source's error,
    // over the same pixels (those that project inside the image).
    let both_kept = outputs([10.0, 10.0], &device);
    let kept = photometric(
        &plan(OcclusionHandling::DepthConsistency),
        &both_kept,
        &frames([2, 2], &device),
    );
    assert!((dc - kept).abs() <= 1e-6 * kept, "DC {dc}, the kept source's error {kept}");
    let average = photometric(&plan(OcclusionHandling::Average), &one_occluded, &mixed);
    assert!((dc - average).abs() > 1e-3, "the occluded source changes the average: {average}");
    // M+D: the penalty keeps the minimum on the kept source, over the same pixels.
    let both = photometric(&plan(OcclusionHandling::Both { penalty: 10.0 }), &one_occluded, &mixed);
    assert!((both - dc).abs() <= 1e-6 * dc, "M+D {both}, DC {dc}");
    // No source keeps any pixel: nothing is counted and the term is 0.
    let none_kept = outputs([1.0, 1.0], &device);
    assert_eq!(photometric(&plan(OcclusionHandling::DepthConsistency), &none_kept, &mixed), 0.0);
}

#[test]
fn min_reprojection_takes_the_source_that_explains_the_target() {
    let device = default_device();
    let outputs = outputs([5.0, 5.0], &device);
    // Source +1 is the target itself (identity pose, the warp reproduces it).
    let mixed = frames([1, 0], &device);
    let min = photometric(&plan(OcclusionHandling::MinReprojection), &outputs, &mixed);
    let average = photometric(&plan(OcclusionHandling::Average), &outputs, &mixed);
    let other = photometric(&plan(OcclusionHandling::Average), &outputs, &frames([1, 1], &device));
    assert!(min < 1e-4, "min reprojection {min}");
    assert!((average - other / 2.0).abs() <= 1e-4 * other, "average {average}, source -1 {other}");
}

#[test]
fn a_part_the_plan_needs_but_the_predictions_lack_is_an_error_not_a_skip() {
    let device = default_device();
    let frames = frames([1, 2], &device);
    let outputs = outputs([5.0, 5.0], &device);
    let base = plan(OcclusionHandling::MinReprojection);
    let cases = [
        (
            LossPlan { brightness: BrightnessTerm::Affine { weight: 1e-2, scale: 0.01 }, ..base },
            "brightness",
        ),
        (
            LossPlan {
                uncertainty: UncertaintyTerm::On(
                    monodepth_repro::train::loss_constants::UncertaintyConfig {
                        scale: 10.0,
                        offset: 0.1,
                    },
                ),
                ..base
            },
            "uncertainty",
        ),
        (
            LossPlan {
                photometric: PhotometricTerm::DepthWeightedSsim {
                    ssim_weight: 0.85,
                    c2: 9e-6,
                    epsilon: 0.01,
                },
                ..base
            },
            "",
        ),
    ];
    for (plan, what) in cases {
        let result = loss(
            &plan,
            &outputs,
            &frames,
            &LossInputs::for_step(&plan, &frames, DEFAULT_RUN_SEED, 0),
            0,
        );
        if what.is_empty() {
            // DW-SSIM needs source depth, which these outputs have.
            assert!(result.is_ok());
            continue;
        }
        let error = result.unwrap_err().to_string();
        assert!(error.contains("loss plan needs") && error.contains(what), "{error}");
    }
    // A motion field the plan does not have is refused too.
    let mut with_motion = outputs.clone();
    with_motion.motion = Some(Tensor::zeros([2, 3, H, W], &device));
    let error = loss(
        &base,
        &with_motion,
        &frames,
        &LossInputs::for_step(&base, &frames, DEFAULT_RUN_SEED, 0),
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(error.contains("no motion map"), "{error}");
}

#[test]
fn the_csv_header_names_exactly_the_terms_of_each_rows_plan() {
    for row in all_rows() {
        let config = TrainConfig::resolve(&row, TrainProfile::Mini, DEFAULT_RUN_SEED).unwrap();
        let plan = config.plan;
        let mut names = vec!["photometric", "smoothness"];
        if row.settings.brightness_transform {
            names.push("brightness");
        }
        if row.settings.representation
            != monodepth_repro::experiment::Representation::ScaledDisparity
        {
            names.push("variance");
        }
        if row.settings.motion_map {
            names.extend(["motion_sparsity", "motion_smoothness"]);
        }
        assert_eq!(LossTerms::names(&plan), names, "row {}", row.id);
        assert_eq!(matches!(plan.auto_mask, AutoMasking::On { .. }), row.settings.auto_mask);
        assert_eq!(matches!(plan.motion, MotionTerm::On(_)), row.settings.motion_map);
    }
}
