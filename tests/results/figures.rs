//! The report's figures are drawn from the records alone: the same records give the same
//! bytes, other records other bytes, and each is a PNG of the size its layout gives.

use monodepth_repro::plots::forest::ForestRow;
use monodepth_repro::plots::{ablations, forest, loss_curves};
use monodepth_repro::results::report::ReportOptions;
use monodepth_repro::results::report::report;
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::run::Checkpoints;
use monodepth_repro::train::{LearningCurve, RunOptions, TrainConfig, TrainProfile};

fn dimensions(png: &[u8]) -> (u32, u32) {
    let image = image::load_from_memory(png).expect("a PNG");
    (image.width(), image.height())
}

fn axes() -> loss_curves::Axes {
    loss_curves::Axes { y: "loss".to_string(), mark: None }
}

#[test]
fn a_marked_step_is_drawn_only_where_a_curve_reaches_it() {
    let curves = vec![("A".to_string(), vec![(0, 0.3), (10, 0.2), (20, 0.25)])];
    let mark = |step: u64| loss_curves::Axes {
        y: "abs_rel".to_string(),
        mark: Some((step, "budget".to_string())),
    };
    let plain = loss_curves::figure(&curves, "t", &axes()).unwrap().unwrap();
    let marked = loss_curves::figure(&curves, "t", &mark(10)).unwrap().unwrap();
    let beyond = loss_curves::figure(&curves, "t", &mark(30)).unwrap().unwrap();
    assert_ne!(plain, marked, "a step the curve reaches is marked");
    let unmarked = loss_curves::figure(
        &curves,
        "t",
        &loss_curves::Axes { y: "abs_rel".to_string(), mark: None },
    )
    .unwrap()
    .unwrap();
    assert_eq!(beyond, unmarked, "a step beyond the curve is not drawn");
}

#[test]
fn a_loss_curve_figure_is_the_same_bytes_for_the_same_curves_and_changes_with_them() {
    let curves =
        vec![("A".to_string(), vec![(0, 0.3), (1, 0.2), (2, 0.25)]), ("B".to_string(), Vec::new())];
    let first = loss_curves::figure(&curves, "t", &axes()).unwrap().unwrap();
    assert_eq!(first, loss_curves::figure(&curves, "t", &axes()).unwrap().unwrap());
    assert_eq!(dimensions(&first), (1040, 380), "two large panels of 520x340 and a title");
    let three = [curves.clone(), vec![("C".to_string(), vec![(0, 0.1)])]].concat();
    let table = loss_curves::figure(&three, "t", &axes()).unwrap().unwrap();
    assert_eq!(dimensions(&table), (1200, 190), "a table's rows: 6 panels of 200x150 to a row");
    let one = loss_curves::figure(&curves[..1], "t", &axes()).unwrap().unwrap();
    assert_eq!(dimensions(&one), (1000, 380), "one panel as wide as the title needs");
    let mut other = curves.clone();
    other[0].1[1].1 = 0.1;
    assert_ne!(first, loss_curves::figure(&other, "t", &axes()).unwrap().unwrap());
    let none = vec![("A".to_string(), Vec::new())];
    assert!(loss_curves::figure(&none, "t", &axes()).unwrap().is_none(), "no curve: no figure");
}

#[test]
fn an_ablation_figure_is_the_same_bytes_for_the_same_differences() {
    let differences =
        vec![("x: A → B".to_string(), -0.01, Some(0.02)), ("y: B → C".to_string(), 0.003, None)];
    let first = ablations::figure(&differences, "t").unwrap().unwrap();
    assert_eq!(first, ablations::figure(&differences, "t").unwrap().unwrap());
    assert_eq!(dimensions(&first), (1000, 130 + (2 + 3) * 18), "two rows and three for the legend");
    let unrun = vec![("y: B → C".to_string(), 0.003, None)];
    assert!(ablations::figure(&unrun, "t").unwrap().is_none(), "nothing of ours: no figure");
}

#[test]
fn a_forest_plot_needs_an_interval_and_is_the_same_bytes_for_the_same_outcomes() {
    let row = |label: &str, seeds, mean, interval, verdict: &str| ForestRow {
        label: label.to_string(),
        paper: -0.004,
        seeds,
        mean,
        interval,
        verdict: verdict.to_string(),
    };
    let rows = vec![
        row("x: A -> B", 3, Some(-0.012), Some((-0.02, -0.004)), "agrees"),
        row("y: B -> C", 1, Some(0.01), None, "unresolved"),
        row("z: C -> D", 0, None, None, "not run"),
    ];
    let first = forest::figure(&rows, 0.005, "t").unwrap().expect("one interval: a figure");
    assert_eq!(first, forest::figure(&rows, 0.005, "t").unwrap().unwrap());
    assert_eq!(
        dimensions(&first),
        (1100, 150 + (3 + 4) * 22),
        "three rows and four for the legend"
    );
    let mut wider = rows.clone();
    wider[0].interval = Some((-0.03, 0.001));
    assert_ne!(first, forest::figure(&wider, 0.005, "t").unwrap().unwrap());
    let points_only = vec![rows[1].clone(), rows[2].clone()];
    assert!(forest::figure(&points_only, 0.005, "t").unwrap().is_none(), "no interval: no plot");
}

#[test]
fn report_draws_byte_identical_figures_from_the_records_alone() {
    let runs = tempfile::tempdir().unwrap();
    let options = crate::train::options(runs.path(), Checkpoints::Off);
    for id in ["R0", "R1"] {
        let config =
            TrainConfig::resolve(&crate::train::row(id), TrainProfile::Smoke, DEFAULT_RUN_SEED)
                .unwrap();
        // R1 records a learning curve too.
        let curve = if id == "R1" { LearningCurve::Every(1) } else { LearningCurve::Off };
        crate::train::finished(&config, &RunOptions { curve, ..options.clone() });
    }
    let results = tempfile::tempdir().unwrap();
    let args = |name: &str, runs_dir: Option<std::path::PathBuf>| ReportOptions {
        profile: TrainProfile::Smoke,
        runs: runs_dir,
        results: results.path().to_path_buf(),
        steps: None,
        seed: DEFAULT_RUN_SEED,
        out: results.path().join(format!("{name}.md")),
        figures: results.path().join(name),
        force: false,
        device: monodepth_repro::backend::ComputeDevice::Cpu,
    };
    let first = report(&args("first", Some(runs.path().to_path_buf()))).unwrap();
    let names: Vec<String> = first
        .figures
        .iter()
        .map(|f| std::path::Path::new(&f.path).file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "scale_ratios_smoke.png",
            "loss_curves_smoke_table2.png",
            "ablations_smoke.png",
            "learning_curves_smoke.png"
        ],
        "Table 3 has no finished row here, so no loss-curve figure of its own"
    );
    // From the records alone (an empty runs folder): the same bytes.
    let no_runs = tempfile::tempdir().unwrap();
    let second = report(&args("second", Some(no_runs.path().to_path_buf()))).unwrap();
    assert_eq!(second.figures.len(), first.figures.len());
    for (a, b) in first.figures.iter().zip(&second.figures) {
        assert_eq!(std::fs::read(&a.path).unwrap(), std::fs::read(&b.path).unwrap(), "{}", a.path);
    }
    let section = std::fs::read_to_string(results.path().join("first.md")).unwrap();
    for figure in &first.figures {
        // first.md lies beside the folder first/, so the link is relative to it.
        assert!(figure.link.starts_with("first/"), "{}", figure.link);
        assert!(section.contains(&format!("]({})", figure.link)), "{} is linked", figure.link);
    }
    // The reference points, the depth against the bounds (both rows are plain disparity
    // clamped to [1, 100]) and R1's curve (points at steps 0, 1, 2) are in the section.
    assert!(section.contains("| layout prior (per-pixel mean of the training ground truth) |"));
    assert!(
        section.contains("No supervised oracle of this configuration is recorded yet"),
        "{section}"
    );
    assert!(section.contains("| R0 | 1 | 100 |"), "{section}");
    for step in 0..=2 {
        assert!(section.contains(&format!("| R1 | {step} |")), "curve point {step}: {section}");
    }
    assert!(!section.contains("| R0 | 0 |"), "R0 has no curve: {section}");
    assert!(
        section.contains("| row | moving | static | at depth edges | elsewhere |"),
        "{section}"
    );
}
