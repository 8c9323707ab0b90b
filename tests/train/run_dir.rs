//! A run folder's state, from its files.

use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::run_dir::{RunDir, RunState};
use monodepth_repro::train::{TrainConfig, TrainProfile};

#[test]
fn a_run_folder_says_what_it_holds() {
    let root = tempfile::tempdir().unwrap();
    let dir = RunDir::new(root.path().join("S2"));
    assert_eq!(dir.state().unwrap(), RunState::Empty, "no folder");
    std::fs::create_dir_all(dir.path()).unwrap();
    assert_eq!(dir.state().unwrap(), RunState::Empty, "no config.json");
    let config =
        TrainConfig::resolve(&super::row("S2"), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    let json = serde_json::to_vec_pretty(&config).unwrap();
    std::fs::write(dir.config(), &json).unwrap();
    assert_eq!(dir.state().unwrap(), RunState::Unfinished);
    assert!(!dir.ended());
    std::fs::write(dir.diverged(), "{}").unwrap();
    assert_eq!(dir.state().unwrap(), RunState::Diverged);
    std::fs::write(dir.checksums(), "{}").unwrap();
    assert_eq!(dir.state().unwrap(), RunState::Finished, "checksums win over a divergence");
    assert!(dir.ended());
    // Another configuration than the row resolves to now: an older code version.
    let mut value: serde_json::Value = serde_json::from_slice(&json).unwrap();
    value["checkpoint_every"] = 7.into();
    std::fs::write(dir.config(), serde_json::to_vec_pretty(&value).unwrap()).unwrap();
    assert_eq!(dir.state().unwrap(), RunState::Stale);
    std::fs::write(dir.config(), "not json").unwrap();
    assert_eq!(dir.state().unwrap(), RunState::Stale, "an unreadable config.json");
    assert_eq!(RunDir::RECORD_FILES[0], "config.json");
    assert_eq!(dir.loss(), root.path().join("S2").join("loss.csv"));
}
