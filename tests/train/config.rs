//! Every row's resolved configuration is pinned; the full profile at least builds.

use monodepth_repro::experiment::Occlusion;
use monodepth_repro::train::config::{
    DEFAULT_RUN_SEED, MINI_SIGMOID_START, MINI_TRANSLATION_SCALE, MINI_WARMUP_STEPS, PoseInit,
};
use monodepth_repro::train::plan::{
    AutoMasking, BrightnessTerm, MotionTerm, PhotometricTerm, UncertaintyTerm,
};
use monodepth_repro::train::rows::{all_rows, find_rows};
use monodepth_repro::train::{TrainConfig, TrainProfile};

#[test]
fn snapshot_of_every_rows_resolved_mini_configuration() {
    let configs: Vec<TrainConfig> = all_rows()
        .iter()
        .map(|row| TrainConfig::resolve(row, TrainProfile::Mini, DEFAULT_RUN_SEED).unwrap())
        .collect();
    assert_eq!(configs.len(), 43);
    crate::snapshot!(
        "train_resolved_configs_mini",
        serde_json::to_string_pretty(&configs).unwrap()
    );
}

#[test]
fn rows_that_repeat_a_row_resolve_to_its_run_and_the_others_to_their_own() {
    for profile in [TrainProfile::Smoke, TrainProfile::Mini, TrainProfile::Full] {
        let resolve = |id: &str| TrainConfig::resolve(&super::row(id), profile, 2023).unwrap();
        for (row, run) in [("M0", "L1"), ("M1", "L2"), ("ResNet-18", "M3")] {
            assert_eq!(resolve(row), resolve(run), "{row} on {profile:?}");
            assert_eq!(resolve(row).row, run);
        }
    }
    // Every other row resolves to a configuration of its own.
    let configs: Vec<TrainConfig> = all_rows()
        .iter()
        .map(|row| TrainConfig::resolve(row, TrainProfile::Mini, DEFAULT_RUN_SEED).unwrap())
        .collect();
    for (i, a) in configs.iter().enumerate() {
        for b in &configs[i + 1..] {
            assert!(a != b || a.row == b.row, "rows {} and {} resolve alike", a.row, b.row);
        }
    }
}

#[test]
fn each_mini_row_warms_up_with_min_reprojection_without_auto_masking_in_its_depth_range() {
    let warmup_of = |id: &str| {
        let config =
            TrainConfig::resolve(&super::row(id), TrainProfile::Mini, DEFAULT_RUN_SEED).unwrap();
        match config.pose_init {
            PoseInit::WarmUp { row, steps } => (row, steps),
            other => panic!("mini row {id} starts its pose net from {other:?}"),
        }
    };
    // Plain disparity (depth >= 1) has its own warm-up; the other representations share S1's.
    for id in ["R0", "R2", "R5"] {
        assert_eq!(warmup_of(id), ("R1".to_string(), MINI_WARMUP_STEPS), "row {id}");
    }
    for id in ["S0", "S4", "L0", "M3", "C4", "EfficientNet-B4"] {
        assert_eq!(warmup_of(id), ("S1".to_string(), MINI_WARMUP_STEPS), "row {id}");
    }
    for warmup in ["R1", "S1"] {
        let settings = super::row(warmup).settings;
        assert!(!settings.auto_mask, "the warm-up {warmup} has no auto-masking");
        assert_eq!(settings.occlusion, Occlusion::MinReprojection, "warm-up {warmup}");
    }
}

#[test]
fn the_paper_switches_reach_the_loss() {
    let resolve = |id: &str| TrainConfig::resolve(&super::row(id), TrainProfile::Mini, 7).unwrap();
    // Variance loss for disparity and softplus only (paper section 3.1).
    assert_eq!(resolve("R0").plan.regularisers.variance_weight, Some(1e-6));
    assert_eq!(resolve("S0").plan.regularisers.variance_weight, None);
    assert_eq!(resolve("L0").plan.regularisers.variance_weight, Some(1e-6));
    assert!(matches!(resolve("R3").plan.brightness, BrightnessTerm::Affine { .. }));
    let r4 = resolve("R4").plan;
    assert!(matches!(r4.photometric, PhotometricTerm::DepthWeightedSsim { .. }));
    assert!(matches!(r4.auto_mask, AutoMasking::On { .. }));
    assert!(matches!(resolve("M2").plan.uncertainty, UncertaintyTerm::On(_)));
    let m3 = resolve("M3");
    let MotionTerm::On(motion) = m3.plan.motion else { panic!("M3 has a motion map") };
    assert!(motion.start_step > 0 && motion.full_step > motion.start_step);
    assert_eq!(motion.ramp(motion.start_step), 0.0);
    assert_eq!(motion.ramp(motion.full_step), 1.0);
    assert!(!resolve("M0").plan.needs_source_depth(0) && resolve("D0").plan.needs_source_depth(0));
    assert!(!m3.plan.needs_source_depth(motion.start_step));
    assert!(m3.plan.needs_source_depth(motion.start_step + 1));
    assert_eq!(m3.seed, 7);
    let effnet = resolve("EfficientNet-B4");
    assert_eq!(effnet.plan, m3.plan);
    assert_ne!(effnet.encoder, m3.encoder);
}

#[test]
fn the_full_profile_builds_the_papers_settings() {
    let config = TrainConfig::resolve(&super::row("M3"), TrainProfile::Full, 1).unwrap();
    assert_eq!(config.resolution, (640, 192));
    assert_eq!(config.batch_size, 12);
    assert_eq!(config.steps, 3317 * 20);
    assert_eq!(config.optimizer.learning_rate_at(3317 * 14 - 1), 1e-4);
    assert!((config.optimizer.learning_rate_at(3317 * 14) - 1e-5).abs() < 1e-20);
    assert!(config.data.synthetic.is_none());
}

#[test]
fn an_unknown_row_id_lists_the_valid_ids() {
    let error = find_rows(&["M9".to_string()]).unwrap_err().to_string();
    assert!(
        error.contains("\"M9\"") && error.contains("M3") && error.contains("EfficientNet-B4"),
        "{error}"
    );
}

#[test]
fn a_steps_override_keeps_the_motion_schedule_shares_and_its_own_run_folder() {
    let m3 = TrainConfig::resolve(&super::row("M3"), TrainProfile::Mini, 1).unwrap();
    // Seed 1 is not the default seed: its runs have their own folders too.
    assert_eq!(m3.run_group().to_string(), "mini-seed1");
    let long = m3.with_steps(500);
    assert_eq!(long.run_group(), "mini-500steps-seed1");
    let default_seed = TrainConfig::resolve(&super::row("M3"), TrainProfile::Mini, 2021).unwrap();
    assert_eq!(default_seed.run_group(), "mini");
    assert_eq!(default_seed.with_steps(500).run_group(), "mini-500steps");
    let MotionTerm::On(motion) = long.plan.motion else { panic!("M3 has a motion map") };
    // The mini profile: off for a fifth, ramped over the next fifth.
    assert_eq!((motion.start_step, motion.full_step), (100, 200));
    let full = TrainConfig::resolve(&super::row("M3"), TrainProfile::Full, 2021).unwrap();
    let MotionTerm::On(motion) = full.with_steps(1000).plan.motion else { panic!("M3") };
    // The full profile: off for half, ramped over the next quarter.
    assert_eq!((motion.start_step, motion.full_step), (500, 750));
}

#[test]
fn only_the_mini_profile_changes_the_depth_unit_the_brightness_range_and_the_sigma_floor() {
    use monodepth_repro::nn::pose::BRIGHTNESS_SCALE;
    use monodepth_repro::train::config::{MINI_BRIGHTNESS_SCALE, MINI_SIGMA_OFFSET};
    use monodepth_repro::train::loss_constants::{SIGMA_OFFSET, SIGMA_SCALE};
    for profile in [TrainProfile::Smoke, TrainProfile::Mini, TrainProfile::Full] {
        let mini = profile == TrainProfile::Mini;
        let c4 = TrainConfig::resolve(&super::row("C4"), profile, DEFAULT_RUN_SEED).unwrap();
        let UncertaintyTerm::On(form) = c4.plan.uncertainty else { panic!("C4 has sigma") };
        let offset = if mini { MINI_SIGMA_OFFSET } else { SIGMA_OFFSET };
        assert_eq!((form.scale, form.offset), (SIGMA_SCALE, offset), "{profile:?}");
        let s3 = TrainConfig::resolve(&super::row("S3"), profile, DEFAULT_RUN_SEED).unwrap();
        let scale = if mini { MINI_BRIGHTNESS_SCALE } else { BRIGHTNESS_SCALE };
        assert_eq!(s3.plan.brightness, BrightnessTerm::Affine { weight: 1e-2, scale });
        assert_eq!(s3.plan.brightness_scale(), scale, "{profile:?}");
        let device = monodepth_repro::backend::default_device();
        let model = monodepth_repro::train::model::Model::new(&s3, &device);
        assert_eq!(model.pose.decoder.brightness_scale, scale, "the pose net gets the scale");
        assert_eq!(
            model.pose.decoder.translation_scale,
            if mini { MINI_TRANSLATION_SCALE } else { 1.0 }
        );
        let r2 = TrainConfig::resolve(&super::row("R2"), profile, DEFAULT_RUN_SEED).unwrap();
        let l2 = TrainConfig::resolve(&super::row("L2"), profile, DEFAULT_RUN_SEED).unwrap();
        let start = mini.then_some(MINI_SIGMOID_START);
        assert_eq!((s3.depth_head_start, r2.depth_head_start), (start, start), "{profile:?}");
        assert_eq!(l2.depth_head_start, None, "softplus has no sigmoid to start");
    }
    // Paper values stay out of config.json, so the smoke and full configurations are as before.
    let smoke = TrainConfig::resolve(&super::row("S3"), TrainProfile::Smoke, 2021).unwrap();
    let text = serde_json::to_string(&smoke).unwrap();
    for field in ["brightness_scale", "translation_scale", "depth_head_start"] {
        assert!(!text.contains(field), "{field} in {text}");
    }
}

#[test]
fn only_mini_efficientnets_change_their_batch_norm_momentum() {
    use monodepth_repro::backend::default_device;
    use monodepth_repro::nn::DepthEncoder;
    use monodepth_repro::nn::efficientnet::BN_MOMENTUM;
    use monodepth_repro::train::config::MINI_EFFICIENTNET_BN_MOMENTUM;
    use monodepth_repro::train::model::Model;

    for row in all_rows() {
        for profile in [TrainProfile::Smoke, TrainProfile::Mini, TrainProfile::Full] {
            let config = TrainConfig::resolve(&row, profile, DEFAULT_RUN_SEED).unwrap();
            let efficientnet = row.id.starts_with("EfficientNet");
            let expected = (efficientnet && profile == TrainProfile::Mini)
                .then_some(MINI_EFFICIENTNET_BN_MOMENTUM);
            assert_eq!(config.efficientnet_bn_momentum, expected, "{} {profile:?}", row.id);
        }
    }
    let momenta = |profile| {
        let config = TrainConfig::resolve(&super::row("EfficientNet-B0"), profile, 1).unwrap();
        let DepthEncoder::EfficientNet(encoder) =
            Model::new(&config, &default_device()).depth_encoder
        else {
            panic!("EfficientNet-B0 built another encoder");
        };
        let mut momenta = vec![encoder.bn0.momentum, encoder.bn1.momentum];
        for block in &encoder.blocks {
            momenta.extend(block.bn0.as_ref().map(|bn| bn.momentum));
            momenta.extend([block.bn1.momentum, block.bn2.momentum]);
        }
        momenta
    };
    let mini = momenta(TrainProfile::Mini);
    assert!(mini.len() > 30 && mini.iter().all(|&m| m == MINI_EFFICIENTNET_BN_MOMENTUM));
    assert!(momenta(TrainProfile::Smoke).iter().all(|&m| m == BN_MOMENTUM));
    assert_ne!(MINI_EFFICIENTNET_BN_MOMENTUM, BN_MOMENTUM);
}

#[test]
fn config_json_reads_back_as_the_same_plan_for_every_row_and_profile() {
    for profile in [TrainProfile::Smoke, TrainProfile::Mini, TrainProfile::Full] {
        for row in all_rows() {
            let config = TrainConfig::resolve(&row, profile, DEFAULT_RUN_SEED).unwrap();
            let json = serde_json::to_vec_pretty(&config).unwrap();
            let back: TrainConfig = serde_json::from_slice(&json).unwrap();
            assert_eq!(back, config, "row {} ({profile:?})", row.id);
            assert_eq!(serde_json::to_vec_pretty(&back).unwrap(), json, "row {}", row.id);
        }
    }
}

#[test]
fn config_json_whose_switches_and_constants_disagree_is_refused() {
    let config = TrainConfig::resolve(&super::row("R4"), TrainProfile::Mini, 7).unwrap();
    let json = serde_json::to_value(&config).unwrap();
    let refused = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut value = json.clone();
        edit(&mut value);
        serde_json::from_value::<TrainConfig>(value).unwrap_err().to_string()
    };
    let e = refused(&|v| v["loss"]["dw_ssim"] = serde_json::Value::Null);
    assert!(e.contains("settings.dw_ssim") && e.contains("loss.dw_ssim"), "{e}");
    let e = refused(&|v| v["settings"]["auto_mask"] = false.into());
    assert!(e.contains("settings.auto_mask") && e.contains("loss.auto_mask_noise"), "{e}");
    let e = refused(&|v| v["depth_head"] = "Raw".into());
    assert!(e.contains("heads") && e.contains("Raw"), "{e}");
    let e = refused(&|v| v["settings"]["depth_encoder"] = "resnet50".into());
    assert!(e.contains("depth_encoder") && e.contains("ResNet18"), "{e}");
    let e = refused(&|v| v["settings"]["representation"] = "scaled_disparity".into());
    assert!(e.contains("depth_clamp"), "{e}");
    let e = refused(&|v| v["depth_head_start"] = 1.5.into());
    assert!(e.contains("depth_head_start") && e.contains("1.5"), "{e}");
    // R4 has no brightness transform, so a brightness scale has nothing to scale.
    let e = refused(&|v| v["loss"]["brightness_scale"] = 0.1.into());
    assert!(e.contains("brightness_scale"), "{e}");
    let e = refused(&|v| v["translation_scale"] = (-1.0).into());
    assert!(e.contains("translation_scale") && e.contains("-1"), "{e}");
}

#[test]
fn command_line_choices_enter_the_config_and_its_group() {
    use monodepth_repro::train::choices::RunChoices;
    use monodepth_repro::train::config::{EncoderInit, WeightsFile};
    let resolve = |id: &str| {
        TrainConfig::resolve(&super::row(id), TrainProfile::Full, DEFAULT_RUN_SEED).unwrap()
    };
    let weights = WeightsFile { file: "r18.pth".into(), sha256: "ab".into() };
    let choices = RunChoices {
        resolution: Some((128, 64)),
        batch_size: Some(2),
        encoder_weights: Some(weights.clone()),
        ..RunChoices::default()
    };
    let config = choices.apply(resolve("M3")).unwrap();
    assert_eq!((config.resolution, config.batch_size), ((128, 64), 2));
    assert_eq!(config.encoder_init, EncoderInit::Pretrained(weights.clone()));
    assert_eq!(config.pose_init, PoseInit::Pretrained(weights.clone()), "ResNet-18: the same file");
    assert_eq!(config.run_group(), "full-128x64-b2-pretrained");
    assert_eq!(RunChoices::of(&config).apply(resolve("M3")).unwrap(), config);
    // The profile's own input and no weights: the plain group, the paper's config unchanged.
    assert_eq!(RunChoices::default().apply(resolve("M3")).unwrap(), resolve("M3"));
    assert_eq!(resolve("M3").run_group(), "full");
    // A ResNet-50 depth encoder needs the pose encoder's ResNet-18 file named.
    let error = choices.apply(resolve("ResNet-50")).unwrap_err().to_string();
    assert!(error.contains("--pose-encoder-weights") && error.contains("ResNet-50"), "{error}");
    let pose = WeightsFile { file: "r18.pth".into(), sha256: "cd".into() };
    let both = RunChoices { pose_encoder_weights: Some(pose.clone()), ..choices.clone() };
    assert_eq!(
        both.apply(resolve("ResNet-50")).unwrap().pose_init,
        PoseInit::Pretrained(pose.clone())
    );
    // On the mini profile the depth encoder starts from the warm-up, which a pose encoder
    // from a file replaces: the depth encoder then starts from its seed, or from its file.
    let mini =
        TrainConfig::resolve(&super::row("M3"), TrainProfile::Mini, DEFAULT_RUN_SEED).unwrap();
    assert_eq!(mini.encoder_init, EncoderInit::WarmUp);
    let pose_only = RunChoices { pose_encoder_weights: Some(pose), ..RunChoices::default() };
    let applied = pose_only.apply(mini.clone()).unwrap();
    assert_eq!(applied.encoder_init, EncoderInit::Seeded);
    assert_eq!(applied.run_group(), "mini-pretrained");
    assert_eq!(choices.apply(mini).unwrap().encoder_init, EncoderInit::Pretrained(weights));
    for (bad, what) in [
        (RunChoices { resolution: Some((100, 64)), ..RunChoices::default() }, "100x64"),
        (RunChoices { resolution: Some((32, 64)), ..RunChoices::default() }, "32x64"),
        (RunChoices { batch_size: Some(0), ..RunChoices::default() }, "found 0"),
    ] {
        let error = bad.apply(resolve("M3")).unwrap_err().to_string();
        assert!(error.contains(what), "{error}");
    }
}
