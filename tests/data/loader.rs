//! The loader on the synthetic smoke dataset and on the hand-made KITTI fixture.

use monodepth_repro::backend::default_device;
use monodepth_repro::data::layout::split_path;
use monodepth_repro::data::loader::{
    AugmentMode, FrameSet, GroundTruthSource, ImageFormat, KittiDataset, LoaderOptions,
    epoch_batches, epoch_order,
};
use monodepth_repro::determinism::tensor_checksum;

use super::{fixture, smoke};

fn smoke_train() -> KittiDataset {
    let root = &smoke().root;
    let options = LoaderOptions {
        width: 96,
        height: 32,
        frames: FrameSet::Triplet,
        images: ImageFormat::Png,
    };
    KittiDataset::open(root, &split_path(root, "train"), options).unwrap()
}

#[test]
fn smoke_batches_are_tensors_in_unit_range_and_deterministic() {
    let data = smoke_train();
    assert_eq!(data.len(), smoke().split_sizes[0].1);
    let device = default_device();
    let batches = epoch_batches(1, 0, data.len(), 4);
    assert_eq!(batches.len(), data.len() / 4);
    let a = data.batch(&batches[0], 1, 0, AugmentMode::Train, &device).unwrap();
    let b = data.batch(&batches[0], 1, 0, AugmentMode::Train, &device).unwrap();
    assert_eq!(a.color.len(), 3);
    assert_eq!(a.color[1].dims(), [4, 3, 32, 96]);
    for (x, y) in a.color.iter().chain(&a.color_aug).zip(b.color.iter().chain(&b.color_aug)) {
        assert_eq!(tensor_checksum(x), tensor_checksum(y));
        let v = x.to_data().try_to_vec::<f32>().unwrap();
        assert!(v.iter().all(|p| (0.0..=1.0).contains(p)));
    }
}

#[test]
fn batch_order_is_a_pure_function_of_seed_and_epoch() {
    assert_eq!(epoch_order(3, 1, 50), epoch_order(3, 1, 50));
    assert_ne!(epoch_order(3, 1, 50), epoch_order(3, 2, 50));
    assert_ne!(epoch_order(3, 1, 50), epoch_order(4, 1, 50));
    let mut sorted = epoch_order(3, 1, 50);
    sorted.sort();
    assert_eq!(sorted, (0..50).collect::<Vec<_>>());
}

#[test]
fn augmentation_is_shared_by_frames_and_losses_see_unjittered_colour() {
    let data = smoke_train();
    let (mut flips, mut jitters) = (0, 0);
    for index in 0..data.len() {
        let s = data.sample(index, 9, 2, AugmentMode::Train).unwrap();
        let plain = data.sample(index, 9, 2, AugmentMode::Off).unwrap();
        for k in 0..3 {
            let expected =
                if s.augmentation.flip { plain.color[k].flipped() } else { plain.color[k].clone() };
            assert_eq!(s.color[k], expected, "color is only flipped");
            assert_eq!(s.color_aug[k] != s.color[k], s.augmentation.jitter.is_some());
        }
        flips += usize::from(s.augmentation.flip);
        jitters += usize::from(s.augmentation.jitter.is_some());
    }
    assert!(flips > 0 && flips < data.len(), "flip p = 0.5: {flips}/{}", data.len());
    assert!(jitters > 0 && jitters < data.len());
}

#[test]
fn fixture_loads_resizes_and_gives_velodyne_ground_truth() {
    let root = fixture();
    let options =
        LoaderOptions { width: 12, height: 4, frames: FrameSet::Triplet, images: ImageFormat::Png };
    let data = KittiDataset::open(&root, &root.join("splits/train_files.txt"), options).unwrap();
    assert_eq!(data.len(), 2);
    let s = data.sample(0, 0, 0, AugmentMode::Off).unwrap();
    assert_eq!((s.color[0].width, s.color[0].height), (12, 4));
    // Area filter, factor 2: output (0, 0) of frame t-1 (frame 0) is the mean of input
    // pixels (0..2, 0..2): R = (0 + 10 + 0 + 10) / 4 / 255, G = (0 + 0 + 30 + 30) / 4 / 255.
    assert!((s.color[0].channel(0)[0] - 5.0 / 255.0).abs() < 1e-6);
    assert!((s.color[0].channel(1)[0] - 15.0 / 255.0).abs() < 1e-6);
    // Frame t (1) is 3 brighter in red than frame t-1.
    assert!((s.color[1].channel(0)[0] - 8.0 / 255.0).abs() < 1e-6);
    let gt = data.ground_truth(0, GroundTruthSource::Velodyne).unwrap();
    assert_eq!((gt.width, gt.height, gt.valid_count()), (24, 8, 2));
    let test = KittiDataset::open(
        &root,
        &root.join("splits/test_files.txt"),
        LoaderOptions { width: 24, height: 8, frames: FrameSet::Target, images: ImageFormat::Png },
    )
    .unwrap();
    assert_eq!(test.sample(0, 0, 0, AugmentMode::Off).unwrap().color.len(), 1);
    assert_eq!(test.intrinsics().fx, 0.58 * 24.0);
}

#[test]
fn synthetic_ground_truth_sources_agree() {
    let root = &smoke().root;
    let options =
        LoaderOptions { width: 96, height: 32, frames: FrameSet::Target, images: ImageFormat::Png };
    let test = KittiDataset::open(root, &split_path(root, "test"), options).unwrap();
    let sparse = test.ground_truth(0, GroundTruthSource::DepthPng).unwrap();
    let velo = test.ground_truth(0, GroundTruthSource::Velodyne).unwrap();
    let dense = test.ground_truth(0, GroundTruthSource::DensePng).unwrap();
    assert_eq!((dense.width, dense.height), (192, 64));
    assert_eq!(sparse.valid_count(), velo.valid_count());
    assert!(dense.valid_count() > 10 * sparse.valid_count());
    let (mask, size) = test.moving_mask(0).unwrap();
    assert_eq!(size, (96, 32));
    assert_eq!(mask.len(), 96 * 32);
}
