//! Tests of the synthetic dataset, the KITTI formats and the loader.

mod augment;
mod bad_input;
mod formats;
mod generator;
mod loader;
mod locks;
mod splits;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use monodepth_repro::data::generate::{GenerateReport, generate};
use monodepth_repro::data::profile::{DEFAULT_SEED, Profile};

/// A fresh, empty scratch directory for one test (under cargo's per-target temp dir).
pub fn scratch(name: &str) -> PathBuf {
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("data-{name}-{}", std::process::id()));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The smoke dataset, generated once per test run.
pub fn smoke() -> &'static GenerateReport {
    static SMOKE: OnceLock<GenerateReport> = OnceLock::new();
    SMOKE.get_or_init(|| {
        let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
        generate(&spec, &scratch("smoke").join("smoke"), &|| {}).unwrap()
    })
}

/// The hand-made KITTI fixture.
pub fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/kitti_tiny")
}

/// Runs `f` with insta writing snapshots to the top-level `snapshots/` folder.
pub fn with_snapshots(f: impl FnOnce()) {
    insta::with_settings!({snapshot_path => "../../snapshots", prepend_module_to_snapshot => false}, { f() });
}
