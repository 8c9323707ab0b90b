//! Dataset presets: `smoke` (tests, seconds) and `mini` (the reproduction).

use crate::data::spec::{DatasetSpec, SequenceEvents, SequenceSpec, Split};
use crate::error::{Error, Result};

/// The default dataset seed.
pub const DEFAULT_SEED: u64 = 2021;

/// The largest synthetic RGB width: ground truth is rendered at twice it, and a frame's
/// buffers must fit in memory before anything is allocated (the paper's 640 is well inside).
pub const MAX_WIDTH: u32 = 2048;

/// The largest synthetic RGB height (see [`MAX_WIDTH`]).
pub const MAX_HEIGHT: u32 = 1024;

/// A named preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// 5 short drives at 96x32: a few seconds; used by the tests.
    Smoke,
    /// 16 drives at 224x64: about 2,000 training triplets and 116 test images.
    Mini,
}

impl Profile {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Profile::Smoke => "smoke",
            Profile::Mini => "mini",
        }
    }

    /// Default input resolution `(width, height)`.
    pub fn default_resolution(self) -> (u32, u32) {
        match self {
            Profile::Smoke => (96, 32),
            Profile::Mini => (224, 64),
        }
    }

    /// sha256 of `manifest.json` for [`DEFAULT_SEED`] at the default resolution.
    ///
    /// Measured on x86-64 (debug and release builds agree). The renderer uses only IEEE-754
    /// basic operations, `sqrt` and a sine of its own, so the value should hold on any
    /// IEEE-754 machine with the locked `image`/`png` versions.
    pub fn pinned_manifest_sha256(self) -> &'static str {
        match self {
            Profile::Smoke => "0ae02de43c03b545db3ae64e09f713bf47e554594f58b6306b6a11fa08bb38c6",
            Profile::Mini => "2d521053c0545e177c12f84bfb4585f0dce0493ba2cfc5b17cf5d9991a07dda5",
        }
    }

    /// `(split, drives, frames per drive)` groups, in index order.
    fn drives(self) -> &'static [(Split, u32, u32)] {
        match self {
            Profile::Smoke => &[(Split::Train, 3, 12), (Split::Val, 1, 6), (Split::Test, 1, 7)],
            Profile::Mini => &[(Split::Train, 10, 220), (Split::Val, 2, 100), (Split::Test, 4, 60)],
        }
    }

    /// The dataset spec of this profile for `seed`, at `resolution` (`(width, height)`,
    /// default [`Profile::default_resolution`]).
    ///
    /// # Errors
    /// If the resolution is not a positive multiple of 32 in both dimensions, or exceeds
    /// [`MAX_WIDTH`]x[`MAX_HEIGHT`].
    pub fn spec(self, seed: u64, resolution: Option<(u32, u32)>) -> Result<DatasetSpec> {
        let (width, height) = resolution.unwrap_or(self.default_resolution());
        if width == 0
            || height == 0
            || width % 32 != 0
            || height % 32 != 0
            || width > MAX_WIDTH
            || height > MAX_HEIGHT
        {
            return Err(Error::invalid(
                "--resolution",
                format!(
                    "expected width and height that are positive multiples of 32, at most {MAX_WIDTH}x{MAX_HEIGHT}, found {width}x{height}"
                ),
            ));
        }
        let mut sequences = Vec::new();
        for &(split, drives, frames) in self.drives() {
            for _ in 0..drives {
                let index = sequences.len() as u32;
                let events = SequenceEvents {
                    static_stretch: index % 3 == 1,
                    exposure_changes: index % 4 == 2,
                    camera_velocity_car: index.is_multiple_of(2),
                };
                sequences.push(SequenceSpec { index, split, frames, events });
            }
        }
        Ok(DatasetSpec {
            profile: self.name().to_string(),
            seed,
            width,
            height,
            test_stride: 2,
            sequences,
        })
    }
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_resolution(text: &str) -> std::result::Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, found {text:?}"))?;
    let parse = |s: &str| {
        s.trim().parse::<u32>().map_err(|_| format!("expected WIDTHxHEIGHT, found {text:?}"))
    };
    Ok((parse(w)?, parse(h)?))
}
