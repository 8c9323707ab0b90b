//! Run-group folder names: written and read in one place, round trip, refusals named.

use monodepth_repro::backend::ComputeDevice;
use monodepth_repro::record::{GroupStart, RunGroup};
use monodepth_repro::train::config::{DEFAULT_RUN_SEED, TrainingSignal};
use monodepth_repro::train::{TrainConfig, TrainProfile};

#[test]
fn group_names_round_trip() {
    for name in [
        "mini",
        "smoke",
        "mini-500steps",
        "mini-seed7",
        "mini-500steps-seed2024",
        "mini-500steps-seed2024-exact-poses",
        "mini-500steps-supervised",
        "full-pretrained",
        "full-128x64-b2-pretrained",
        "full-cuda",
        "full-cuda-supervised",
        "mini-3000steps-seed2024",
    ] {
        let group: RunGroup = name.parse().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(group.to_string(), name);
    }
    let group: RunGroup = "full-128x64-b2-pretrained-wgpu-exact-poses".parse().unwrap();
    assert_eq!(group.resolution, Some((128, 64)));
    assert_eq!(group.batch_size, Some(2));
    assert_eq!(group.start, GroupStart::Pretrained);
    assert_eq!(group.device, ComputeDevice::Wgpu);
    assert_eq!(group.signal, TrainingSignal::ExactPoses);
}

#[test]
fn a_name_that_is_not_a_group_is_refused() {
    for name in
        ["", "tiny", "mini-seed", "mini-seed7-500steps", "mini-seed2021", "mini-b0x", "mini-xyz"]
    {
        let error = name.parse::<RunGroup>().unwrap_err().to_string();
        assert!(error.contains("run group"), "{name}: {error}");
    }
}

/// A configuration's group is the one its folder is named after.
#[test]
fn a_configuration_names_its_group() {
    let row = crate::train::row("M3");
    let config = TrainConfig::resolve(&row, TrainProfile::Mini, DEFAULT_RUN_SEED).unwrap();
    assert_eq!(config.run_group().to_string(), "mini");
    let config = config.with_steps(500).with_signal(TrainingSignal::SupervisedDepth);
    assert_eq!(config.run_group().to_string(), "mini-500steps-supervised");
    let config = TrainConfig::resolve(&row, TrainProfile::Smoke, 2024).unwrap();
    assert_eq!(config.run_group(), RunGroup::of(TrainProfile::Smoke, Some(2), 2024));
    assert_eq!(config.run_group().to_string(), "smoke-seed2024");
}
