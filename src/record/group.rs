//! [`RunGroup`]: the folder of a group of runs under `runs/` and `results/`
//! (`mini-500steps-seed2024-exact-poses`), as a type that is written ([`std::fmt::Display`])
//! and read ([`std::str::FromStr`]) in one place.

use std::fmt;
use std::str::FromStr;

use crate::backend::ComputeDevice;
use crate::error::{Error, Result};
use crate::train::config::{DEFAULT_RUN_SEED, TrainProfile, TrainingSignal};

/// Where a group's networks start, as far as its folder name says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroupStart {
    /// The profile's start (seeded, or the shared warm-up).
    Profile,
    /// A user's ImageNet weights (`-pretrained`).
    Pretrained,
}

/// A group of runs: the profile's name, then `-<N>steps` when the number of steps is not the
/// profile's, `-seed<N>` when the seed is not [`DEFAULT_RUN_SEED`], `-<W>x<H>` and `-b<N>`
/// for another input size or batch than the profile's, `-pretrained` for ImageNet weights,
/// `-<device>` for a GPU backend and `-exact-poses` or `-supervised` for an oracle, in that
/// order; so runs that differ in any of these never share a folder (`mini`,
/// `mini-500steps`, `mini-seed7`, `full-128x64-b2-pretrained`, `full-cuda-supervised`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunGroup {
    /// The profile.
    pub profile: TrainProfile,
    /// Steps, when not the profile's.
    pub steps: Option<u64>,
    /// The run seed.
    pub seed: u64,
    /// `(width, height)`, when not the profile's.
    pub resolution: Option<(u32, u32)>,
    /// Samples per step, when not the profile's.
    pub batch_size: Option<usize>,
    /// Where the networks start.
    pub start: GroupStart,
    /// Where the runs compute.
    pub device: ComputeDevice,
    /// What they learn from.
    pub signal: TrainingSignal,
}

impl RunGroup {
    /// The group of `profile`'s runs of `steps` (left out when they are the profile's) and
    /// `seed`, on the CPU, self-supervised, at the profile's input size.
    pub fn of(profile: TrainProfile, steps: Option<u64>, seed: u64) -> RunGroup {
        let standard = crate::train::config::TrainConfig::resolve_steps(profile);
        RunGroup {
            profile,
            steps: steps.filter(|&s| s != standard),
            seed,
            resolution: None,
            batch_size: None,
            start: GroupStart::Profile,
            device: ComputeDevice::Cpu,
            signal: TrainingSignal::SelfSupervised,
        }
    }

    /// This group on `device`.
    pub fn on(self, device: ComputeDevice) -> RunGroup {
        RunGroup { device, ..self }
    }

    /// This group's runs trained from `signal` (the oracles' groups beside it).
    pub fn with_signal(self, signal: TrainingSignal) -> RunGroup {
        RunGroup { signal, ..self }
    }
}

impl RunGroup {
    /// Reads one `-`-separated part of a name after the profile into `self`: its rank in the
    /// order of [`std::fmt::Display`] (1 steps, 2 seed, 3 size, 4 batch), `None` for a part
    /// that is none of them.
    fn read_part(&mut self, part: &str) -> Option<u32> {
        let number = |s: &str| s.parse::<u64>().ok().filter(|_| !s.starts_with('+'));
        if let Some(n) = part.strip_suffix("steps").and_then(number) {
            self.steps = Some(n);
            Some(1)
        } else if let Some(n) = part.strip_prefix("seed").and_then(number) {
            self.seed = n;
            Some(2)
        } else if let Some((w, h)) = part.split_once('x') {
            let size = |s| number(s).and_then(|n| u32::try_from(n).ok());
            self.resolution = Some((size(w)?, size(h)?));
            Some(3)
        } else if let Some(n) = part.strip_prefix('b').and_then(number) {
            self.batch_size = Some(usize::try_from(n).ok()?);
            Some(4)
        } else {
            None
        }
    }
}

impl fmt::Display for RunGroup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.profile.name())?;
        if let Some(steps) = self.steps {
            write!(f, "-{steps}steps")?;
        }
        if self.seed != DEFAULT_RUN_SEED {
            write!(f, "-seed{}", self.seed)?;
        }
        if let Some((width, height)) = self.resolution {
            write!(f, "-{width}x{height}")?;
        }
        if let Some(batch_size) = self.batch_size {
            write!(f, "-b{batch_size}")?;
        }
        if self.start == GroupStart::Pretrained {
            f.write_str("-pretrained")?;
        }
        if self.device != ComputeDevice::Cpu {
            write!(f, "-{}", self.device.name())?;
        }
        if self.signal != TrainingSignal::SelfSupervised {
            write!(f, "-{}", self.signal.name())?;
        }
        Ok(())
    }
}

impl PartialEq<&str> for RunGroup {
    /// Whether `name` is this group's folder name.
    fn eq(&self, name: &&str) -> bool {
        let written = self.to_string();
        written == *name
    }
}

impl FromStr for RunGroup {
    type Err = Error;

    /// Reads a folder name written by [`std::fmt::Display`].
    ///
    /// # Errors
    /// A name that is not a group's (named, with what was expected).
    fn from_str(name: &str) -> Result<RunGroup> {
        let refuse = |what: &str| {
            Error::invalid(
                name.to_string(),
                format!(
                    "expected a run group's folder name (`mini`, `mini-500steps-seed2024-exact-poses`): {what}"
                ),
            )
        };
        let mut rest = name;
        let mut strip = |suffix: &str| match rest.strip_suffix(suffix) {
            Some(before) => {
                rest = before;
                true
            }
            None => false,
        };
        let mut signal = TrainingSignal::SelfSupervised;
        for candidate in [TrainingSignal::ExactPoses, TrainingSignal::SupervisedDepth] {
            if strip(&format!("-{}", candidate.name())) {
                signal = candidate;
                break;
            }
        }
        let mut device = ComputeDevice::Cpu;
        for candidate in [ComputeDevice::Cuda, ComputeDevice::Wgpu] {
            if strip(&format!("-{}", candidate.name())) {
                device = candidate;
                break;
            }
        }
        let start = if strip("-pretrained") { GroupStart::Pretrained } else { GroupStart::Profile };
        let mut parts = rest.split('-');
        let profile = match parts.next() {
            Some("smoke") => TrainProfile::Smoke,
            Some("mini") => TrainProfile::Mini,
            Some("full") => TrainProfile::Full,
            other => return Err(refuse(&format!("found the profile {other:?}"))),
        };
        let mut group =
            RunGroup { start, device, signal, ..RunGroup::of(profile, None, DEFAULT_RUN_SEED) };
        let mut order = 0;
        for part in parts {
            match group.read_part(part) {
                Some(rank) if rank > order => order = rank,
                _ => {
                    return Err(refuse(&format!(
                        "found the part {part:?} out of place or unknown"
                    )));
                }
            }
        }
        let written = group.to_string();
        if written != name {
            return Err(refuse(
                "found a name that is not written this way (a default spelled out?)",
            ));
        }
        Ok(group)
    }
}
