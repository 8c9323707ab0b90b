//! Split files in monodepth2's format (`<folder> <frame> <l|r>` per line) and the split
//! builder of the synthetic dataset.
//!
//! The builder puts each drive in exactly one split, never makes the first or last frame of a
//! drive a target (it has no neighbour on one side), and drops static training and
//! validation targets: frames where the camera moved less than [`STATIC_DISPLACEMENT_M`] to
//! the previous or to the next frame (the paper, after Zhou et al., removes static frames).

use std::path::Path;

use crate::data::layout::Side;
use crate::data::scene::build_scene;
use crate::data::spec::{DatasetSpec, Split};
use crate::error::{Error, Result};

/// A target whose camera moved less than this (metres) to either neighbour is static.
pub const STATIC_DISPLACEMENT_M: f64 = 0.2;

/// One line of a split file.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SplitEntry {
    /// Drive folder relative to the root, e.g. `2011_09_26/2011_09_26_drive_0001_sync`.
    pub folder: String,
    /// Frame index.
    pub frame: u32,
    /// Camera.
    pub side: Side,
    /// 1-based line number in the file it was read from (0 when built in memory).
    pub line: usize,
}

/// Formats entries as a split file.
pub fn format_split(entries: &[SplitEntry]) -> String {
    entries.iter().map(|e| format!("{} {} {}\n", e.folder, e.frame, e.side.letter())).collect()
}

/// Parses split-file `text` read from `path`.
pub fn parse_split(path: &Path, text: &str) -> Result<Vec<SplitEntry>> {
    let mut out = Vec::new();
    // A byte-order mark (written by some Windows editors) is not part of the first folder.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        let bad = |what: String| Error::parse(path, format!("line {}: {what}", i + 1));
        if fields.len() != 3 {
            return Err(bad(format!("expected `<folder> <frame> <l|r>`, found {line:?}")));
        }
        let frame = fields[1]
            .parse::<u32>()
            .map_err(|_| bad(format!("expected a frame number, found {:?}", fields[1])))?;
        let side = match fields[2] {
            "l" => Side::Left,
            "r" => Side::Right,
            other => return Err(bad(format!("expected side `l` or `r`, found {other:?}"))),
        };
        let folder = fields[0];
        let inside = Path::new(folder)
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_) | std::path::Component::CurDir));
        if !inside {
            return Err(bad(format!(
                "expected a drive folder relative to the data root (such as 2011_09_26/2011_09_26_drive_0001_sync), found {folder:?}, which leaves it"
            )));
        }
        out.push(SplitEntry { folder: folder.to_string(), frame, side, line: i + 1 });
    }
    Ok(out)
}

/// Reads and parses a split file.
pub fn read_split(path: &Path) -> Result<Vec<SplitEntry>> {
    parse_split(path, &crate::data::io::read_text(path)?)
}

/// The split entries of a synthetic dataset, per split (see the module docs).
pub fn build_splits(spec: &DatasetSpec) -> Vec<(Split, Vec<SplitEntry>)> {
    let mut out: Vec<(Split, Vec<SplitEntry>)> =
        Split::ALL.iter().map(|&s| (s, Vec::new())).collect();
    for seq in &spec.sequences {
        if seq.frames < 3 {
            continue;
        }
        let folder = seq.folder();
        let scene = build_scene(spec.seed, seq);
        let centre = |f: u32| scene.camera.pose(f).translation;
        let entries = &mut out.iter_mut().find(|(s, _)| *s == seq.split).expect("all splits").1;
        let last = seq.frames - 1;
        let targets: Vec<u32> = match seq.split {
            Split::Test => (1..last).step_by(spec.test_stride.max(1) as usize).collect(),
            Split::Train | Split::Val => (1..last)
                .filter(|&f| {
                    let back = (centre(f) - centre(f - 1)).length();
                    let ahead = (centre(f + 1) - centre(f)).length();
                    back >= STATIC_DISPLACEMENT_M && ahead >= STATIC_DISPLACEMENT_M
                })
                .collect(),
        };
        entries.extend(targets.into_iter().map(|frame| SplitEntry {
            folder: folder.clone(),
            frame,
            side: Side::Left,
            line: 0,
        }));
    }
    out
}
