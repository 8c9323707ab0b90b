//! The reference points (issue 17, item 1): the oracles train on the synthetic truth into
//! their own groups, and the gap a row closes is computed as documented.

use burn::tensor::{Tensor, TensorData};
use monodepth_repro::backend::default_device;
use monodepth_repro::record::RunGroup;
use monodepth_repro::record::{Expected, RunDir};
use monodepth_repro::results::rows::collect;
use monodepth_repro::results::truth::{
    borrowed_oracle_groups, collect_oracles, gap_closed, render_references,
    with_borrowed_exact_poses,
};
use monodepth_repro::train::config::{DEFAULT_RUN_SEED, TrainingSignal};
use monodepth_repro::train::oracle::SKY_DEPTH_M;
use monodepth_repro::train::run::{Checkpoints, run_dir};
use monodepth_repro::train::supervision::{SUPERVISED_TERM, supervised_depth_loss};
use monodepth_repro::train::{TrainConfig, TrainProfile};

fn s2(signal: TrainingSignal) -> TrainConfig {
    TrainConfig::resolve(&super::row("S2"), TrainProfile::Smoke, DEFAULT_RUN_SEED)
        .unwrap()
        .with_signal(signal)
}

#[test]
fn the_oracles_train_on_the_synthetic_truth_into_their_own_groups() {
    let runs = tempfile::tempdir().unwrap();
    let options = super::options(runs.path(), Checkpoints::Off);
    let paper = super::finished(&s2(TrainingSignal::SelfSupervised), &options);
    for (signal, group) in [
        (TrainingSignal::ExactPoses, "smoke-exact-poses"),
        (TrainingSignal::SupervisedDepth, "smoke-supervised"),
    ] {
        let config = s2(signal);
        let dir = run_dir(runs.path(), &config);
        assert_eq!(dir, runs.path().join(group).join("S2"));
        let oracle = super::finished(&config, &options);
        assert_ne!(oracle.weights, paper.weights, "{group}: the oracle trains other weights");
        let stored = std::fs::read_to_string(dir.join("config.json")).unwrap();
        let name = serde_json::to_string(&signal).unwrap();
        assert!(stored.contains(&format!("\"signal\": {name}")), "{group}: {stored}");
        assert!(
            RunDir::new(&dir).holds(Expected::Resolved).unwrap(),
            "{group}: its config is this code's"
        );
        let header = std::fs::read_to_string(dir.join("loss.csv")).unwrap();
        let header = header.lines().next().unwrap().to_string();
        match signal {
            TrainingSignal::SupervisedDepth => {
                assert_eq!(header, format!("step,learning_rate,total,{SUPERVISED_TERM}"))
            }
            _ => assert!(header.contains("photometric"), "{group}: {header}"),
        }
    }
    // The paper's rows keep their config.json as before the oracles: no `signal` field.
    let paper_config = std::fs::read_to_string(
        run_dir(runs.path(), &s2(TrainingSignal::SelfSupervised)).join("config.json"),
    )
    .unwrap();
    assert!(!paper_config.contains("signal"), "{paper_config}");
    // Both oracles are references of this configuration; the same folders read as records.
    let oracles = collect_oracles(runs.path(), "smoke").unwrap();
    assert_eq!(oracles.len(), 2);
    assert!(oracles.iter().all(|o| !o.stale), "{oracles:?}");
    let rows = collect(runs.path(), "smoke").unwrap();
    let section = render_references(&rows, &[], &oracles);
    assert!(section.contains("| supervised oracle (S2, 2 steps) |"), "{section}");
    assert!(section.contains("Share of the gap"), "{section}");
    borrowed_exact_poses_are_labelled_with_their_seed(&rows, &oracles);
    // A supervised oracle of an older configuration is listed as stale and is no reference.
    let config_path = runs.path().join("smoke-supervised/S2/config.json");
    let stored = std::fs::read_to_string(&config_path).unwrap();
    let older = stored.replacen("\"ssim_weight\": 0.85", "\"ssim_weight\": 0.8", 1);
    assert_ne!(older, stored, "the stored configuration names its SSIM weight");
    std::fs::write(&config_path, older).unwrap();
    let oracles = collect_oracles(runs.path(), "smoke").unwrap();
    let stale: Vec<bool> = oracles.iter().map(|o| o.stale).collect();
    assert_eq!(stale, [false, true], "exact-pose current, supervised stale");
    let section = render_references(&rows, &[], &oracles);
    assert!(
        section.contains(
            "| supervised oracle (S2): stale, run with an older configuration, not shown | | |"
        ),
        "{section}"
    );
    assert!(section.contains("No supervised oracle of this configuration"), "{section}");
    assert!(!section.contains("Share of the gap"), "{section}");
}

/// A section without an exact-pose oracle of its own shows another seed's, named by its seed;
/// one with its own borrows nothing, and supervised or stale oracles are never borrowed.
fn borrowed_exact_poses_are_labelled_with_their_seed(
    rows: &[monodepth_repro::results::rows::RowResult],
    oracles: &[monodepth_repro::results::truth::OracleRun],
) {
    let of = |signal| oracles.iter().find(|o| o.signal == signal).unwrap().clone();
    let (exact, supervised) = (of(TrainingSignal::ExactPoses), of(TrainingSignal::SupervisedDepth));
    let mut other_exact = exact.clone();
    other_exact.metrics.seed = 2024;
    let mut other_supervised = supervised.clone();
    other_supervised.metrics.seed = 2024;
    let mut other_stale = other_exact.clone();
    other_stale.metrics.seed = 2025;
    other_stale.stale = true;
    let others = vec![other_supervised, other_exact.clone(), other_stale];
    let own = vec![exact.clone(), supervised.clone()];
    assert_eq!(with_borrowed_exact_poses(own.clone(), others.clone()), own, "it has its own");
    let merged = with_borrowed_exact_poses(vec![supervised.clone()], others);
    assert_eq!(merged, vec![supervised, other_exact], "only the current exact-pose oracle");
    // The borrowed oracle's record folder (its warm-up's table names it as a starter).
    let group_of = |seed| RunGroup::of(TrainProfile::Smoke, None, seed);
    assert_eq!(
        borrowed_oracle_groups(&merged, DEFAULT_RUN_SEED, group_of),
        ["smoke-seed2024-exact-poses"]
    );
    assert!(borrowed_oracle_groups(oracles, DEFAULT_RUN_SEED, group_of).is_empty(), "own only");
    let section = render_references(rows, &[], &merged);
    assert!(
        section.contains("| exact-pose oracle (S2, 2 steps, run seed 2024: not this section's) |"),
        "{section}"
    );
    assert!(
        section.contains(&format!(
            "The exact-pose oracle of run seed 2024 stands in for this section's own (run seed {DEFAULT_RUN_SEED})"
        )),
        "{section}"
    );
    assert!(section.contains("| supervised oracle (S2, 2 steps) |"), "{section}");
    assert!(!render_references(rows, &[], oracles).contains("stands in"), "own seed only");
}

#[test]
fn the_supervised_loss_is_the_mean_log_error_over_pixels_with_a_surface() {
    let device = default_device();
    let map =
        |v: [f32; 4]| Tensor::<4>::from_data(TensorData::new(v.to_vec(), [1, 1, 2, 2]), &device);
    let e = std::f32::consts::E;
    // Pixel 1 is off by a factor e (log error 1); pixel 2 is sky and does not count.
    let truth = map([1.0, e, SKY_DEPTH_M, 2.0]);
    let depth = map([1.0, 1.0, 1.0, 2.0]);
    let loss =
        supervised_depth_loss(std::slice::from_ref(&depth), truth.clone()).into_scalar::<f32>();
    assert!((loss - 1.0 / 3.0).abs() < 1e-6, "{loss}");
    // A second, exact scale halves the mean over scales.
    let loss = supervised_depth_loss(&[depth, truth.clone()], truth).into_scalar::<f32>();
    assert!((loss - 1.0 / 6.0).abs() < 1e-6, "{loss}");
}

#[test]
fn the_gap_closed_runs_from_the_constant_baseline_to_the_oracle() {
    // Values exact in binary, so the shares are exact too.
    assert_eq!(gap_closed(0.75, 0.5, 0.25), Some(0.5));
    assert_eq!(gap_closed(0.75, 0.75, 0.25), Some(0.0));
    assert_eq!(gap_closed(0.75, 1.0, 0.25), Some(-0.5), "a row worse than the constant");
    assert_eq!(gap_closed(0.75, 0.5, 0.75), None, "an oracle no better than the constant");
}
