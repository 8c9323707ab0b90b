//! The synthetic camera: intrinsics (reference-semantics.md 6.1), the trajectory of a drive,
//! and per-frame exposure.
//!
//! # Conventions
//! - Camera coordinates: x right, y down, z forward. World coordinates use the same axes at
//!   the start of a drive: x to the right of the road, y down (the road is the plane y = 0),
//!   z along the road.
//! - A pose is **camera-to-world**: `p_world = R p_cam + t`; `t` is the camera centre.
//! - Pixel `(u, v)` (column, row) has its centre at integer `(u, v)`; the ray through it is
//!   `((u - cx) / fx, (v - cy) / fy, 1)` in camera coordinates, and the distance along that
//!   (unnormalised) ray is the depth z.

use serde::{Deserialize, Serialize};

use crate::data::math::{Pose, Vec3, sin_cos};
use crate::data::spec::SequenceSpec;
use crate::determinism::{SeedRng, rng, uniform_f64};

/// Normalised focal lengths of monodepth2's KITTI K (reference-semantics.md 6.1).
pub const FX_NORMALISED: f64 = 0.58;
/// See [`FX_NORMALISED`].
pub const FY_NORMALISED: f64 = 1.92;
/// Camera height above the road in metres.
pub const CAMERA_HEIGHT_M: f64 = 1.65;
/// Time between frames (10 Hz, as KITTI).
pub const FRAME_INTERVAL_S: f64 = 0.1;

/// Pinhole intrinsics in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Focal length in x (pixels).
    pub fx: f64,
    /// Focal length in y (pixels).
    pub fy: f64,
    /// Principal point x (pixels; integer pixel centres).
    pub cx: f64,
    /// Principal point y.
    pub cy: f64,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

impl Intrinsics {
    /// monodepth2's K for a `width x height` image: `fx = 0.58 W, fy = 1.92 H, cx = W/2,
    /// cy = H/2` (reference-semantics.md 6.1), in f64.
    pub fn for_size(width: u32, height: u32) -> Self {
        Intrinsics {
            fx: FX_NORMALISED * width as f64,
            fy: FY_NORMALISED * height as f64,
            cx: 0.5 * width as f64,
            cy: 0.5 * height as f64,
            width,
            height,
        }
    }

    /// The 3x3 matrix, row-major.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        [[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]]
    }

    /// The camera-space ray through pixel `(u, v)` with z = 1.
    pub fn ray(&self, u: f64, v: f64) -> Vec3 {
        Vec3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0)
    }
}

/// Gain and bias applied to a frame's colours: `c' = gain c + bias`, then clamped to [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Exposure {
    /// Multiplicative gain.
    pub gain: f64,
    /// Additive bias.
    pub bias: f64,
}

impl Exposure {
    /// No change.
    pub const IDENTITY: Exposure = Exposure { gain: 1.0, bias: 0.0 };

    /// True for anything but the identity.
    pub fn is_change(&self) -> bool {
        *self != Exposure::IDENTITY
    }
}

/// The exposure of `frame` of a drive.
///
/// In drives with exposure changes every frame independently has a change with probability
/// 1/2, with gain U(0.75, 1.25) and bias U(-0.06, 0.06); all other frames are the identity.
pub fn exposure(seed: u64, seq: &SequenceSpec, frame: u32) -> Exposure {
    if !seq.events.exposure_changes {
        return Exposure::IDENTITY;
    }
    let mut r = rng(seed, "exposure", (u64::from(seq.index) << 32) | u64::from(frame));
    if uniform_f64(&mut r) < 0.5 {
        return Exposure::IDENTITY;
    }
    let gain = 0.75 + 0.5 * uniform_f64(&mut r);
    let bias = -0.06 + 0.12 * uniform_f64(&mut r);
    Exposure { gain, bias }
}

/// The camera motion of one drive: a speed profile along the road and a gentle lateral
/// weave (which gives the yaw).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraPath {
    /// Cruise speed, m/s.
    pub cruise_speed: f64,
    /// `(first, count)`: frames where the camera stands still, if any.
    pub static_frames: Option<(u32, u32)>,
    /// Frames of deceleration before and acceleration after the static stretch.
    pub ramp_frames: u32,
    /// Lateral weave amplitude, metres.
    pub weave_amplitude: f64,
    /// Lateral weave period along the road, metres.
    pub weave_period: f64,
    /// Weave phase, radians.
    pub weave_phase: f64,
    /// Lane centre (x) the camera drives in.
    pub lane_x: f64,
}

/// The camera's lane centre.
pub const CAMERA_LANE_X: f64 = 1.75;

impl CameraPath {
    /// Draws the path of drive `seq` from `r`.
    pub fn draw(r: &mut SeedRng, seq: &SequenceSpec) -> Self {
        let cruise_speed = 7.0 + 4.0 * uniform_f64(r);
        let weave_amplitude = 0.25 + 0.2 * uniform_f64(r);
        let weave_period = 35.0 + 25.0 * uniform_f64(r);
        let weave_phase = std::f64::consts::TAU * uniform_f64(r);
        let (static_frames, ramp_frames) = if seq.events.static_stretch {
            let ramp = (seq.frames / 12).clamp(1, 5);
            let count = (seq.frames / 6).max(3);
            let first = seq.frames / 3;
            (Some((first, count)), ramp)
        } else {
            (None, 0)
        };
        CameraPath {
            cruise_speed,
            static_frames,
            ramp_frames,
            weave_amplitude,
            weave_period,
            weave_phase,
            lane_x: CAMERA_LANE_X,
        }
    }

    /// Speed at `frame` (m/s).
    pub fn speed(&self, frame: u32) -> f64 {
        let Some((first, count)) = self.static_frames else {
            return self.cruise_speed;
        };
        let (f, first, last) = (frame as f64, first as f64, (first + count - 1) as f64);
        let ramp = self.ramp_frames as f64 + 1.0;
        let factor = if f < first {
            ((first - f) / ramp).min(1.0)
        } else if f <= last {
            0.0
        } else {
            ((f - last) / ramp).min(1.0)
        };
        self.cruise_speed * factor
    }

    /// Distance travelled along the road at `frame` (trapezoidal sum of the speeds).
    pub fn distance(&self, frame: u32) -> f64 {
        (0..frame).map(|k| 0.5 * (self.speed(k) + self.speed(k + 1)) * FRAME_INTERVAL_S).sum()
    }

    /// The camera-to-world pose at `frame`.
    ///
    /// # Formula
    /// ```text
    /// s = distance(frame); w = 2 pi / weave_period
    /// centre = (lane_x + A sin(w s + phase), -1.65, s)
    /// yaw = A w cos(w s + phase)             (the heading of the weave, small-angle)
    /// pitch = 0.004 sin(2 pi s / 13 m)       (suspension)
    /// pose = [Ry(yaw) Rx(pitch) | centre]
    /// ```
    pub fn pose(&self, frame: u32) -> Pose {
        let s = self.distance(frame);
        let w = std::f64::consts::TAU / self.weave_period;
        let (sin_w, cos_w) = sin_cos(w * s + self.weave_phase);
        let x = self.lane_x + self.weave_amplitude * sin_w;
        let yaw = self.weave_amplitude * w * cos_w;
        let pitch = 0.004 * sin_cos(std::f64::consts::TAU * s / 13.0).0;
        Pose::from_yaw_pitch(yaw, pitch, Vec3::new(x, -CAMERA_HEIGHT_M, s))
    }
}
