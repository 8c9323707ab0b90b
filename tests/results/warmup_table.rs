//! The warm-up table of a report section names the records that started from each warm-up,
//! read from the records' own `config.json`.

use std::path::Path;

use monodepth_repro::results::warmups::{
    collect_warmups, render_warmups, warmup_name, with_starters,
};
use monodepth_repro::train::{TrainConfig, TrainProfile};

const SEED: u64 = 2025;

/// What row `id` resolves to on the mini profile, seed 2025, with `steps` steps.
fn resolve(id: &str, steps: u64) -> TrainConfig {
    TrainConfig::resolve(&crate::train::row(id), TrainProfile::Mini, SEED)
        .unwrap()
        .with_steps(steps)
}

/// A record folder `group/id` holding `config`, finished (a checksums file) when `finished`.
fn record(results: &Path, group: &str, id: &str, config: &TrainConfig, finished: bool) {
    let dir = results.join(group).join(id);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("config.json"), serde_json::to_vec_pretty(config).unwrap()).unwrap();
    if finished {
        std::fs::write(dir.join("checksums.json"), "{}").unwrap();
    }
}

/// Copies the committed record of the mini warm-up `name` into `results`.
fn committed_warmup(results: &Path, name: &str) {
    let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/mini/warmup").join(name);
    let to = results.join("mini/warmup").join(name);
    std::fs::create_dir_all(&to).unwrap();
    for file in ["checksums.json", "config.json", "metrics.json"] {
        std::fs::copy(from.join(file), to.join(file)).unwrap();
    }
}

#[test]
fn a_row_names_the_warm_up_folder_it_starts_from() {
    assert_eq!(warmup_name(&resolve("S2", 500)).unwrap().as_deref(), Some("S1-100steps-seed2025"));
    assert_eq!(warmup_name(&resolve("R2", 500)).unwrap().as_deref(), Some("R1-100steps-seed2025"));
    assert_eq!(
        warmup_name(&resolve("ResNet-50", 500)).unwrap().as_deref(),
        Some("S1-resnet-50-100steps-seed2025"),
        "a warm-up with another encoder than its row's names the encoder"
    );
    let smoke = TrainConfig::resolve(&crate::train::row("S2"), TrainProfile::Smoke, SEED).unwrap();
    assert_eq!(warmup_name(&smoke).unwrap(), None, "smoke rows start from no warm-up");
}

#[test]
fn the_warm_up_table_lists_the_finished_current_records_that_started_from_each() {
    let results = tempfile::tempdir().unwrap();
    let results = results.path();
    committed_warmup(results, "S1-100steps-seed2025");
    committed_warmup(results, "S1-100steps-seed2021");
    let group = "mini-500steps-seed2025";
    record(results, group, "S2", &resolve("S2", 500), true);
    record(results, group, "S1", &resolve("S1", 500), true);
    record(results, group, "R2", &resolve("R2", 500), true); // its warm-up has no record here
    record(results, group, "S3", &resolve("S3", 500), false); // unfinished
    // Stale: a learning rate this code does not resolve for S4 (an older configuration).
    let mut older = resolve("S4", 500);
    older.optimizer.learning_rate *= 10.0;
    record(results, group, "S4", &older, true);
    let exact = "mini-500steps-seed2025-exact-poses";
    let groups = [group.to_string(), exact.to_string(), "mini-500steps-seed2025-supervised".into()];

    let warmups = collect_warmups(results, "mini").unwrap();
    let warmups = with_starters(warmups, results, &groups).unwrap();

    let names: Vec<&str> = warmups.iter().map(|w| w.name.as_str()).collect();
    assert_eq!(names, ["S1-100steps-seed2021", "S1-100steps-seed2025"]);
    assert!(warmups[0].started.is_empty(), "no record of seed 2021 here: {:?}", warmups[0].started);
    assert_eq!(warmups[1].started, [(group.to_string(), vec!["S1".to_string(), "S2".to_string()])]);
    let table = render_warmups(&warmups);
    assert!(table.contains("| steps | weights | started |"), "{table}");
    assert!(table.contains("| `mini-500steps-seed2025`: S1, S2 |\n"), "{table}");
    assert!(table.contains("| none here |\n"), "{table}");
    assert_eq!(render_warmups(&[]), "", "no warm-ups, no table");
}
