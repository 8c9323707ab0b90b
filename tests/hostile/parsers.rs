//! Fuzz-style property tests of every parser of user files: a real file, mutated (bytes
//! flipped, deleted, inserted, duplicated, truncated), is either accepted or refused with an
//! error that names the file; never a panic (proptest reports one as a failure). A run's
//! mutated record file is recorded or refused by `report`'s recording, and a refusal
//! changes nothing under the runs or the results.

use std::path::{Path, PathBuf};

use monodepth_repro::conformance::format::GoldenFile;
use monodepth_repro::data::kitti_format::CalibFile;
use monodepth_repro::data::manifest::read_manifest;
use monodepth_repro::data::splits::parse_split;
use monodepth_repro::record::{Expected, RunChecksums, RunDir};
use monodepth_repro::results::records::record_runs;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::{TrainConfig, TrainProfile};
use proptest::prelude::*;

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, Vec<u8>),
    Duplicate(usize, usize),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    // Bytes that matter to the formats: digits, signs, separators, quotes, brackets, NaN.
    let interesting = prop::sample::select(b"0123456789-+.eE:,\"[]{} \n\tNaninf\xff\x00".to_vec());
    let chunk = prop_oneof![
        prop::collection::vec(interesting.clone(), 1..4),
        Just(b"NaN".to_vec()),
        Just(b"1e999".to_vec()),
        Just(b"18446744073709551615".to_vec()),
        Just(b"-1".to_vec()),
    ];
    prop_oneof![
        (any::<usize>(), interesting).prop_map(|(i, b)| Edit::Flip(i, b)),
        (any::<usize>(), 1usize..16).prop_map(|(i, n)| Edit::Delete(i, n)),
        (any::<usize>(), chunk).prop_map(|(i, c)| Edit::Insert(i, c)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| Edit::Duplicate(i, n)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(bytes: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    for e in edits {
        let at = |i: usize, len: usize| if len == 0 { 0 } else { i % (len + 1) };
        match e {
            Edit::Flip(i, b) if !out.is_empty() => {
                let i = i % out.len();
                out[i] = *b;
            }
            Edit::Flip(..) => {}
            Edit::Delete(i, n) => {
                let i = at(*i, out.len());
                let end = (i + n).min(out.len());
                out.drain(i..end);
            }
            Edit::Insert(i, chunk) => {
                let i = at(*i, out.len());
                out.splice(i..i, chunk.iter().copied());
            }
            Edit::Duplicate(i, n) => {
                let i = at(*i, out.len());
                let piece: Vec<u8> = out[i..(i + n).min(out.len())].to_vec();
                out.splice(i..i, piece);
            }
            Edit::Truncate(i) => {
                let i = at(*i, out.len());
                out.truncate(i);
            }
        }
    }
    out
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    prop::collection::vec(edit(), 1..4)
}

#[track_caller]
fn named_or_ok<T>(result: monodepth_repro::Result<T>, path: &Path) {
    if let Err(error) = result {
        let message = error.to_string();
        assert!(
            message.contains(&path.display().to_string()),
            "{message} does not name {}",
            path.display()
        );
    }
}

/// A finished smoke R0 run with a learning curve, trained once per test process: the record
/// files a mutated copy of which [`record_runs`] must take or refuse.
fn recorded_run() -> &'static Path {
    static RUN: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let options = monodepth_repro::train::RunOptions {
            curve: monodepth_repro::train::LearningCurve::Every(1),
            ..crate::train::options(dir.path(), monodepth_repro::train::run::Checkpoints::Off)
        };
        let config =
            TrainConfig::resolve(&crate::train::row("R0"), TrainProfile::Smoke, DEFAULT_RUN_SEED)
                .unwrap();
        crate::train::finished(&config, &options);
        dir
    })
    .path()
}

fn fixture(path: &str) -> (PathBuf, Vec<u8>) {
    let path = crate::common::repo_root().join(path);
    let bytes = std::fs::read(&path).unwrap();
    (path, bytes)
}

/// A scratch copy of a mutated file at `name` in a fresh folder.
fn write_mutated(name: &str, bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    (dir, path)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_mutated_golden_file_parses_or_is_refused_by_name(edits in edits()) {
        let (path, bytes) = fixture("fixtures/goldens/depth_repr.json");
        let text = String::from_utf8_lossy(&apply(&bytes, &edits)).into_owned();
        named_or_ok(GoldenFile::parse(&text, &path), &path);
    }

    #[test]
    fn a_mutated_calibration_parses_or_is_refused_by_name(edits in edits()) {
        let (path, bytes) = fixture("fixtures/kitti_tiny/2011_09_26/calib_cam_to_cam.txt");
        let text = String::from_utf8_lossy(&apply(&bytes, &edits)).into_owned();
        match CalibFile::parse(&path, &text) {
            Ok(calib) => {
                for (key, count) in [("P_rect_02", 12), ("R_rect_00", 9), ("S_rect_02", 2)] {
                    match calib.get(key, count) {
                        Ok(values) => prop_assert!(values.iter().all(|v| v.is_finite())),
                        Err(error) => prop_assert!(error.to_string().contains(&path.display().to_string())),
                    }
                }
            }
            Err(error) => prop_assert!(error.to_string().contains(&path.display().to_string())),
        }
    }

    #[test]
    fn a_mutated_split_file_parses_or_is_refused_by_name(edits in edits()) {
        let (path, bytes) = fixture("fixtures/kitti_tiny/splits/train_files.txt");
        let text = String::from_utf8_lossy(&apply(&bytes, &edits)).into_owned();
        named_or_ok(parse_split(&path, &text), &path);
    }

    #[test]
    fn a_mutated_manifest_parses_or_is_refused_by_name(edits in edits()) {
        let bytes = std::fs::read(crate::train::smoke_root().join("manifest.json")).unwrap();
        let (dir, path) = write_mutated("manifest.json", &apply(&bytes, &edits));
        named_or_ok(read_manifest(dir.path()), &path);
    }

    #[test]
    fn a_mutated_checksums_record_parses_or_is_refused_by_name(edits in edits()) {
        let sha = "0123456789abcdef".repeat(4);
        let bytes = format!(
            "{{\n  \"weights\": \"{sha}\",\n  \"predictions\": \"{sha}\",\n  \"metrics\": \"{sha}\",\n  \"cpu\": \"x86_64: avx2 fma\"\n}}"
        );
        let (_dir, path) = write_mutated("checksums.json", &apply(bytes.as_bytes(), &edits));
        match RunChecksums::read(&path) {
            Ok(c) => prop_assert!(c.weights.len() == 64 && c.predictions.len() == 64 && c.metrics.len() == 64),
            Err(error) => prop_assert!(error.to_string().contains(&path.display().to_string())),
        }
    }

    #[test]
    fn a_mutated_config_record_is_current_or_not_or_refused_by_name(edits in edits()) {
        let config = TrainConfig::resolve(&crate::train::row("M3"), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
        let bytes = serde_json::to_vec_pretty(&config).unwrap();
        let (dir, path) = write_mutated("config.json", &apply(&bytes, &edits));
        named_or_ok(RunDir::new(dir.path()).holds(Expected::Resolved), &path);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_mutated_run_file_is_recorded_or_refused_by_name_and_a_refusal_changes_nothing(
        file in prop::sample::select(RunDir::RECORD_FILES.iter().filter(|f| **f != RunDir::DIVERGED).copied().collect::<Vec<_>>()),
        edits in edits(),
    ) {
        let scratch = tempfile::tempdir().unwrap();
        let (runs, results) = (scratch.path().join("runs"), scratch.path().join("results"));
        let run = runs.join("smoke/R0");
        std::fs::create_dir_all(&run).unwrap();
        for name in RunDir::RECORD_FILES {
            let from = recorded_run().join("smoke/R0").join(name);
            if from.is_file() {
                std::fs::copy(&from, run.join(name)).unwrap();
            }
        }
        record_runs(&runs, &results, "smoke").unwrap();
        let before = (crate::hostile::files_with_bytes(&runs), crate::hostile::files_with_bytes(&results));
        let path = run.join(file);
        let mutated = apply(&std::fs::read(&path).unwrap(), &edits);
        std::fs::write(&path, &mutated).unwrap();
        let runs_after_edit = crate::hostile::files_with_bytes(&runs);
        if let Err(error) = record_runs(&runs, &results, "smoke") {
            let message = error.to_string();
            prop_assert!(message.contains(&run.display().to_string()), "{message} names no file of {}", run.display());
            prop_assert!(crate::hostile::files_with_bytes(&results) == before.1, "a refusal changed results/: {message}");
            prop_assert!(crate::hostile::files_with_bytes(&runs) == runs_after_edit, "a refusal changed runs/: {message}");
        }
    }
}

/// A width-4 ResNet-18 state dict in torchvision's layout, written once: the weights file a
/// mutated copy of which the loader must take or refuse.
fn small_weights() -> &'static [u8] {
    static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BYTES.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("resnet18_w4.safetensors");
        let entries = crate::common::state_dict::torchvision_keys(
            monodepth_repro::nn::resnet::BlockKind::Basic,
            [2, 2, 2, 2],
            4,
        );
        crate::common::state_dict::write_safetensors(&path, &entries, &|_, n| vec![0.01; n]);
        std::fs::read(&path).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// Edits near the start reach the header (its length and JSON), later ones the data.
    #[test]
    fn a_mutated_weights_file_loads_or_is_refused_by_name(edits in edits()) {
        let bytes = small_weights();
        let head: Vec<Edit> = edits
            .into_iter()
            .map(|e| match e {
                Edit::Flip(i, b) => Edit::Flip(i % 600, b),
                Edit::Delete(i, n) => Edit::Delete(i % 600, n),
                Edit::Insert(i, c) => Edit::Insert(i % 600, c),
                Edit::Duplicate(i, n) => Edit::Duplicate(i % 600, n),
                Edit::Truncate(i) => Edit::Truncate(i),
            })
            .collect();
        let (_dir, path) = write_mutated("weights.safetensors", &apply(bytes, &head));
        let device = monodepth_repro::backend::default_device();
        let encoder = monodepth_repro::nn::ResNetConfig::resnet18().with_base_width(4).init(&device);
        named_or_ok(monodepth_repro::nn::weights::load_torchvision_resnet(encoder, &path), &path);
    }
}

#[test]
fn a_golden_shape_whose_element_count_overflows_is_refused_not_a_panic() {
    let text =
        std::fs::read_to_string(crate::common::goldens_dir().join("depth_repr.json")).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let case = &mut value["cases"][0];
    let (name, _) = case["inputs"].as_object().unwrap().iter().next().unwrap();
    let name = name.clone();
    // 2^32 * 2^32 wraps to 0 in usize arithmetic, which an empty `data` would have matched.
    case["inputs"][&name] =
        serde_json::json!({"shape": [4294967296u64, 4294967296u64], "data": []});
    let path = Path::new("overflow.json");
    let error = GoldenFile::parse(&value.to_string(), path).unwrap_err().to_string();
    assert!(
        error.contains("overflow.json") && error.contains(&name) && error.contains("more elements"),
        "{error}"
    );
}

#[test]
fn a_calibration_value_of_nan_is_refused_with_its_line() {
    let (path, bytes) = fixture("fixtures/kitti_tiny/2011_09_26/calib_cam_to_cam.txt");
    let text = String::from_utf8(bytes).unwrap();
    let line = text.lines().position(|l| l.starts_with("P_rect_02:")).unwrap();
    let edited: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let first = l.split_whitespace().nth(1).unwrap();
            if i == line { l.replacen(first, "NaN", 1) } else { l.to_string() }
        })
        .collect();
    assert!(edited[line].contains("NaN"));
    let calib = CalibFile::parse(&path, &edited.join("\n")).unwrap();
    let error = calib.get("P_rect_02", 12).unwrap_err().to_string();
    assert!(error.contains(&format!("line {}", line + 1)) && error.contains("finite"), "{error}");
}
