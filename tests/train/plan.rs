//! `reproduce --plan`: the campaign as independent job lines, run here by two local worker
//! processes that pull lines from the plan (`xargs -P 2`, as a job array would run them on a
//! cluster; `tests/slurm/single_node.sh` runs the same plan as a Slurm array), then merged by
//! `report`.

use std::path::Path;
use std::process::Command;

use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn binary() -> &'static Path {
    Path::new(env!("CARGO_BIN_EXE_monodepth-repro"))
}

fn plan(dir: &Path, args: &[&str]) -> String {
    let output = Command::new(binary()).current_dir(dir).args(args).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn the_plan_has_one_complete_command_per_row_and_seed() {
    let dir = tempfile::tempdir().unwrap();
    let text = plan(
        dir.path(),
        &["reproduce", "--plan", "M3", "S2", "--profile", "mini", "--seeds", "2", "--steps", "7"],
    );
    assert_eq!(
        text,
        "monodepth-repro reproduce M3 --profile mini --steps 7 --resume\n\
         monodepth-repro reproduce S2 --profile mini --steps 7 --resume\n\
         monodepth-repro reproduce M3 --profile mini --seed 2022 --steps 7 --resume\n\
         monodepth-repro reproduce S2 --profile mini --seed 2022 --steps 7 --resume\n"
    );
    let table = plan(dir.path(), &["reproduce", "--plan", "--table", "2", "--seeds", "3"]);
    // 33 rows, 31 runs: M0 and M1 are L1's and L2's runs.
    assert_eq!(table.lines().count(), 31 * 3);
    assert!(!table.contains("reproduce M0 ") && !table.contains("reproduce M1 "), "{table}");
    // Table 3's ResNet-18 is M3's run: no second job for one run folder beside M3, its own
    // job (which trains M3's run) without it.
    let both = plan(dir.path(), &["reproduce", "--plan", "M3", "ResNet-18", "--table", "3"]);
    assert_eq!(both.lines().count(), 10);
    assert!(!both.contains("reproduce ResNet-18 "), "{both}");
    let table3 = plan(dir.path(), &["reproduce", "--plan", "--table", "3"]);
    assert_eq!(table3.lines().count(), 10);
    assert!(table3.starts_with("monodepth-repro reproduce ResNet-18 --profile mini --resume\n"));
    assert!(
        !dir.path().join("runs").exists() && !dir.path().join("data").exists(),
        "a plan trains nothing"
    );
}

#[test]
fn seeds_without_plan_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let output = Command::new(binary())
        .current_dir(dir.path())
        .args(["reproduce", "R0", "--seeds", "2"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("--plan"));
}

#[test]
fn two_local_workers_run_the_plan_and_report_merges_it() {
    let dir = tempfile::tempdir().unwrap();
    let data = super::smoke_root();
    let jobs = plan(
        dir.path(),
        &[
            "reproduce",
            "--plan",
            "R0",
            "S0",
            "--profile",
            "smoke",
            "--seeds",
            "2",
            "--data",
            data.to_str().unwrap(),
        ],
    );
    std::fs::write(dir.path().join("plan.txt"), &jobs).unwrap();
    assert_eq!(jobs.lines().count(), 4);
    // Two workers, each taking the next line when it is free; `monodepth-repro` as printed.
    let path = format!(
        "{}:{}",
        binary().parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let status = Command::new("sh")
        .current_dir(dir.path())
        .env("PATH", path)
        .args(["-c", "xargs -d '\\n' -P 2 -n 1 sh -c < plan.txt"])
        .status()
        .unwrap();
    assert!(status.success());
    let runs = dir.path().join("runs");
    for group in ["smoke", "smoke-seed2022"] {
        for row in ["R0", "S0"] {
            assert!(runs.join(group).join(row).join("checksums.json").is_file(), "{group}/{row}");
        }
    }
    // A job of the plan gives what the library gives for the same row and seed.
    let config = TrainConfig::resolve(&super::row("R0"), TrainProfile::Smoke, 2022).unwrap();
    let direct = super::finished(
        &config,
        &super::options(tempfile::tempdir().unwrap().path(), Checkpoints::Off),
    );
    let planned: monodepth_repro::record::RunChecksums = serde_json::from_slice(
        &std::fs::read(runs.join("smoke-seed2022/R0/checksums.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(planned, direct);
    for seed in ["2021", "2022"] {
        let output = Command::new(binary())
            .current_dir(dir.path())
            .args(["report", "--profile", "smoke", "--seed", seed, "--out", "R.md"])
            .output()
            .unwrap();
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    }
    let section = std::fs::read_to_string(dir.path().join("R.md")).unwrap();
    assert!(section.contains("Runs `smoke`: 2 of 43 rows finished"), "{section}");
    assert!(section.contains("Runs `smoke-seed2022`: 2 of 43 rows finished"), "{section}");
}
