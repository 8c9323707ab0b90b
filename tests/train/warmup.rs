//! The shared pose warm-up: a row starts its pose net from the warm-up's final pose net,
//! everything else from its seed; the warm-up runs once and is checked when reused.

use burn::module::Module;
use monodepth_repro::backend::autodiff_device;
use monodepth_repro::nn::init::parameter_checksums;
use monodepth_repro::train::config::{DEFAULT_RUN_SEED, PoseInit, TrainProfile};
use monodepth_repro::train::model::Model;
use monodepth_repro::train::prerequisites::{Prerequisite, prepare, prerequisites};
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::warmup::{StartingPoint, initial_model, warmup_config, warmup_dir};
use monodepth_repro::train::{TrainConfig, run_row};

/// A smoke row that starts from a 2-step S1 warm-up.
fn warmed(id: &str) -> TrainConfig {
    let mut config =
        TrainConfig::resolve(&super::row(id), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    config.pose_init = PoseInit::WarmUp { row: "S1".to_string(), steps: 2 };
    config
}

#[test]
fn a_row_starts_from_the_warm_ups_pose_net_and_its_own_depth_net() {
    let runs = tempfile::tempdir().unwrap();
    let options = super::options(runs.path(), Checkpoints::Off);
    // R3: the brightness head, which S1 has not, keeps its own zero start.
    let config = warmed("R3");
    let device = autodiff_device();
    let start = prepare(&config, &options).unwrap();
    assert!(matches!(start, StartingPoint::PoseWarmUp(_)));
    let start = initial_model(&config, &start, &device).unwrap();

    let warmup = warmup_config(&config).unwrap().unwrap();
    assert_eq!((warmup.row.as_str(), warmup.steps), ("S1", 2));
    assert_eq!(warmup.pose_init, PoseInit::Scratch);
    let dir = warmup_dir(runs.path(), &warmup);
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
        )
    };
    let (start, trained, scratch) = (sums(&start), sums(&trained), sums(&scratch));
    assert_eq!(start.0, trained.0, "the pose encoder is the warm-up's");
    assert_eq!(start.1, trained.1, "the pose decoder is the warm-up's");
    assert_ne!(start.0, scratch.0, "two warm-up steps change the pose encoder");
    assert_eq!(start.2, scratch.2, "the brightness head keeps its own start");
    assert!(!start.2.is_empty(), "R3 has a brightness head");
    assert_eq!(start.3, scratch.3, "the depth encoder starts from its seed");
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
    let expected =
        vec![Prerequisite::PoseWarmUp { dir: warmup_dir(runs.path(), &warmup), config: warmup }];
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
    let Prerequisite::PoseWarmUp { config, .. } = prerequisite;
    config.clone()
}
