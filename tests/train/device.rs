//! `--device`: a GPU backend is a choice of the run's plan, kept in its own folder, and a
//! build without that backend refuses it before anything is rendered or trained.

use std::path::Path;
use std::process::Command;

use monodepth_repro::backend::ComputeDevice;
use monodepth_repro::conformance::backends;
use monodepth_repro::conformance::compare::CaseReport;
use monodepth_repro::train::choices::RunChoices;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::warmup_config::{warmup_config, warmup_dir};
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn m3(device: ComputeDevice) -> TrainConfig {
    let config = TrainConfig::resolve(&super::row("M3"), TrainProfile::Mini, DEFAULT_RUN_SEED);
    RunChoices { device, ..RunChoices::default() }.apply(config.unwrap()).unwrap()
}

#[test]
fn a_gpu_device_enters_the_config_its_group_and_its_warm_up_folder() {
    let cpu = m3(ComputeDevice::Cpu);
    let cuda = m3(ComputeDevice::Cuda);
    assert_eq!(cpu.run_group(), "mini");
    assert_eq!(cuda.run_group(), "mini-cuda");
    let oracle =
        cuda.clone().with_signal(monodepth_repro::train::config::TrainingSignal::SupervisedDepth);
    assert_eq!(oracle.run_group(), "mini-cuda-supervised");
    // config.json names a GPU device and reads back; a CPU run's file has no device field,
    // so every record made before devices could be chosen stays current.
    let json = serde_json::to_value(&cuda).unwrap();
    assert_eq!(json["device"], "cuda");
    assert_eq!(serde_json::from_value::<TrainConfig>(json).unwrap(), cuda);
    assert!(serde_json::to_value(&cpu).unwrap().get("device").is_none());
    assert_eq!(RunChoices::of(&cuda).apply(m3(ComputeDevice::Cpu)).unwrap(), cuda);
    // The warm-up trains on the row's device, in its own folder.
    let warmup = warmup_config(&cuda).unwrap().expect("mini rows warm up");
    assert_eq!(warmup.device, ComputeDevice::Cuda);
    let dir = warmup_dir(Path::new("runs"), &warmup);
    assert!(dir.to_string_lossy().ends_with("-seed2021-cuda"), "{}", dir.display());
    let cpu_warmup = warmup_config(&cpu).unwrap().unwrap();
    assert!(warmup_dir(Path::new("runs"), &cpu_warmup).to_string_lossy().ends_with("-seed2021"));
}

fn binary() -> &'static Path {
    Path::new(env!("CARGO_BIN_EXE_monodepth-repro"))
}

#[test]
fn the_plan_repeats_the_device_in_every_job() {
    let dir = tempfile::tempdir().unwrap();
    let output = Command::new(binary())
        .current_dir(dir.path())
        .args(["reproduce", "--plan", "M3", "--profile", "full", "--device", "wgpu"])
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert_eq!(
        String::from_utf8(output.stdout).unwrap(),
        "monodepth-repro reproduce M3 --profile full --device wgpu --resume\n"
    );
}

#[cfg(not(feature = "cuda"))]
#[test]
fn a_backend_this_build_lacks_is_refused_before_anything_is_rendered() {
    let dir = tempfile::tempdir().unwrap();
    let output = Command::new(binary())
        .current_dir(dir.path())
        .args(["reproduce", "S2", "--profile", "smoke", "--device", "cuda"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "bad input: {stderr}");
    assert!(stderr.contains("--device cuda") && stderr.contains("--features cuda"), "{stderr}");
    assert!(stderr.contains("cpu"), "the backends this build has are listed: {stderr}");
    assert!(!dir.path().join("data").exists() && !dir.path().join("runs").exists());
}

#[test]
fn the_goldens_summary_has_a_column_per_backend_and_fails_a_backend_that_did_not_run() {
    let case = |id: &str, problems: Vec<String>| CaseReport {
        id: id.to_string(),
        function: "ssim".to_string(),
        max_abs: 0.0,
        max_rel: 0.0,
        worst: 0.0,
        problems,
    };
    let flex = vec![case("ssim/1", vec![]), case("ssim/2", vec![])];
    let half = vec![case("ssim/1", vec![]), case("ssim/2", vec!["off by 1".to_string()])];
    let ran: Vec<backends::BackendOutcome> =
        vec![("flex", Ok(flex.as_slice())), ("ndarray", Ok(flex.as_slice()))];
    let table = backends::render(&ran);
    assert!(table.lines().next().unwrap().contains("flex") && table.contains("ndarray"));
    assert!(table.contains("2/2") && !table.contains("FAIL"), "{table}");
    assert!(backends::all_passed(&ran));
    let failed: Vec<backends::BackendOutcome> =
        vec![("flex", Ok(flex.as_slice())), ("wgpu", Ok(half.as_slice()))];
    assert!(backends::render(&failed).contains("FAIL 1/2"));
    assert!(!backends::all_passed(&failed));
    let absent: Vec<backends::BackendOutcome> =
        vec![("flex", Ok(flex.as_slice())), ("cuda", Err("no CUDA device found"))];
    let table = backends::render(&absent);
    assert!(table.contains("not run") && table.contains("cuda: not run: no CUDA device found"));
    assert!(!backends::all_passed(&absent), "a backend that did not run has not passed");
}
