//! What a synthetic dataset is made of: its seed, resolution and sequences.
//!
//! A [`DatasetSpec`] is the complete input of the generator; every byte of a generated dataset
//! is a pure function of it. Profiles ([`crate::data::profile`]) are presets of it.

use serde::{Deserialize, Serialize};

/// Which split a sequence belongs to. Sequences are never shared between splits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// Training sequences.
    Train,
    /// Validation sequences.
    Val,
    /// Test (evaluation) sequences.
    Test,
}

impl Split {
    /// All splits, in file order.
    pub const ALL: [Split; 3] = [Split::Train, Split::Val, Split::Test];

    /// The name used in split file names (`train_files.txt`).
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Val => "val",
            Split::Test => "test",
        }
    }

    /// The KITTI-style date folder of this split's drives.
    pub fn date(self) -> &'static str {
        match self {
            Split::Train => "2030_01_01",
            Split::Val => "2030_01_02",
            Split::Test => "2030_01_03",
        }
    }
}

/// Events a sequence contains besides plain forward driving.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SequenceEvents {
    /// The camera decelerates, stands still for a stretch, and accelerates again.
    pub static_stretch: bool,
    /// Frames get random exposure (gain and bias) changes.
    pub exposure_changes: bool,
    /// A car drives ahead in the camera's lane at exactly the camera's velocity.
    pub camera_velocity_car: bool,
}

/// One drive.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SequenceSpec {
    /// Global sequence index: the scene's random stream index.
    pub index: u32,
    /// The split this drive belongs to.
    pub split: Split,
    /// Number of frames.
    pub frames: u32,
    /// What happens in the drive.
    pub events: SequenceEvents,
}

impl SequenceSpec {
    /// The KITTI date folder, e.g. `2030_01_01`.
    pub fn date(&self) -> &'static str {
        self.split.date()
    }

    /// The KITTI drive folder relative to the dataset root, e.g.
    /// `2030_01_01/2030_01_01_drive_0001_sync`.
    pub fn folder(&self) -> String {
        let date = self.date();
        format!("{date}/{date}_drive_{:04}_sync", self.index + 1)
    }
}

/// The complete input of the generator.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DatasetSpec {
    /// Profile name (informational; the other fields define the data).
    pub profile: String,
    /// Dataset seed: every random choice is drawn from streams of it.
    pub seed: u64,
    /// Input (RGB) image width in pixels.
    pub width: u32,
    /// Input (RGB) image height in pixels.
    pub height: u32,
    /// Test images are every `test_stride`-th frame of a test drive (never the first or last).
    pub test_stride: u32,
    /// All drives, in index order.
    pub sequences: Vec<SequenceSpec>,
}

/// Ground truth (depth, LiDAR, calibration) is rendered at this multiple of the input size.
pub const GT_SCALE: u32 = 2;

impl DatasetSpec {
    /// Ground-truth width (`GT_SCALE * width`).
    pub fn gt_width(&self) -> u32 {
        GT_SCALE * self.width
    }

    /// Ground-truth height (`GT_SCALE * height`).
    pub fn gt_height(&self) -> u32 {
        GT_SCALE * self.height
    }

    /// The sequence with global index `index`.
    pub fn sequence(&self, index: u32) -> Option<&SequenceSpec> {
        self.sequences.iter().find(|s| s.index == index)
    }

    /// Total number of frames over all drives.
    pub fn frame_count(&self) -> usize {
        self.sequences.iter().map(|s| s.frames as usize).sum()
    }
}
