//! The loader: one code path for the synthetic dataset and real KITTI raw.
//!
//! [`KittiDataset::open`] reads a split file (monodepth2 format) against a root in KITTI raw
//! layout ([`crate::data::layout`]), checks that every frame a sample needs exists, and reads
//! each date's calibration. Samples are `(t-1, t, t+1)` triplets ([`FrameSet::Triplet`], for
//! training) or the target alone ([`FrameSet::Target`], for evaluation).
//!
//! Images are decoded with the `image` crate, checked against the expected size (the
//! calibration's `S_rect_0{2,3}`, divided by `gt_scale` from `dataset.json` when the root is
//! a synthetic dataset: 1 for KITTI), converted to [0, 1] and resized to the training
//! resolution with the area filter ([`crate::data::resize`]). Augmentation
//! ([`crate::data::augment`]) is drawn per (seed, epoch, sample index); the batch order of an
//! epoch is a pure function of (seed, epoch) ([`epoch_order`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use burn::tensor::{Device, Tensor, TensorData};
use rayon::prelude::*;

use crate::data::augment::{Augmentation, apply_jitter, draw_augmentation};
use crate::data::camera::Intrinsics;
use crate::data::generate::DatasetInfo;
use crate::data::image::RgbImage;
use crate::data::kitti_format::{
    Calibration, DepthMap, generate_depth_map, read_depth_png, read_velodyne,
};
use crate::data::layout;
pub use crate::data::layout::ImageFormat;
use crate::data::resize::resize;
use crate::data::splits::{SplitEntry, read_split};
use crate::determinism::{rng, uniform_f64};
use crate::error::{Error, Result};

/// Which frames a sample holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameSet {
    /// Frames t-1, t, t+1 (training).
    Triplet,
    /// Frame t only (evaluation).
    Target,
}

impl FrameSet {
    /// Frame offsets relative to the target, in sample order.
    pub fn offsets(self) -> &'static [i64] {
        match self {
            FrameSet::Triplet => &[-1, 0, 1],
            FrameSet::Target => &[0],
        }
    }
}

/// Whether the loader augments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AugmentMode {
    /// Flip and colour jitter as in training.
    Train,
    /// No augmentation.
    Off,
}

/// Where evaluation ground truth comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroundTruthSource {
    /// `proj_depth/groundtruth/image_0x/<frame>.png` (KITTI depth benchmark, synthetic sparse).
    DepthPng,
    /// `proj_depth/dense/image_0x/<frame>.png` (synthetic only).
    DensePng,
    /// Velodyne points projected with the calibration (reference-semantics.md 7.1).
    Velodyne,
}

/// Loader settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoaderOptions {
    /// Training width.
    pub width: u32,
    /// Training height.
    pub height: u32,
    /// Frames per sample.
    pub frames: FrameSet,
    /// How the RGB frames are stored.
    pub images: ImageFormat,
}

/// One loaded sample (host side). Frame vectors follow [`FrameSet::offsets`].
#[derive(Debug, Clone)]
pub struct Sample {
    /// The split line.
    pub entry: SplitEntry,
    /// Un-jittered frames (flipped if the augmentation flips): for the losses.
    pub color: Vec<RgbImage>,
    /// Jittered frames: for the networks.
    pub color_aug: Vec<RgbImage>,
    /// The augmentation applied.
    pub augmentation: Augmentation,
}

/// A batch on a device. Frame vectors follow [`FrameSet::offsets`]; each tensor is
/// `[B, 3, H, W]` in [0, 1].
#[derive(Debug, Clone)]
pub struct Batch {
    /// Sample indices into the dataset.
    pub indices: Vec<usize>,
    /// Un-jittered frames.
    pub color: Vec<Tensor<4>>,
    /// Jittered frames.
    pub color_aug: Vec<Tensor<4>>,
    /// The host samples the tensors were built from.
    pub samples: Vec<Sample>,
}

/// A split of a KITTI-layout root.
#[derive(Debug, Clone)]
pub struct KittiDataset {
    root: PathBuf,
    split_file: PathBuf,
    entries: Vec<SplitEntry>,
    options: LoaderOptions,
    gt_scale: u32,
    calibrations: BTreeMap<String, Calibration>,
}

/// The order of sample indices in `epoch`: a Fisher-Yates shuffle drawn from
/// `rng(seed, "shuffle", epoch)`.
pub fn epoch_order(seed: u64, epoch: u64, len: usize) -> Vec<usize> {
    let mut r = rng(seed, "shuffle", epoch);
    let mut order: Vec<usize> = (0..len).collect();
    for i in (1..len).rev() {
        let j = ((uniform_f64(&mut r) * (i + 1) as f64) as usize).min(i);
        order.swap(i, j);
    }
    order
}

/// The batches of `epoch`: [`epoch_order`] cut into `batch_size` pieces; the last
/// incomplete batch is dropped (monodepth2's `drop_last`).
pub fn epoch_batches(seed: u64, epoch: u64, len: usize, batch_size: usize) -> Vec<Vec<usize>> {
    assert!(batch_size > 0, "epoch_batches: batch_size must be positive");
    epoch_order(seed, epoch, len).chunks_exact(batch_size).map(<[usize]>::to_vec).collect()
}

fn date_of(folder: &str) -> &str {
    folder.split('/').next().unwrap_or(folder)
}

/// Why the frame `path` cannot be read as an image file, in words after "but": it does not
/// exist (with a hint when a file of the other format is there), or it is a folder, a FIFO,
/// a link loop; `None` when it is a regular file.
///
/// # Errors
/// An OS error other than a missing or wrong-kind path (permission denied).
fn frame_problem(path: &Path, images: ImageFormat) -> Result<Option<String>> {
    match std::fs::metadata(path) {
        Ok(metadata) if metadata.is_file() => Ok(None),
        Ok(metadata) => Ok(Some(format!(
            "{} is {}, not an image file",
            path.display(),
            crate::data::io::entry_kind(&metadata)
        ))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let other = match images {
                ImageFormat::Png => ImageFormat::Jpeg,
                ImageFormat::Jpeg => ImageFormat::Png,
            };
            let hint = if path.with_extension(other.extension()).is_file() {
                format!(" (a .{0} file is there: pass --ext {0})", other.extension())
            } else {
                String::new()
            };
            Ok(Some(format!("{} does not exist{hint}", path.display())))
        }
        Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied => {
            Err(Error::io(path, "reading", e))
        }
        Err(e) => Ok(Some(format!("{} cannot be opened: {e}", path.display()))),
    }
}

/// Checks that an encoded image is whole: a PNG ends with its `IEND` chunk, a JPEG with its
/// end-of-image marker (trailing padding aside). Decoders accept some images cut short and
/// fill the rest; a frame cut short must not be trained on.
fn check_whole(path: &Path, bytes: &[u8]) -> Result<()> {
    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    const PNG_END: [u8; 12] = [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82];
    let (whole, format, end) = if bytes.starts_with(&PNG_SIGNATURE) {
        (bytes.ends_with(&PNG_END), "PNG", "IEND chunk")
    } else if bytes.starts_with(&[0xFF, 0xD8]) {
        let padding = [0x00, b'\n', b'\r', b' '];
        let end = bytes.iter().rposition(|b| !padding.contains(b)).map_or(0, |i| i + 1);
        (bytes[..end].ends_with(&[0xFF, 0xD9]), "JPEG", "end-of-image marker FF D9")
    } else {
        return Ok(());
    };
    if whole {
        Ok(())
    } else {
        Err(Error::parse(
            path,
            format!(
                "expected a whole {format} image, found {} bytes without its {end}: the file is cut short (truncated or corrupt)",
                bytes.len()
            ),
        ))
    }
}

/// Decodes an 8-bit RGB image and checks its size.
pub fn load_rgb(path: &Path, expected: (u32, u32)) -> Result<RgbImage> {
    let bytes = crate::data::io::read(path)?;
    check_whole(path, &bytes)?;
    let img = image::load_from_memory(&bytes).map_err(|e| {
        Error::parse(
            path,
            format!(
                "expected a readable PNG or JPEG image: {e} (the file may be truncated or corrupt)"
            ),
        )
    })?;
    let rgb = img.to_rgb8();
    let (w, h) = rgb.dimensions();
    if (w, h) != expected {
        return Err(Error::invalid(
            path.display().to_string(),
            format!(
                "expected a {}x{} image (S_rect from the calibration), found {w}x{h}",
                expected.0, expected.1
            ),
        ));
    }
    Ok(RgbImage::from_rgb8(w, h, rgb.as_raw()))
}

impl KittiDataset {
    /// Opens the split `split_file` of the dataset at `root`.
    ///
    /// # Errors
    /// If the split file cannot be read or parsed, a line names a frame whose image (or a
    /// needed neighbour) does not exist, or a date's calibration is missing or incomplete.
    pub fn open(root: &Path, split_file: &Path, options: LoaderOptions) -> Result<Self> {
        let entries = read_split(split_file)?;
        let info_path = root.join("dataset.json");
        let gt_scale = if info_path.exists() {
            let bytes = crate::data::io::read(&info_path)?;
            let info: DatasetInfo = serde_json::from_slice(&bytes).map_err(|e| {
                Error::parse(&info_path, format!("expected the generator's dataset.json: {e}"))
            })?;
            info.gt_scale
        } else {
            1
        };
        let mut calibrations = BTreeMap::new();
        for entry in &entries {
            let date = date_of(&entry.folder).to_string();
            if let std::collections::btree_map::Entry::Vacant(slot) = calibrations.entry(date) {
                let calib = Calibration::read(&layout::date_dir(root, &entry.folder))?;
                calib.check_camera(entry.side.camera())?;
                slot.insert(calib);
            }
            for &offset in options.frames.offsets() {
                let frame = entry.frame as i64 + offset;
                let path = (frame >= 0).then(|| {
                    layout::image_path(
                        root,
                        &entry.folder,
                        frame as u32,
                        entry.side,
                        options.images,
                    )
                });
                let problem = match &path {
                    Some(path) => frame_problem(path, options.images)?,
                    None => Some("frame -1 does not exist".to_string()),
                };
                if let Some(problem) = problem {
                    return Err(Error::invalid(
                        format!("{} line {}", split_file.display(), entry.line),
                        format!(
                            "frame {} of {} needs frame {frame}, but {problem}",
                            entry.frame, entry.folder
                        ),
                    ));
                }
            }
        }
        Ok(KittiDataset {
            root: root.to_path_buf(),
            split_file: split_file.to_path_buf(),
            entries,
            options,
            gt_scale,
            calibrations,
        })
    }

    /// Every image file the split's samples read, once each, in split order, with the size
    /// it must have.
    ///
    /// # Errors
    /// A calibration without the camera's image size.
    pub fn frame_files(&self) -> Result<Vec<(PathBuf, (u32, u32))>> {
        let mut seen = std::collections::BTreeSet::new();
        let mut files = Vec::new();
        for entry in &self.entries {
            let size = self.stored_size(entry)?;
            for &offset in self.options.frames.offsets() {
                let path = self.frame_path(entry, offset);
                if seen.insert(path.clone()) {
                    files.push((path, size));
                }
            }
        }
        Ok(files)
    }

    /// Decodes every image file of the split once ([`KittiDataset::frame_files`], in
    /// parallel) and returns how many there are: a frame that is cut short, does not decode
    /// or has another size than its calibration's is found before a run starts.
    ///
    /// # Errors
    /// The first such frame in split order, named.
    pub fn check_frames(&self) -> Result<usize> {
        let files = self.frame_files()?;
        let results: Vec<Result<()>> =
            files.par_iter().map(|(path, size)| load_rgb(path, *size).map(|_| ())).collect();
        results.into_iter().collect::<Result<()>>()?;
        Ok(files.len())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when the split is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The split lines.
    pub fn entries(&self) -> &[SplitEntry] {
        &self.entries
    }

    /// The data root this dataset was opened in.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The split file this dataset was opened from.
    pub fn split_file(&self) -> &Path {
        &self.split_file
    }

    /// The loader options.
    pub fn options(&self) -> LoaderOptions {
        self.options
    }

    /// monodepth2's intrinsics at the training resolution (reference-semantics.md 6.1).
    pub fn intrinsics(&self) -> Intrinsics {
        Intrinsics::for_size(self.options.width, self.options.height)
    }

    fn calibration(&self, entry: &SplitEntry) -> &Calibration {
        &self.calibrations[date_of(&entry.folder)]
    }

    /// The image file of the frame `offset` away from `entry`'s target (its neighbours exist:
    /// [`KittiDataset::open`] checked them).
    fn frame_path(&self, entry: &SplitEntry, offset: i64) -> PathBuf {
        let frame = (entry.frame as i64 + offset) as u32;
        layout::image_path(&self.root, &entry.folder, frame, entry.side, self.options.images)
    }

    /// Expected stored image size of a sample's frames.
    fn stored_size(&self, entry: &SplitEntry) -> Result<(u32, u32)> {
        let (w, h) = self.calibration(entry).image_size(entry.side.camera())?;
        Ok((w / self.gt_scale, h / self.gt_scale))
    }

    /// Loads sample `index` for `epoch`, augmented as `mode` says with run seed `seed`.
    pub fn sample(&self, index: usize, seed: u64, epoch: u64, mode: AugmentMode) -> Result<Sample> {
        let entry = &self.entries[index];
        let size = self.stored_size(entry)?;
        let augmentation = match mode {
            AugmentMode::Train => draw_augmentation(seed, epoch, index as u64),
            AugmentMode::Off => Augmentation::NONE,
        };
        let mut color = Vec::new();
        let mut color_aug = Vec::new();
        for &offset in self.options.frames.offsets() {
            let path = self.frame_path(entry, offset);
            let image = resize(&load_rgb(&path, size)?, self.options.width, self.options.height);
            let image = if augmentation.flip { image.flipped() } else { image };
            color_aug.push(match &augmentation.jitter {
                Some(j) => apply_jitter(&image, j),
                None => image.clone(),
            });
            color.push(image);
        }
        Ok(Sample { entry: entry.clone(), color, color_aug, augmentation })
    }

    /// Loads the samples `indices` (in parallel) and stacks them into tensors on `device`.
    pub fn batch(
        &self,
        indices: &[usize],
        seed: u64,
        epoch: u64,
        mode: AugmentMode,
        device: &Device,
    ) -> Result<Batch> {
        let samples: Vec<Sample> = indices
            .par_iter()
            .map(|&i| self.sample(i, seed, epoch, mode))
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<Result<_>>()?;
        let (w, h) = (self.options.width as usize, self.options.height as usize);
        let stack = |pick: &dyn Fn(&Sample) -> &RgbImage| {
            let mut data = Vec::with_capacity(samples.len() * 3 * w * h);
            for s in &samples {
                data.extend_from_slice(&pick(s).data);
            }
            Tensor::<4>::from_data(TensorData::new(data, [samples.len(), 3, h, w]), device)
        };
        let frames = self.options.frames.offsets().len();
        let color = (0..frames).map(|k| stack(&|s: &Sample| &s.color[k])).collect();
        let color_aug = (0..frames).map(|k| stack(&|s: &Sample| &s.color_aug[k])).collect();
        Ok(Batch { indices: indices.to_vec(), color, color_aug, samples })
    }

    /// The moving-object mask of sample `index`'s target frame (synthetic only; input
    /// resolution, row-major, true = moving) and its `(width, height)`.
    pub fn moving_mask(&self, index: usize) -> Result<(Vec<bool>, (u32, u32))> {
        let entry = &self.entries[index];
        read_mask_png(&layout::moving_mask_path(&self.root, &entry.folder, entry.frame, entry.side))
    }

    /// Evaluation ground truth of sample `index` from `source`, at the ground truth's own
    /// resolution (KITTI: the image size; synthetic: twice the RGB size).
    pub fn ground_truth(&self, index: usize, source: GroundTruthSource) -> Result<DepthMap> {
        let entry = &self.entries[index];
        match source {
            GroundTruthSource::DepthPng => read_depth_png(&layout::sparse_depth_path(
                &self.root,
                &entry.folder,
                entry.frame,
                entry.side,
            )),
            GroundTruthSource::DensePng => read_depth_png(&layout::dense_depth_path(
                &self.root,
                &entry.folder,
                entry.frame,
                entry.side,
            )),
            GroundTruthSource::Velodyne => {
                let points =
                    read_velodyne(&layout::velodyne_path(&self.root, &entry.folder, entry.frame))?;
                generate_depth_map(self.calibration(entry), &points, entry.side.camera())
            }
        }
    }
}

/// A moving-object mask PNG (255 = moving), row-major, true = moving, and its
/// `(width, height)`.
///
/// # Errors
/// An unreadable file or one that is not a PNG.
pub fn read_mask_png(path: &Path) -> Result<(Vec<bool>, (u32, u32))> {
    let bytes = crate::data::io::read(path)?;
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map_err(|e| Error::parse(path, format!("expected an 8-bit grey mask PNG: {e}")))?
        .to_luma8();
    let size = img.dimensions();
    Ok((img.as_raw().iter().map(|&v| v > 127).collect(), size))
}
