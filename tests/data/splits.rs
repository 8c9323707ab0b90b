//! Split files: format, disjoint drives, static frames, first and last frames.

use std::collections::{BTreeMap, BTreeSet};

use monodepth_repro::data::layout::split_path;
use monodepth_repro::data::profile::{DEFAULT_SEED, Profile};
use monodepth_repro::data::scene::build_scene;
use monodepth_repro::data::spec::Split;
use monodepth_repro::data::splits::{
    STATIC_DISPLACEMENT_M, build_splits, format_split, parse_split, read_split,
};

use super::smoke;

#[test]
fn splits_are_disjoint_skip_ends_and_drop_static_training_frames() {
    let spec = Profile::Smoke.spec(DEFAULT_SEED, None).unwrap();
    let splits = build_splits(&spec);
    let mut owner: BTreeMap<String, Split> = BTreeMap::new();
    let mut dropped_static = 0;
    for (split, entries) in &splits {
        assert!(!entries.is_empty(), "{split:?} is empty");
        for e in entries {
            assert_eq!(
                *owner.entry(e.folder.clone()).or_insert(*split),
                *split,
                "{} in two splits",
                e.folder
            );
            let seq = spec.sequences.iter().find(|s| s.folder() == e.folder).unwrap();
            assert!(
                e.frame >= 1 && e.frame + 1 < seq.frames,
                "target {} has both neighbours",
                e.frame
            );
        }
        if *split == Split::Train {
            for seq in spec.sequences.iter().filter(|s| s.split == Split::Train) {
                let scene = build_scene(spec.seed, seq);
                let kept: BTreeSet<u32> =
                    entries.iter().filter(|e| e.folder == seq.folder()).map(|e| e.frame).collect();
                for f in 1..seq.frames - 1 {
                    let c = |f: u32| scene.camera.pose(f).translation;
                    let moving = (c(f) - c(f - 1)).length() >= STATIC_DISPLACEMENT_M
                        && (c(f + 1) - c(f)).length() >= STATIC_DISPLACEMENT_M;
                    assert_eq!(kept.contains(&f), moving, "{} frame {f}", seq.folder());
                    dropped_static += usize::from(!moving);
                }
            }
        }
    }
    assert!(dropped_static >= 2, "the smoke profile has a static stretch in training");
}

#[test]
fn split_files_on_disk_parse_back() {
    let root = &smoke().root;
    for (split, entries) in build_splits(&Profile::Smoke.spec(DEFAULT_SEED, None).unwrap()) {
        let path = split_path(root, split.name());
        let read = read_split(&path).unwrap();
        assert_eq!(read.len(), entries.len());
        for (a, b) in read.iter().zip(&entries) {
            assert_eq!((&a.folder, a.frame, a.side), (&b.folder, b.frame, b.side));
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, format_split(&entries));
        assert!(text.lines().all(|l| l.ends_with(" l")));
    }
    let bad =
        parse_split(std::path::Path::new("x.txt"), "a 1 l\nb one l\n").unwrap_err().to_string();
    assert!(bad.contains("x.txt") && bad.contains("line 2"), "{bad}");
}

#[test]
fn mini_profile_has_the_promised_sizes() {
    let spec = Profile::Mini.spec(DEFAULT_SEED, None).unwrap();
    assert_eq!((spec.width, spec.height, spec.gt_width(), spec.gt_height()), (224, 64, 448, 128));
    let sizes: BTreeMap<Split, usize> =
        build_splits(&spec).into_iter().map(|(s, e)| (s, e.len())).collect();
    assert!((1900..2300).contains(&sizes[&Split::Train]), "{sizes:?}");
    assert!(sizes[&Split::Test] >= 100, "{sizes:?}");
    assert!(sizes[&Split::Val] >= 100, "{sizes:?}");
    assert!(Profile::Mini.spec(1, Some((100, 64))).is_err());
}

#[test]
fn split_argument_accepts_our_folder_monodepth2_splits_and_three_files() {
    use monodepth_repro::data::split_files::SplitFiles;
    let dir = tempfile::tempdir().unwrap();
    let touch = |rel: &str| {
        let path = dir.path().join(rel);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, "").unwrap();
        path
    };
    // monodepth2's splits/ folder: eigen_zhou for training and validation, eigen for the test.
    let (train, val) =
        (touch("splits/eigen_zhou/train_files.txt"), touch("splits/eigen_zhou/val_files.txt"));
    let test = touch("splits/eigen/test_files.txt");
    let expected = SplitFiles { train: train.clone(), val: val.clone(), test: test.clone() };
    let arg = |rel: &str| dir.path().join(rel).display().to_string();
    assert_eq!(SplitFiles::from_arg(&arg("splits")).unwrap(), expected);
    // Its eigen_zhou folder alone: the test list from the sibling eigen/.
    assert_eq!(SplitFiles::from_arg(&arg("splits/eigen_zhou")).unwrap(), expected);
    // Our layout: all three in one folder.
    let ours = SplitFiles::of_root(&dir.path().join("root"));
    touch("root/splits/train_files.txt");
    assert_eq!(SplitFiles::from_arg(&arg("root/splits")).unwrap(), ours);
    assert_eq!(ours.test, split_path(&dir.path().join("root"), "test"));
    // Three files.
    let files = format!("{},{},{}", train.display(), val.display(), test.display());
    assert_eq!(SplitFiles::from_arg(&files).unwrap(), expected);
    // Neither: the error names the folder and what was looked for.
    let error = SplitFiles::from_arg(&arg("nowhere")).unwrap_err().to_string();
    assert!(error.contains("nowhere") && error.contains("eigen_zhou/train_files.txt"), "{error}");
    let error = SplitFiles::from_arg("a,b").unwrap_err().to_string();
    assert!(error.contains("TRAIN,VAL,TEST") && error.contains("2 comma-separated"), "{error}");
}
