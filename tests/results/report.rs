//! `report` records the runs into `results/`, writes the results section between its markers
//! from the records alone, idempotently, and the plot.

use monodepth_repro::results::records::RecordChange;
use monodepth_repro::results::report::ReportOptions;
use monodepth_repro::results::report::{begin_marker, end_marker, report};
use monodepth_repro::train::config::{DEFAULT_RUN_SEED, PoseInit};
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::{TrainConfig, TrainProfile};

#[test]
fn the_report_shows_finished_diverged_and_stale_rows_beside_the_paper() {
    let runs = tempfile::tempdir().unwrap();
    let resolve = |id: &str| {
        TrainConfig::resolve(&crate::train::row(id), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap()
    };
    let options = crate::train::options(runs.path(), Checkpoints::Off);
    let sums = crate::train::finished(&resolve("R0"), &options);
    // R1: R0 with min reprojection, the first of the paper's ablations.
    crate::train::finished(&resolve("R1"), &options);
    // S0 with a pose warm-up, which this code does not resolve for the smoke profile: a run
    // of another configuration (as after a code change), so the report must not show it.
    // It also trains the warm-up the report lists.
    let mut s0 = resolve("S0");
    s0.pose_init = PoseInit::WarmUp { row: "S1".to_string(), steps: 2 };
    let stale = crate::train::finished(&s0, &options);
    let abs_rel = |id: &str| {
        let bytes = std::fs::read(runs.path().join("smoke").join(id).join("metrics.json")).unwrap();
        let metrics: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        metrics["metrics"]["abs_rel"].as_f64().unwrap()
    };
    let ours = abs_rel("R1") - abs_rel("R0");
    let s1 = runs.path().join("smoke/S1");
    std::fs::create_dir_all(&s1).unwrap();
    std::fs::write(s1.join("config.json"), serde_json::to_vec_pretty(&resolve("S1")).unwrap())
        .unwrap();
    std::fs::write(
        s1.join("diverged.json"),
        r#"{"step": 7, "term": "smoothness", "value": "NaN"}"#,
    )
    .unwrap();
    // As a diverged run leaves it: the loss of the seven steps before the divergence.
    let names = monodepth_repro::train::supervision::Supervision::term_names(&resolve("S1"));
    let rows: Vec<monodepth_repro::record::LossRow> = (0..7)
        .map(|step| monodepth_repro::record::LossRow {
            step,
            learning_rate: 1e-4,
            total: 1.0,
            terms: vec![1.0 / names.len() as f64; names.len()],
        })
        .collect();
    monodepth_repro::record::RunDir::new(&s1).write_loss(&names, &rows).unwrap();
    let out = runs.path().join("REPRODUCING.md");
    let (begin, end) = (begin_marker("smoke"), end_marker("smoke"));
    std::fs::write(&out, format!("# Title\n\nbefore\n\n{begin}\nold\n{end}\n\nafter\n")).unwrap();
    // S0's record as an older version of the code would have left it: a stale record.
    let results = tempfile::tempdir().unwrap();
    let s0_record = results.path().join("smoke/S0");
    std::fs::create_dir_all(&s0_record).unwrap();
    for file in ["config.json", "metrics.json", "checksums.json"] {
        std::fs::copy(runs.path().join("smoke/S0").join(file), s0_record.join(file)).unwrap();
    }
    let args = ReportOptions {
        profile: TrainProfile::Smoke,
        runs: Some(runs.path().to_path_buf()),
        results: results.path().to_path_buf(),
        out: out.clone(),
        figures: runs.path().join("docs"),
        steps: None,
        seed: monodepth_repro::train::config::DEFAULT_RUN_SEED,
        force: false,
        device: monodepth_repro::backend::ComputeDevice::Cpu,
    };
    let outcome = report(&args).unwrap();
    let record = |id: &str| results.path().join("smoke").join(id);
    let mut recorded: Vec<String> = outcome.records.iter().map(ToString::to_string).collect();
    recorded.sort();
    assert_eq!(
        recorded.len(),
        5,
        "R0, R1, the diverged S1, the warm-up, the stale S0: {recorded:?}"
    );
    assert!(
        recorded.iter().any(|c| c.starts_with("not recorded: ") && c.contains("S0")),
        "{recorded:?}"
    );
    for (id, file) in [
        ("R0", "checksums.json"),
        ("R0", "loss.csv"),
        ("R1", "metrics.json"),
        ("S1", "diverged.json"),
    ] {
        assert_eq!(
            std::fs::read(record(id).join(file)).unwrap(),
            std::fs::read(runs.path().join("smoke").join(id).join(file)).unwrap(),
            "{id}/{file} is recorded as it is"
        );
    }
    assert!(!record("S0").join("loss.csv").exists(), "a stale run is not recorded");
    assert!(record("warmup/S1-2steps-seed2021/checksums.json").is_file());
    let first = std::fs::read_to_string(&out).unwrap();
    assert!(
        first.starts_with("# Title\n\nbefore\n\n") && first.ends_with("\n\nafter\n"),
        "{first}"
    );
    assert!(!first.contains("\nold\n"));
    assert!(first.contains("| 1 | R0 | P | 0.123 |"), "{first}");
    assert!(first.contains(&format!("`{}`", &sums.weights[..12])), "{first}");
    assert!(first.contains("diverged at step 7: `smoothness` = NaN"), "{first}");
    assert!(first.contains("| | | O | not run |"), "{first}");
    assert!(
        first.contains("2 of 43 rows finished (1 more have a run of an older configuration"),
        "{first}"
    );
    assert!(first.contains("| | | O | stale: run with an older configuration"), "{first}");
    assert!(!first.contains(&stale.weights[..12]), "the stale run's numbers are not shown");
    // The paper: R1 0.121 against R0 0.123. Two smoke steps barely move the rows: a
    // difference below the paper's printed precision (0.0005) is no change, and not counted.
    let unchanged = ours.abs() < 0.0005;
    let verdict = match (unchanged, ours < 0.0) {
        (true, _) => "ours: no change",
        (false, true) => "same sign",
        (false, false) => "**opposite sign**",
    };
    let line = format!("| min reprojection | R0 → R1 | -0.002 | {ours:+.3} | {verdict} |");
    assert!(first.contains(&line), "{line} in {first}");
    let (count, decided) = (usize::from(!unchanged && ours < 0.0), usize::from(!unchanged));
    assert!(first.contains(&format!("in {count} of the {decided} comparisons")), "{first}");
    assert!(first.contains("| auto-mask | R1 → R2 | -0.002 |  | not run |"), "{first}");
    assert!(first.contains("| auto-mask | S1 → S2 | -0.004 |  | a row diverged |"), "{first}");
    assert!(first.contains("| S1-2steps-seed2021 | "), "the warm-up is listed: {first}");
    assert!(runs.path().join("docs/scale_ratios_smoke.png").is_file());
    let again = report(&args).unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first, "a second report changes nothing");
    assert!(
        again.records.iter().any(|c| matches!(c, RecordChange::Same(_))),
        "{:?}",
        again.records
    );

    // The records alone make the report: a fresh clone has no runs/.
    let no_runs = tempfile::tempdir().unwrap();
    let from_records = ReportOptions { runs: Some(no_runs.path().to_path_buf()), ..args.clone() };
    assert!(report(&from_records).unwrap().records.is_empty());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first, "the records give the same section");

    // A record of other results (here: altered weights) is replaced by the run, and said so.
    let checksums = record("R0").join("checksums.json");
    let altered =
        std::fs::read_to_string(&checksums).unwrap().replace(&sums.weights, &"0".repeat(64));
    std::fs::write(&checksums, altered).unwrap();
    let replaced = report(&args).unwrap();
    let line =
        replaced.records.iter().map(ToString::to_string).find(|c| c.contains("replacing")).unwrap();
    assert!(line.contains(&format!("{} -> {}", "0".repeat(64), sums.weights)), "{line}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first);

    // A record computed on another kind of CPU is not replaced by this machine's run (the
    // seed's other records started from its warm-ups on that kind): named and left as it is,
    // a row's record and a warm-up's alike.
    let (other, cpu) = ("x86_64: another kind", sums.cpu.clone());
    for id in ["R0", "warmup/S1-2steps-seed2021"] {
        let checksums = record(id).join("checksums.json");
        let text = std::fs::read_to_string(&checksums).unwrap();
        std::fs::write(&checksums, text.replace(&cpu, other)).unwrap();
    }
    let kept = report(&args).unwrap();
    for id in ["R0", "warmup/S1-2steps-seed2021"] {
        let run = runs.path().join("smoke").join(id);
        let change = RecordChange::OtherCpu(run, record(id), other.into(), cpu.clone());
        assert!(kept.records.contains(&change), "{id}: {:?}", kept.records);
        let text = std::fs::read_to_string(record(id).join("checksums.json")).unwrap();
        assert!(text.contains(other) && !text.contains(&cpu), "{id}'s record is left: {text}");
    }
    let line = kept.records.iter().map(ToString::to_string).find(|c| c.contains(other)).unwrap();
    assert!(line.starts_with("not recorded: ") && line.contains("remove the record"), "{line}");
}

#[test]
fn table_3s_resnet_18_is_recorded_once_as_m3s_run_and_shown_from_its_record() {
    let runs = tempfile::tempdir().unwrap();
    let options = crate::train::options(runs.path(), Checkpoints::Off);
    let resolve = |id: &str| {
        TrainConfig::resolve(&crate::train::row(id), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap()
    };
    let sums = crate::train::finished(&resolve("ResNet-18"), &options);
    assert!(runs.path().join("smoke/M3/checksums.json").is_file(), "trained as M3's run");
    // A ResNet-18 run folder of the code before the rows shared a run: not recorded, named.
    let mut old = resolve("M3");
    old.row = "ResNet-18".to_string();
    let old_dir = runs.path().join("smoke/ResNet-18");
    std::fs::create_dir_all(&old_dir).unwrap();
    for file in ["metrics.json", "checksums.json"] {
        std::fs::copy(runs.path().join("smoke/M3").join(file), old_dir.join(file)).unwrap();
    }
    std::fs::write(old_dir.join("config.json"), serde_json::to_vec_pretty(&old).unwrap()).unwrap();
    let results = tempfile::tempdir().unwrap();
    let changes =
        monodepth_repro::results::records::record_runs(runs.path(), results.path(), "smoke")
            .unwrap();
    assert_eq!(
        changes,
        [
            RecordChange::New(results.path().join("smoke/M3")),
            RecordChange::SharedRun(old_dir.clone(), "ResNet-18".into(), "M3".into()),
        ]
    );
    let rows = monodepth_repro::results::rows::collect(results.path(), "smoke").unwrap();
    let run_of = |id: &str| {
        let row = rows.iter().find(|r| r.row.id == id).unwrap();
        assert!(!row.stale, "{id}");
        row.run.as_ref().map(|(_, checksums, _)| checksums.clone())
    };
    assert_eq!(run_of("M3").as_ref(), Some(&sums));
    assert_eq!(run_of("ResNet-18").as_ref(), Some(&sums), "Table 3's line is M3's record");
    // Its diagnostics are M3's, under its own id (the verdicts look rows up by id).
    let diagnostics =
        monodepth_repro::results::truth::collect_diagnostics(results.path(), "smoke", &rows)
            .unwrap();
    let of = |id: &str| {
        diagnostics
            .iter()
            .find(|d| d.row == id)
            .map(|d| serde_json::to_string(&d.saturation).unwrap())
    };
    assert!(of("ResNet-18").is_some());
    assert_eq!(of("ResNet-18"), of("M3"));
}
