//! The ground-truth oracle of the diagnostic (docs/notes.md, "Before the warm-up"): with exact poses and
//! depth the photometric term is well below an untrained model's, for a horizontally flipped
//! sample as for an unflipped one (the mirrored truth is right).

use monodepth_repro::backend::autodiff_device;
use monodepth_repro::data::augment::draw_augmentation;
use monodepth_repro::data::layout::split_path;
use monodepth_repro::data::loader::{
    AugmentMode, FrameSet, ImageFormat, KittiDataset, LoaderOptions,
};
use monodepth_repro::train::config::DEFAULT_RUN_SEED;
use monodepth_repro::train::loss::{LossInputs, loss};
use monodepth_repro::train::model::Model;
use monodepth_repro::train::oracle::{GroundTruth, OracleParts};
use monodepth_repro::train::step::{Oracle, StepFrames, forward};
use monodepth_repro::train::{TrainConfig, TrainProfile};

use super::{row, smoke_root};

#[test]
fn exact_poses_and_depth_explain_flipped_and_unflipped_samples() {
    let root = smoke_root();
    let config = TrainConfig::resolve(&row("S2"), TrainProfile::Smoke, DEFAULT_RUN_SEED).unwrap();
    let (width, height) = config.resolution;
    let options =
        LoaderOptions { width, height, frames: FrameSet::Triplet, images: ImageFormat::Png };
    let train = KittiDataset::open(&root, &split_path(&root, "train"), options).unwrap();
    let truth = GroundTruth::open(&root).unwrap();
    let device = autodiff_device();
    let model = Model::new(&config, &device);
    let index = 3;
    let photometric = |flip: bool, oracle: bool| {
        // The first epoch whose augmentation of `index` flips as asked.
        let epoch = (0..64)
            .find(|&e| draw_augmentation(config.seed, e, index as u64).flip == flip)
            .expect("an epoch with that flip");
        let batch = train.batch(&[index], config.seed, epoch, AugmentMode::Train, &device).unwrap();
        let oracle = if oracle {
            truth.oracle(&train, &batch, OracleParts::PosesAndDepth, 1.0, &device).unwrap()
        } else {
            Oracle::default()
        };
        let frames = StepFrames { color: batch.color.clone(), color_aug: batch.color_aug.clone() };
        let outputs = forward(&model, &config.plan, &frames, 0, &oracle).unwrap();
        let inputs = LossInputs::for_step(&config.plan, &frames, config.seed, 0);
        let terms = loss(&config.plan, &outputs, &frames, &inputs, 0).unwrap();
        terms.photometric.into_scalar::<f32>()
    };
    let (plain, flipped) = (photometric(false, true), photometric(true, true));
    let untrained = photometric(false, false);
    let report = format!("oracle {plain} (flipped {flipped}), untrained model {untrained}");
    // Measured (smoke data, 64x64): oracle 0.0372, flipped 0.0374, untrained 0.0667.
    assert!(plain < 0.7 * untrained && flipped < 0.7 * untrained, "{report}");
    // The same triplet mirrored, with the mirrored truth: the same error up to the principal
    // point's half pixel. Mirroring the images but not the truth (checked by breaking it)
    // gives 0.0458, 19% above.
    assert!((plain - flipped).abs() < 0.05 * plain.max(flipped), "{report}");
    println!("{report}");
}
