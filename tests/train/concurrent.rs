//! Two `reproduce` processes on disjoint rows (the way to use both cores) share what they
//! both need: the dataset is generated once, by whichever comes first.

use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::data::prepare_data;
use monodepth_repro::train::{TrainConfig, TrainProfile};

#[test]
fn two_runs_that_need_the_same_missing_dataset_share_one_generation() {
    let root = tempfile::tempdir().unwrap();
    let data = root.path().join("smoke-64x64-seed2021");
    let config =
        TrainConfig::resolve(&super::row("R0"), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    let prepared: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> =
            (0..2).map(|_| scope.spawn(|| prepare_data(&config, Some(&data), false))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for result in prepared {
        assert_eq!(result.unwrap(), data, "both see the one complete, verified dataset");
    }
}
