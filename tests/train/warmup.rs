//! The shared warm-up: a row starts its pose net, and its depth encoder when its
//! `EncoderInit` says so, from the warm-up's final networks, everything else from its seed;
//! the warm-up runs once, with the row's depth encoder, and is checked when reused.

use burn::module::Module;
use monodepth_repro::backend::autodiff_device;
use monodepth_repro::nn::encoder::EncoderKind;
use monodepth_repro::nn::init::parameter_checksums;
use monodepth_repro::train::config::{DEFAULT_RUN_SEED, EncoderInit, PoseInit, TrainProfile};
use monodepth_repro::train::model::Model;
use monodepth_repro::train::prerequisites::{Prerequisite, prepare, prerequisites};
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::warmup::{StartingPoint, initial_model};
use monodepth_repro::train::warmup_config::{warmup_config, warmup_dir};
use monodepth_repro::train::{TrainConfig, run_row};

/// A smoke row that starts its pose net and its depth encoder from a 2-step S1 warm-up.
fn warmed(id: &str) -> TrainConfig {
    let mut config =
        TrainConfig::resolve(&super::row(id), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    config.pose_init = PoseInit::WarmUp { row: "S1".to_string(), steps: 2 };
    config.encoder_init = EncoderInit::WarmUp;
    config
}

#[test]
fn a_row_starts_from_the_warm_ups_pose_net_and_depth_encoder_and_its_own_decoder() {
    let runs = tempfile::tempdir().unwrap();
    let options = super::options(runs.path(), Checkpoints::Off);
    // R3: the brightness head, which S1 has not, keeps its own zero start.
    let config = warmed("R3");
    let pose_only = TrainConfig { encoder_init: EncoderInit::Seeded, ..config.clone() };
    let device = autodiff_device();
    let start = prepare(&config, &options).unwrap();
    assert!(matches!(start, StartingPoint::WarmUp(_)));
    let warmup = warmup_config(&config).unwrap().unwrap();
    assert_eq!(warmup_config(&pose_only).unwrap().unwrap(), warmup, "one warm-up for both");
    let (both, pose_only) = (
        initial_model(&config, &start, &device).unwrap(),
        initial_model(&pose_only, &start, &device).unwrap(),
    );

    assert_eq!((warmup.row.as_str(), warmup.steps), ("S1", 2));
    assert_eq!(
        (&warmup.pose_init, &warmup.encoder_init),
        (&PoseInit::Scratch, &EncoderInit::Seeded)
    );
    let dir = warmup_dir(runs.path(), &warmup);
    assert!(dir.ends_with("smoke/warmup/S1-2steps-seed2021"), "{}", dir.display());
    assert!(dir.join("checksums.json").is_file(), "the warm-up ran into {}", dir.display());
    let trained = Model::new(&warmup, &device)
        .try_load_file(dir.join("checkpoint").join("model.bpk"))
        .unwrap();
    let scratch = Model::new(&config, &device);

    let sums = |m: &Model| {
        (
            parameter_checksums(&m.pose.encoder).entries,
            parameter_checksums(&m.pose.decoder.pose2).entries,
            parameter_checksums(&m.pose.decoder.brightness).entries,
            parameter_checksums(&m.depth_encoder).entries,
            parameter_checksums(&m.depth_decoder).entries,
        )
    };
    let (both, pose_only, trained, scratch) =
        (sums(&both), sums(&pose_only), sums(&trained), sums(&scratch));
    for start in [&both, &pose_only] {
        assert_eq!(start.0, trained.0, "the pose encoder is the warm-up's");
        assert_eq!(start.1, trained.1, "the pose decoder is the warm-up's");
        assert_eq!(start.2, scratch.2, "the brightness head keeps its own start");
        assert_eq!(start.4, scratch.4, "the depth decoder starts from its seed");
    }
    assert_ne!(both.0, scratch.0, "two warm-up steps change the pose encoder");
    assert!(!both.2.is_empty(), "R3 has a brightness head");
    assert_eq!(both.3, trained.3, "EncoderInit::WarmUp: the depth encoder is the warm-up's");
    assert_ne!(trained.3, scratch.3, "two warm-up steps change the depth encoder");
    assert_eq!(pose_only.3, scratch.3, "EncoderInit::Seeded: the depth encoder from its seed");
}

#[test]
fn the_warm_up_trains_the_rows_depth_encoder_in_its_own_folder() {
    let runs = tempfile::tempdir().unwrap();
    for (row, encoder, folder) in [
        ("ResNet-18", EncoderKind::ResNet18, "S1-2steps-seed2021"),
        ("DeResNet-18", EncoderKind::DeResNet18, "S1-deresnet-18-2steps-seed2021"),
        ("EfficientNet-B0", EncoderKind::EfficientNetB0, "S1-efficientnet-b0-2steps-seed2021"),
    ] {
        let config = warmed(row);
        let warmup = warmup_config(&config).unwrap().unwrap();
        assert_eq!((warmup.row.as_str(), warmup.encoder), ("S1", encoder), "{row}");
        assert_eq!(warmup.efficientnet_bn_momentum, config.efficientnet_bn_momentum, "{row}");
        let dir = warmup_dir(runs.path(), &warmup);
        assert!(dir.ends_with(format!("smoke/warmup/{folder}")), "{row}: {}", dir.display());
        // A row that starts only its pose net from the warm-up shares S1's own.
        let pose_only = TrainConfig { encoder_init: EncoderInit::Seeded, ..config };
        let shared = warmup_config(&pose_only).unwrap().unwrap();
        assert_eq!(shared.encoder, EncoderKind::ResNet18, "{row}");
    }
}

#[test]
fn every_mini_row_starts_its_depth_encoder_from_the_warm_up() {
    for id in ["S2", "R2", "M3", "ResNet-50", "DeResNet-18", "EfficientNet-B4"] {
        let config =
            TrainConfig::resolve(&super::row(id), TrainProfile::Mini, DEFAULT_RUN_SEED).unwrap();
        assert_eq!(config.encoder_init, EncoderInit::WarmUp, "{id}");
        assert!(matches!(config.pose_init, PoseInit::WarmUp { .. }), "{id}");
        assert_eq!(config.run_group(), "mini", "{id}: no -pretrained suffix");
        let smoke =
            TrainConfig::resolve(&super::row(id), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
        assert_eq!(smoke.encoder_init, EncoderInit::Seeded, "{id}");
    }
}

#[test]
fn a_warm_up_encoder_without_a_warm_up_is_refused_in_config_json() {
    let config = warmed("S2");
    let mut value = serde_json::to_value(&config).unwrap();
    assert_eq!(value["encoder_init"], serde_json::json!("warm_up"), "{value:#}");
    value["pose_init"] = serde_json::json!("scratch");
    let error = serde_json::from_value::<TrainConfig>(value).unwrap_err().to_string();
    assert!(error.contains("pose_init") && error.contains("warm_up"), "{error}");
}

#[test]
fn the_warm_up_runs_once_and_a_tampered_one_is_refused() {
    let runs = tempfile::tempdir().unwrap();
    let options = super::options(runs.path(), Checkpoints::Off);
    let first = super::finished(&warmed("R2"), &options);
    let warmup = warmup_config(&warmed("R2")).unwrap().unwrap();
    let dir = warmup_dir(runs.path(), &warmup);
    let loss = std::fs::read(dir.join("loss.csv")).unwrap();

    // A second row reuses it; the same row in a fresh folder gives the same checksums.
    super::finished(&warmed("S2"), &options);
    assert_eq!(std::fs::read(dir.join("loss.csv")).unwrap(), loss);
    let fresh = tempfile::tempdir().unwrap();
    assert_eq!(
        super::finished(&warmed("R2"), &super::options(fresh.path(), Checkpoints::Off)),
        first
    );

    // Weights that are not the warm-up's are named, with what to do.
    let checksums_path = dir.join("checksums.json");
    let text = std::fs::read_to_string(&checksums_path).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["weights"] = serde_json::Value::String("0".repeat(64));
    std::fs::write(&checksums_path, value.to_string()).unwrap();
    let forced = monodepth_repro::train::RunOptions { force: true, ..options };
    let error = run_row(&warmed("R2"), &forced).unwrap_err().to_string();
    assert!(error.contains("warm-up's weights") && error.contains("remove"), "{error}");
}

#[test]
fn the_warm_up_is_an_explicit_prerequisite_and_a_wrong_start_is_refused() {
    let runs = tempfile::tempdir().unwrap();
    let config = warmed("R2");
    let warmup = warmup_config(&config).unwrap().unwrap();
    let listed = prerequisites(&config, runs.path()).unwrap();
    let expected = vec![Prerequisite { dir: warmup_dir(runs.path(), &warmup), config: warmup }];
    assert_eq!(listed, expected);
    assert!(!listed[0].finished());
    assert!(prerequisites(&listed_config(&listed[0]), runs.path()).unwrap().is_empty());

    // A warm-up row given a seeded start, or a row without one given one, is an error.
    let device = autodiff_device();
    let error = initial_model(&config, &StartingPoint::Seeded, &device).unwrap_err().to_string();
    assert!(error.contains("needs the warm-up S1") && error.contains("a seeded start"), "{error}");
    let options = super::options(runs.path(), Checkpoints::Off);
    let start = prepare(&config, &options).unwrap();
    assert!(listed[0].finished());
    let scratch = listed_config(&listed[0]);
    let error = initial_model(&scratch, &start, &device).unwrap_err().to_string();
    assert!(error.contains("needs none") && error.contains("the warm-up in"), "{error}");
}

fn listed_config(prerequisite: &Prerequisite) -> TrainConfig {
    prerequisite.config.clone()
}
