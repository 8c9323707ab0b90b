//! Probes of the photometric loss's pose signal on the synthetic data, with the exact
//! ground-truth depth in place of the depth network (REPRODUCING.md, findings).
//!
//! ```text
//! cargo run --release --example pose_probe -- landscape [DATA]
//! cargo run --release --example pose_probe -- free-pose [DATA] [STEPS] [LR] [plain|auto]
//! ```
//! `DATA` defaults to `data/mini-224x64-seed2021` (made by `reproduce ... --profile mini`).
//!
//! - `landscape`: the min-reprojection loss (SSIM + L1, both sources) summed over 12 training
//!   triplets at the true depth, for the true pose with its forward translation scaled and
//!   with a lateral offset added. Its minimum must be the true pose.
//! - `free-pose`: one pose (6 numbers shared by every sample, the -1 source using its
//!   inverse, as the pose net's output is used) learnt by Adam on the same loss over the
//!   seeded training order, at the true depth scaled by 0.01 (the range of the networks'
//!   outputs). It must find the forward translation (about -0.008 to -0.011 per frame).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use burn::tensor::{Device, Tensor, TensorData};
use monodepth_repro::backend::{autodiff_device, default_device};
use monodepth_repro::data::layout::split_path;
use monodepth_repro::data::loader::{
    AugmentMode, FrameSet, ImageFormat, KittiDataset, LoaderOptions, epoch_batches,
};
use monodepth_repro::data::scene::build_scene;
use monodepth_repro::data::spec::{DatasetSpec, SequenceSpec};
use monodepth_repro::data::truth::frame_truth;
use monodepth_repro::ops::geometry::{
    CornerAlignment, Padding, backproject_depth, bilinear_sample, kitti_intrinsics, project_points,
    transform_points, transformation_from_parameters,
};
use monodepth_repro::ops::masks::{auto_mask, min_reprojection};
use monodepth_repro::ops::photometric::{PhotometricMix, photometric_error};
use monodepth_repro::ops::reduce::mean_all;

/// The run seed of the mini reproduction (data order and augmentation).
const SEED: u64 = 2021;
/// Depth of sky pixels (no ground truth) in metres.
const SKY_M: f32 = 1000.0;

struct Probe {
    spec: DatasetSpec,
    train: KittiDataset,
    size: (usize, usize),
}

impl Probe {
    fn open(root: PathBuf) -> Result<Probe> {
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(root.join("dataset.json")).with_context(
                || format!("{}: no dataset.json (generate the mini data first)", root.display()),
            )?)?;
        let spec: DatasetSpec = serde_json::from_value(json["spec"].clone())?;
        let size = (spec.width as usize, spec.height as usize);
        let options = LoaderOptions {
            width: spec.width,
            height: spec.height,
            frames: FrameSet::Triplet,
            images: ImageFormat::Png,
        };
        let train = KittiDataset::open(&root, &split_path(&root, "train"), options)?;
        Ok(Probe { spec, train, size })
    }

    fn sequence(&self, index: usize) -> &SequenceSpec {
        let folder = &self.train.entries()[index].folder;
        self.spec.sequences.iter().find(|s| &s.folder() == folder).expect("a drive of the spec")
    }

    /// `K`, `K^-1` as `[1, 4, 4]`.
    fn intrinsics(&self, device: &Device) -> (Tensor<3>, Tensor<3>) {
        let (k, inv_k) = kitti_intrinsics(self.size.0, self.size.1);
        let m = |v: [f32; 16]| Tensor::from_data(TensorData::new(v.to_vec(), [1, 4, 4]), device);
        (m(k), m(inv_k))
    }

    /// The true depth of sample `index`'s target times `scale`, mirrored when `flip`.
    fn depth(&self, index: usize, scale: f32, flip: bool, device: &Device) -> Result<Tensor<4>> {
        let (w, h) = self.size;
        let frame = self.train.entries()[index].frame;
        let truth = frame_truth(&self.spec, self.sequence(index).index, frame)?;
        let depth: Vec<f32> = (0..w * h)
            .map(|i| if flip { (i / w) * w + (w - 1 - i % w) } else { i })
            .map(|i| scale * if truth.depth[i] > 0.0 { truth.depth[i] } else { SKY_M })
            .collect();
        Ok(Tensor::from_data(TensorData::new(depth, [1, 1, h, w]), device))
    }
}

/// Min-reprojection loss of sources -1 and +1 warped with the transforms `to_source`; with
/// `Masking::Auto` the identity errors (unwarped sources, no tie noise) join the minimum.
fn loss(
    probe: &Probe,
    color: &[Tensor<4>],
    depth: Tensor<4>,
    to_source: [Tensor<3>; 2],
    masking: Masking,
    device: &Device,
) -> Tensor<1> {
    let (w, h) = probe.size;
    let (k, inv_k) = probe.intrinsics(device);
    let points = backproject_depth(depth, inv_k);
    let error = |source: Tensor<4>| {
        photometric_error(source, color[1].clone(), PhotometricMix::SsimAndL1 { alpha: 0.85 })
    };
    let errors = to_source
        .into_iter()
        .zip([0, 2])
        .map(|(t, f)| {
            let (grid, _) =
                project_points(transform_points(points.clone(), t, None), k.clone(), h, w);
            error(bilinear_sample(
                color[f].clone(),
                grid,
                CornerAlignment::Aligned,
                Padding::Border,
            ))
        })
        .collect();
    let reprojection = Tensor::cat(errors, 1);
    match masking {
        Masking::Off => mean_all(min_reprojection(reprojection).0),
        Masking::Auto => {
            let identity = Tensor::cat(vec![error(color[0].clone()), error(color[2].clone())], 1);
            let noise = identity.zeros_like();
            mean_all(auto_mask(reprojection, identity, noise).0)
        }
    }
}

/// Whether the identity reprojection joins the minimum (monodepth2's auto-masking).
#[derive(Clone, Copy)]
enum Masking {
    Off,
    Auto,
}

fn landscape(probe: &Probe) -> Result<()> {
    let device = default_device();
    // (lateral offset, forward factor): around the truth, then lateral motion without the
    // forward part (where the trained pose nets end up).
    let cases = [
        (0.0, 0.0),
        (0.0, 0.5),
        (0.0, 1.0),
        (0.0, 1.5),
        (-0.4, 1.0),
        (-0.2, 1.0),
        (0.2, 1.0),
        (0.4, 1.0),
        (0.0, 0.1),
        (0.1, 0.0),
        (-0.1, 0.0),
        (0.4, 0.0),
        (-0.4, 0.0),
        (0.8, 0.0),
        (-0.8, 0.0),
        (0.8, 0.25),
        (0.4, 0.5),
    ];
    let mut totals = vec![[0.0f64; 2]; cases.len()];
    let step = probe.train.len() / 12;
    for index in (0..probe.train.len()).step_by(step).take(12) {
        let frame = probe.train.entries()[index].frame;
        let camera = build_scene(probe.spec.seed, probe.sequence(index)).camera;
        let batch = probe.train.batch(&[index], SEED, 0, AugmentMode::Off, &device)?;
        let depth = probe.depth(index, 1.0, false, &device)?;
        for (total, &(lateral, forward)) in totals.iter_mut().zip(&cases) {
            let transform = |offset: i32| {
                let source = camera.pose(frame.checked_add_signed(offset).expect("frame >= 1"));
                let mut t = source.inverse().compose(&camera.pose(frame)).to_matrix();
                t[0][3] += lateral * offset as f64;
                t[2][3] *= forward;
                let m: Vec<f32> = t.iter().flatten().map(|&v| v as f32).collect();
                Tensor::<3>::from_data(TensorData::new(m, [1, 4, 4]), &device)
            };
            for (sum, masking) in total.iter_mut().zip([Masking::Off, Masking::Auto]) {
                let to_source = [transform(-1), transform(1)];
                let value = loss(probe, &batch.color, depth.clone(), to_source, masking, &device);
                *sum += value.into_scalar::<f32>() as f64;
            }
        }
    }
    println!("min-reprojection loss, sum over 12 training triplets, true depth:");
    println!("lateral offset (m/frame) | forward translation x | loss | loss with auto-mask");
    for (&(lateral, forward), [plain, masked]) in cases.iter().zip(totals) {
        println!("{lateral:+.1} | {forward:.2} | {plain:.4} | {masked:.4}");
    }
    Ok(())
}

/// Adam on a plain 6-vector (PyTorch's update rule, epsilon 1e-8).
struct Adam {
    m: [f32; 6],
    v: [f32; 6],
    step: i32,
}

impl Adam {
    fn update(&mut self, p: &mut [f32; 6], g: &[f32], lr: f32) {
        self.step += 1;
        for j in 0..6 {
            self.m[j] = 0.9 * self.m[j] + 0.1 * g[j];
            self.v[j] = 0.999 * self.v[j] + 0.001 * g[j] * g[j];
            let m = self.m[j] / (1.0 - 0.9f32.powi(self.step));
            let v = self.v[j] / (1.0 - 0.999f32.powi(self.step));
            p[j] -= lr * m / (v.sqrt() + 1e-8);
        }
    }
}

fn free_pose(probe: &Probe, steps: usize, lr: f32, masking: Masking) -> Result<()> {
    const SCALE: f32 = 0.01;
    let device = autodiff_device();
    // Axis-angle then translation; small non-zero start (the norm has no gradient at 0).
    let mut pose = [1e-4f32, -1e-4, 1e-4, 1e-3, -1e-3, 1e-3];
    let mut adam = Adam { m: [0.0; 6], v: [0.0; 6], step: 0 };
    let order = epoch_batches(SEED, 0, probe.train.len(), 1);
    println!("step | loss | axis-angle | translation | true translation x {SCALE}");
    for (step, indices) in order.iter().take(steps).enumerate() {
        let index = indices[0];
        let batch = probe.train.batch(&[index], SEED, 0, AugmentMode::Train, &device)?;
        let flip = batch.samples[0].augmentation.flip;
        let depth = probe.depth(index, SCALE, flip, &device)?;
        let p = Tensor::<3>::from_data(TensorData::new(pose.to_vec(), [1, 1, 6]), &device)
            .require_grad();
        let transform = |invert| {
            transformation_from_parameters(
                p.clone().narrow(2, 0, 3),
                p.clone().narrow(2, 3, 3),
                invert,
            )
        };
        let to_source = [transform(true), transform(false)];
        let value = loss(probe, &batch.color, depth, to_source, masking, &device);
        let grad = p.grad(&value.clone().backward()).context("pose gradient")?;
        let grad: Vec<f32> = grad.into_data().try_to_vec::<f32>().expect("f32");
        adam.update(&mut pose, &grad, lr);
        if step % 20 == 0 || step + 1 == steps {
            let frame = probe.train.entries()[index].frame;
            let camera = build_scene(probe.spec.seed, probe.sequence(index)).camera;
            let truth = camera.pose(frame + 1).inverse().compose(&camera.pose(frame)).translation;
            let s = SCALE as f64;
            println!(
                "{step} | {:.4} | [{:+.4} {:+.4} {:+.4}] | [{:+.4} {:+.4} {:+.4}] | [{:+.4} {:+.4} {:+.4}]",
                value.into_scalar::<f32>(),
                pose[0],
                pose[1],
                pose[2],
                pose[3],
                pose[4],
                pose[5],
                truth.x * s,
                truth.y * s,
                truth.z * s
            );
        }
    }
    Ok(())
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = PathBuf::from(args.get(1).map_or("data/mini-224x64-seed2021", String::as_str));
    let probe = Probe::open(root)?;
    match args.first().map(String::as_str) {
        Some("landscape") => landscape(&probe),
        Some("free-pose") => {
            let steps = args.get(2).map_or(Ok(200), |s| s.parse()).context("STEPS")?;
            let lr = args.get(3).map_or(Ok(1e-3), |s| s.parse()).context("LR")?;
            let masking = match args.get(4).map(String::as_str) {
                None | Some("plain") => Masking::Off,
                Some("auto") => Masking::Auto,
                Some(other) => bail!("expected `plain` or `auto` masking, found {other}"),
            };
            free_pose(&probe, steps, lr, masking)
        }
        other => bail!("expected `landscape` or `free-pose`, found {other:?}"),
    }
}
