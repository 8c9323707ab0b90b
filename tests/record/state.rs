//! A run folder's state, from its files, judged against the configuration expected of it.

use monodepth_repro::record::{Expected, RunDir, RunKind, RunState};
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::warmup_config::{warmup_config, warmup_dir};
use monodepth_repro::train::{TrainConfig, TrainProfile};

const SHA: &str = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";

fn checksums_json() -> String {
    format!(r#"{{"weights":"{SHA}","predictions":"{SHA}","metrics":"{SHA}","cpu":"x86_64"}}"#)
}

#[test]
fn a_run_folder_says_what_it_holds() {
    let root = tempfile::tempdir().unwrap();
    let dir = RunDir::new(root.path().join("S2"));
    let resolved = Expected::Resolved;
    assert_eq!(dir.state(resolved).unwrap(), RunState::Empty, "no folder");
    std::fs::create_dir_all(dir.path()).unwrap();
    assert_eq!(dir.state(resolved).unwrap(), RunState::Empty, "no config.json");
    let config =
        TrainConfig::resolve(&crate::train::row("S2"), TrainProfile::Smoke, DEFAULT_RUN_SEED)
            .unwrap();
    dir.write_config(&config).unwrap();
    assert_eq!(dir.state(resolved).unwrap(), RunState::Unfinished);
    assert_eq!(dir.state(Expected::Config(&config)).unwrap(), RunState::Unfinished);
    assert!(!dir.ended());
    std::fs::write(dir.diverged(), r#"{"step":3,"term":"smoothness","value":"NaN"}"#).unwrap();
    let RunState::Diverged(divergence) = dir.state(resolved).unwrap() else {
        panic!("a divergence")
    };
    assert_eq!((divergence.step, divergence.term.as_str()), (3, "smoothness"), "its record");
    std::fs::write(dir.checksums(), checksums_json()).unwrap();
    let RunState::Finished(checksums) = dir.state(resolved).unwrap() else {
        panic!("checksums win over a divergence")
    };
    assert_eq!(checksums.weights, SHA, "the state carries the checksums");
    assert!(dir.ended() && dir.finished());
    // Another configuration than the row resolves to now: an older code version.
    let json = RunDir::config_bytes(&config);
    let mut value: serde_json::Value = serde_json::from_slice(&json).unwrap();
    value["checkpoint_every"] = 7.into();
    std::fs::write(dir.config(), serde_json::to_vec_pretty(&value).unwrap()).unwrap();
    assert_eq!(dir.state(resolved).unwrap(), RunState::Stale);
    assert_eq!(dir.state(Expected::Config(&config)).unwrap(), RunState::Stale);
    // A file that is not JSON is corrupt, not another version's configuration.
    std::fs::write(dir.config(), "not json").unwrap();
    let error = dir.state(resolved).unwrap_err().to_string();
    assert!(error.contains("config.json") && error.contains("corrupt"), "{error}");
    assert_eq!(RunDir::RECORD_FILES[0], "config.json");
    assert_eq!(dir.loss(), root.path().join("S2").join("loss.csv"));
}

/// The configurations are compared parsed, not as bytes: the same configuration in another
/// layout of the file (here compact instead of pretty) is current.
#[test]
fn currency_compares_parsed_configurations() {
    let root = tempfile::tempdir().unwrap();
    let dir = RunDir::new(root.path().join("S2"));
    std::fs::create_dir_all(dir.path()).unwrap();
    let config =
        TrainConfig::resolve(&crate::train::row("S2"), TrainProfile::Smoke, DEFAULT_RUN_SEED)
            .unwrap();
    std::fs::write(dir.config(), serde_json::to_vec(&config).unwrap()).unwrap();
    assert_ne!(std::fs::read(dir.config()).unwrap(), RunDir::config_bytes(&config));
    assert!(dir.holds(Expected::Resolved).unwrap(), "another layout, the same configuration");
    assert!(dir.holds(Expected::Config(&config)).unwrap());
    let other = config.clone().with_steps(3);
    assert!(!dir.holds(Expected::Config(&other)).unwrap(), "another number of steps");
}

/// A warm-up's folder (under `warmup/`) is judged as a warm-up: current when it holds the
/// warm-up of some row, stale when it holds a row's own configuration.
#[test]
fn warmups_are_judged_as_warmups() {
    let root = tempfile::tempdir().unwrap();
    let row = TrainConfig::resolve(&crate::train::row("M3"), TrainProfile::Mini, 7).unwrap();
    let warmup = warmup_config(&row).unwrap().expect("a mini row starts from a warm-up");
    let dir = RunDir::new(warmup_dir(root.path(), &warmup));
    assert_eq!(dir.kind(), RunKind::WarmUp);
    std::fs::create_dir_all(dir.path()).unwrap();
    dir.write_config(&warmup).unwrap();
    assert_eq!(dir.state(Expected::Resolved).unwrap(), RunState::Unfinished, "a warm-up's");
    dir.write_config(&row).unwrap();
    assert_eq!(dir.state(Expected::Resolved).unwrap(), RunState::Stale, "a row's, not a warm-up's");
    let row_dir = RunDir::new(root.path().join("mini-seed7").join("M3"));
    assert_eq!(row_dir.kind(), RunKind::Row);
    std::fs::create_dir_all(row_dir.path()).unwrap();
    row_dir.write_config(&warmup).unwrap();
    // A warm-up's configuration in M3's folder names another row: a corrupt record.
    let error = row_dir.state(Expected::Resolved).unwrap_err().to_string();
    assert!(error.contains("corrupt") && error.contains("found S1"), "{error}");
}

/// A record of a newer layout than this code reads is refused by name, not misread.
#[test]
fn a_newer_record_schema_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let dir = RunDir::new(root.path().join("S2"));
    std::fs::create_dir_all(dir.path()).unwrap();
    let newer = checksums_json().replace(r#""cpu":"x86_64""#, r#""cpu":"x86_64","schema":2"#);
    std::fs::write(dir.checksums(), newer).unwrap();
    let error = dir.read_checksums().unwrap_err().to_string();
    assert!(error.contains("schema") && error.contains("newer"), "{error}");
    std::fs::write(
        dir.checksums(),
        checksums_json().replace(r#""cpu":"x86_64""#, r#""cpu":"x86_64","schema":1"#),
    )
    .unwrap();
    let checksums = dir.read_checksums().unwrap();
    assert!(!serde_json::to_string(&checksums).unwrap().contains("schema"), "schema 1 is left out");
}
