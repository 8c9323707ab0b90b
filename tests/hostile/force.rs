//! `--force` as a transaction: the new run trains beside the old one and replaces it only
//! when it has ended, so a forced run refused or failing for any reason leaves the finished
//! run exactly as it was (on ac17b3b the finished run was removed first, leaving only
//! `config.json`).

use crate::hostile::{assert_exit, files_with_bytes, text};
use crate::train::kitti_recipe::{DRIVE, reproduce, reproduce_with, tree};

#[test]
fn a_forced_run_refused_on_a_bad_frame_or_float16_weights_keeps_the_finished_run() {
    let tree = tree();
    assert_exit(&reproduce(&tree, &tree.weights, "jpg"), 0);
    let group = tree.runs.join("full-1steps-128x64-b2-pretrained");
    let before = files_with_bytes(&group);
    assert!(before.iter().any(|(p, _)| p.ends_with("M3/checksums.json")));

    let frame = tree.root.join(DRIVE).join("image_02/data/0000000003.jpg");
    let original = std::fs::read(&frame).unwrap();
    std::fs::write(&frame, &original[..original.len() / 3]).unwrap();
    let output = reproduce_with(&tree, &tree.weights, "jpg", &["--force"]);
    assert_exit(&output, 2);
    assert!(text(&output).contains("cut short"), "{}", text(&output));
    assert_eq!(files_with_bytes(&group), before, "the refused --force changed the finished run");
    std::fs::write(&frame, original).unwrap();

    let half = tree.root.with_file_name("half.safetensors");
    let entries = crate::common::state_dict::torchvision_keys(
        monodepth_repro::nn::resnet::BlockKind::Basic,
        [2, 2, 2, 2],
        64,
    );
    crate::common::state_dict::write_float16_safetensors(&half, &entries);
    // The weights are a choice of the run (its group names "pretrained"); the same file
    // path holding float16 tensors is what a user who re-exported it would pass.
    let kept = tree.weights.with_extension("kept");
    std::fs::rename(&tree.weights, &kept).unwrap();
    std::fs::copy(&half, &tree.weights).unwrap();
    let output = reproduce_with(&tree, &tree.weights, "jpg", &["--force"]);
    assert_exit(&output, 2);
    assert!(text(&output).contains("expected float32"), "{}", text(&output));
    assert_eq!(files_with_bytes(&group), before, "the refused --force changed the finished run");
    std::fs::rename(&kept, &tree.weights).unwrap();
}

#[test]
fn a_forced_run_that_finishes_replaces_the_old_one_and_leaves_no_hidden_folder() {
    let tree = tree();
    assert_exit(&reproduce(&tree, &tree.weights, "jpg"), 0);
    let group = tree.runs.join("full-1steps-128x64-b2-pretrained");
    let checksums = std::fs::read(group.join("M3/checksums.json")).unwrap();
    let output = reproduce_with(&tree, &tree.weights, "jpg", &["--force"]);
    assert_exit(&output, 0);
    // Deterministic: the same checksums, trained again into a new folder.
    assert_eq!(std::fs::read(group.join("M3/checksums.json")).unwrap(), checksums);
    let names: Vec<String> = std::fs::read_dir(&group)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| !n.contains("replac")),
        "a hidden folder was left behind: {names:?}"
    );
    assert!(
        text(&output).contains(group.join("M3").to_str().unwrap()),
        "the finished run is reported by its own folder: {}",
        text(&output)
    );
}
