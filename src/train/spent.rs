//! The time a run spends: wall and CPU seconds of the steps it keeps, summed over the
//! invocations that trained them (a run stopped and `--resume`d is several), kept in the
//! checkpoint's run state and written to `timing.json`. Time is not deterministic: nothing
//! here enters a checksum, a loss or a prediction.

use std::time::Instant;

use serde::{Deserialize, Serialize};

/// Wall and CPU time spent on a run's kept steps and its evaluation, over every invocation.
/// Steps trained after the last checkpoint by an invocation that was then killed are trained
/// again and counted once: the time lost to an interruption is not in it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spent {
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// CPU seconds of the process, user + system over all its threads; `None` where the
    /// platform gives none ([`process_cpu_seconds`]) in any invocation.
    pub cpu_seconds: Option<f64>,
    /// The invocations whose time is summed.
    pub invocations: u32,
}

impl Spent {
    /// Nothing spent yet: a run's state before its first step.
    pub const NONE: Spent = Spent { wall_seconds: 0.0, cpu_seconds: Some(0.0), invocations: 0 };

    /// `self` and then one more invocation's `this` (whose `invocations` is ignored).
    pub fn then(self, this: Spent) -> Spent {
        Spent {
            wall_seconds: self.wall_seconds + this.wall_seconds,
            cpu_seconds: self.cpu_seconds.zip(this.cpu_seconds).map(|(a, b)| a + b),
            invocations: self.invocations + 1,
        }
    }
}

/// Wall and CPU time since it was started.
#[derive(Debug, Clone, Copy)]
pub struct Stopwatch {
    wall: Instant,
    cpu: Option<f64>,
}

impl Stopwatch {
    /// Starts now.
    pub fn start() -> Stopwatch {
        Stopwatch { wall: Instant::now(), cpu: process_cpu_seconds() }
    }

    /// The time since [`Stopwatch::start`], as one invocation's [`Spent`].
    pub fn elapsed(&self) -> Spent {
        let cpu = self.cpu.zip(process_cpu_seconds()).map(|(start, now)| (now - start).max(0.0));
        Spent { wall_seconds: self.wall.elapsed().as_secs_f64(), cpu_seconds: cpu, invocations: 1 }
    }
}

/// The CPU time this process has used, user + system over all its threads (`getrusage`
/// with `RUSAGE_SELF`); `None` on a platform without it.
pub fn process_cpu_seconds() -> Option<f64> {
    #[cfg(unix)]
    {
        // SAFETY: getrusage writes one `rusage` into the zeroed value it is given and reads
        // nothing else; RUSAGE_SELF is a valid `who`.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        let status = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) };
        if status != 0 {
            return None;
        }
        let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
        Some(seconds(usage.ru_utime) + seconds(usage.ru_stime))
    }
    #[cfg(not(unix))]
    {
        None
    }
}
