//! Ground-truth poses and depth of a synthetic training batch, as an [`Oracle`] for
//! [`crate::train::step::forward`]: the diagnostic of `docs/notes.md`, "Before the warm-up"
//! (does the depth net learn with exact poses, does the pose net learn with exact depth?).
//!
//! # Conventions
//! - Poses are monodepth2's `cam_T_cam` of each source (target camera -> source camera,
//!   [`crate::data::truth::FrameTruth::target_to_source`]), translations times `scale`.
//! - A horizontally flipped sample (the training augmentation) gets the mirrored truth:
//!   `T' = M T M` with `M = diag(-1, 1, 1, 1)`, and its depth map mirrored.
//! - Sky pixels (no surface) get depth [`SKY_DEPTH_M`] times `scale`.

use std::collections::BTreeMap;
use std::path::Path;

use burn::tensor::{Device, Tensor, TensorData};

use crate::data::camera::CameraPath;
use crate::data::generate::DatasetInfo;
use crate::data::loader::{Batch, KittiDataset};
use crate::data::math::Pose;
use crate::data::scene::build_scene;
use crate::data::spec::{DatasetSpec, SequenceSpec};
use crate::data::truth::frame_truth;
use crate::error::{Error, Result};
use crate::train::step::Oracle;

/// Depth given to sky pixels, metres.
pub const SKY_DEPTH_M: f32 = 1000.0;

/// Which predictions the oracle replaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OracleParts {
    /// The pose net's transforms.
    Poses,
    /// The depth net's target depth.
    Depth,
    /// Both.
    PosesAndDepth,
}

/// The exact camera paths and depth of a synthetic dataset.
pub struct GroundTruth {
    spec: DatasetSpec,
    cameras: BTreeMap<String, CameraPath>,
}

impl GroundTruth {
    /// Reads `root/dataset.json` (a dataset made by the generator).
    ///
    /// # Errors
    /// If the file is missing or is not the generator's.
    pub fn open(root: &Path) -> Result<GroundTruth> {
        let path = root.join("dataset.json");
        let bytes = crate::data::io::read(&path)?;
        let info: DatasetInfo = serde_json::from_slice(&bytes).map_err(|e| {
            Error::parse(&path, format!("expected the generator's dataset.json: {e}"))
        })?;
        let cameras = info
            .spec
            .sequences
            .iter()
            .map(|s| (s.folder(), build_scene(info.spec.seed, s).camera))
            .collect();
        Ok(GroundTruth { spec: info.spec, cameras })
    }

    fn sequence(&self, folder: &str) -> Result<&SequenceSpec> {
        self.spec.sequences.iter().find(|s| s.folder() == folder).ok_or_else(|| {
            Error::invalid(folder, "expected a drive of the synthetic dataset's spec")
        })
    }

    /// The oracle of `batch` (drawn from `dataset`, with its augmentation).
    ///
    /// # Errors
    /// If a sample is not a drive of this dataset, or its target frame has no neighbours.
    pub fn oracle(
        &self,
        dataset: &KittiDataset,
        batch: &Batch,
        parts: OracleParts,
        scale: f64,
        device: &Device,
    ) -> Result<Oracle> {
        let b = batch.indices.len();
        let mut poses = None;
        if parts != OracleParts::Depth {
            let mut matrices = [Vec::with_capacity(16 * b), Vec::with_capacity(16 * b)];
            for (&index, sample) in batch.indices.iter().zip(&batch.samples) {
                let entry = &dataset.entries()[index];
                let camera = self.cameras.get(&entry.folder).ok_or_else(|| {
                    Error::invalid(&entry.folder, "expected a drive of the synthetic dataset")
                })?;
                for (offset, out) in [-1i64, 1].into_iter().zip(matrices.iter_mut()) {
                    let source = u32::try_from(entry.frame as i64 + offset).map_err(|_| {
                        Error::invalid(&entry.folder, "expected a target frame with neighbours")
                    })?;
                    let t = camera.pose(source).inverse().compose(&camera.pose(entry.frame));
                    out.extend(matrix(&t, scale, sample.augmentation.flip));
                }
            }
            poses =
                Some(matrices.map(|m| Tensor::from_data(TensorData::new(m, [b, 4, 4]), device)));
        }
        let mut depth = None;
        if parts != OracleParts::Poses {
            let (w, h) = (dataset.options().width as usize, dataset.options().height as usize);
            let mut values = Vec::with_capacity(b * w * h);
            for (&index, sample) in batch.indices.iter().zip(&batch.samples) {
                let entry = &dataset.entries()[index];
                let truth =
                    frame_truth(&self.spec, self.sequence(&entry.folder)?.index, entry.frame)?;
                if truth.intrinsics.width as usize != w || truth.intrinsics.height as usize != h {
                    return Err(Error::invalid(
                        &entry.folder,
                        format!(
                            "expected the training resolution {w}x{h} for the depth oracle, found data at {}x{}",
                            truth.intrinsics.width, truth.intrinsics.height
                        ),
                    ));
                }
                let flip = sample.augmentation.flip;
                values.extend((0..w * h).map(|i| {
                    let i = if flip { (i / w) * w + (w - 1 - i % w) } else { i };
                    let d = truth.depth[i];
                    scale as f32 * if d > 0.0 { d } else { SKY_DEPTH_M }
                }));
            }
            depth = Some(Tensor::from_data(TensorData::new(values, [b, 1, h, w]), device));
        }
        Ok(Oracle { poses, depth })
    }
}

/// Row-major 4x4 of `t` with its translation times `scale`, mirrored in x when `flip`.
fn matrix(t: &Pose, scale: f64, flip: bool) -> Vec<f32> {
    let mut m = t.to_matrix();
    for row in m.iter_mut().take(3) {
        row[3] *= scale;
    }
    if flip {
        // M T M with M = diag(-1, 1, 1, 1): negate row 0 and column 0, except (0, 0).
        for (i, row) in m.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                if (i == 0) != (j == 0) {
                    *v = -*v;
                }
            }
        }
    }
    m.iter().flatten().map(|&v| v as f32).collect()
}
