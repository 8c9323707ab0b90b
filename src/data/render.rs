//! The f64 CPU ray caster: renders one frame of a drive from its analytic scene.
//!
//! # Sampling
//! The scene is sampled once per ground-truth pixel centre (ground truth has
//! [`GT_SCALE`](crate::data::spec::GT_SCALE) = 2 times the input resolution), on a grid
//! extended by one sample on every side. With the integer-pixel-centre convention, input
//! pixel `(u, v)` and ground-truth pixel `(2u, 2v)` lie on the same ray, so:
//! - ground-truth depth and masks are the pixel-centre samples (no filtering: exact depth);
//! - the RGB image is the 3x3 tent filter `[1 2 1]/4 x [1 2 1]/4` of the samples around
//!   `(2u, 2v)`: 2x2 supersampling with a tent reconstruction filter (anti-aliasing);
//! - textures are band-limited to the ground-truth pixel footprint (see
//!   [`crate::data::texture`]).
//!
//! Surfaces between [`FOG_START_M`] and [`MAX_DEPTH_M`] blend into the sky; beyond
//! [`MAX_DEPTH_M`] a pixel is sky and its depth is invalid (0), like KITTI's 80 m cap.

use crate::data::camera::{Exposure, Intrinsics};
use crate::data::lidar::{LidarReturn, scan};
use crate::data::math::{Pose, Vec3};
use crate::data::scene::{Motion, Object, Scene, Shape};
use crate::data::shading::{SurfacePoint, reflectance, shade, shade_ground, sky};

/// Depth beyond which a pixel is sky and its ground truth invalid.
pub const MAX_DEPTH_M: f64 = 80.0;
/// Depth where surfaces start to blend into the sky colour (aerial perspective).
pub const FOG_START_M: f64 = 72.0;
/// Nearest hit distance along the z = 1 ray.
const NEAR_M: f64 = 0.05;
/// Side of a culling tile, in samples.
const TILE: usize = 8;

/// What the ray through one sample hit.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Camera-space depth (z) of the hit, 0 for sky or beyond [`MAX_DEPTH_M`].
    pub depth: f64,
    /// Shaded colour before exposure, in [0, 1].
    pub colour: [f64; 3],
    /// True when the hit belongs to a moving object.
    pub moving: bool,
    /// LiDAR reflectance of the hit surface.
    pub reflectance: f64,
}

/// A primitive placed at one frame.
#[derive(Debug, Clone, Copy)]
struct Instance {
    shape: Shape,
    object: Object,
    /// World translation of this frame relative to frame 0 (texture coordinates are local).
    offset: Vec3,
}

fn translate(shape: Shape, o: Vec3) -> Shape {
    match shape {
        Shape::Box { min, max } => Shape::Box { min: min + o, max: max + o },
        Shape::Cylinder { x, z, radius, y_top, y_bottom } => Shape::Cylinder {
            x: x + o.x,
            z: z + o.z,
            radius,
            y_top: y_top + o.y,
            y_bottom: y_bottom + o.y,
        },
        Shape::Sphere { centre, radius } => Shape::Sphere { centre: centre + o, radius },
    }
}

/// Ray `o + t d` against a shape: the nearest `t > NEAR_M` and the unit normal there.
fn intersect(shape: &Shape, o: Vec3, d: Vec3) -> Option<(f64, Vec3)> {
    match *shape {
        Shape::Box { min, max } => {
            let mut t_enter = f64::NEG_INFINITY;
            let mut t_exit = f64::INFINITY;
            let mut axis = 0;
            let (oa, da, lo, hi) =
                ([o.x, o.y, o.z], [d.x, d.y, d.z], [min.x, min.y, min.z], [max.x, max.y, max.z]);
            for k in 0..3 {
                if da[k] == 0.0 {
                    if oa[k] < lo[k] || oa[k] > hi[k] {
                        return None;
                    }
                    continue;
                }
                let inv = 1.0 / da[k];
                let (mut t0, mut t1) = ((lo[k] - oa[k]) * inv, (hi[k] - oa[k]) * inv);
                if t0 > t1 {
                    std::mem::swap(&mut t0, &mut t1);
                }
                if t0 > t_enter {
                    t_enter = t0;
                    axis = k;
                }
                t_exit = t_exit.min(t1);
            }
            if t_enter > t_exit || t_enter <= NEAR_M {
                return None;
            }
            let sign = if [d.x, d.y, d.z][axis] > 0.0 { -1.0 } else { 1.0 };
            let mut n = [0.0; 3];
            n[axis] = sign;
            Some((t_enter, Vec3::new(n[0], n[1], n[2])))
        }
        Shape::Cylinder { x, z, radius, y_top, y_bottom } => {
            let (px, pz) = (o.x - x, o.z - z);
            let a = d.x * d.x + d.z * d.z;
            let b = px * d.x + pz * d.z;
            let c = px * px + pz * pz - radius * radius;
            let disc = b * b - a * c;
            if a == 0.0 || disc < 0.0 {
                return None;
            }
            let t = (-b - disc.sqrt()) / a;
            if t <= NEAR_M {
                return None;
            }
            let y = o.y + t * d.y;
            if y < y_top || y > y_bottom {
                return None;
            }
            let inv_r = 1.0 / radius;
            Some((t, Vec3::new((px + t * d.x) * inv_r, 0.0, (pz + t * d.z) * inv_r)))
        }
        Shape::Sphere { centre, radius } => {
            let p = o - centre;
            let a = d.dot(d);
            let b = p.dot(d);
            let c = p.dot(p) - radius * radius;
            let disc = b * b - a * c;
            if disc < 0.0 {
                return None;
            }
            let t = (-b - disc.sqrt()) / a;
            if t <= NEAR_M {
                return None;
            }
            Some((t, (p + d * t) * (1.0 / radius)))
        }
    }
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// One frame's scene, placed and culled for one camera.
pub struct FrameScene<'a> {
    scene: &'a Scene,
    pose: Pose,
    intrinsics: Intrinsics,
    instances: Vec<Instance>,
    /// Per tile of the extended sample grid: indices into `instances`.
    tiles: Vec<Vec<u32>>,
    tiles_x: usize,
    sky_seed: u64,
}

impl<'a> FrameScene<'a> {
    /// Places the objects of `scene` at `frame` and bins them for `intrinsics` (the
    /// ground-truth camera). The sample grid spans `u, v` from -1 to W and H inclusive.
    pub fn new(scene: &'a Scene, frame: u32, intrinsics: Intrinsics, sky_seed: u64) -> Self {
        let pose = scene.camera.pose(frame);
        let world_to_cam = pose.inverse();
        let t = frame as f64 * crate::data::camera::FRAME_INTERVAL_S;
        let camera_offset = pose.translation - scene.camera.pose(0).translation;
        let grid_w = intrinsics.width as usize + 2;
        let grid_h = intrinsics.height as usize + 2;
        let tiles_x = grid_w.div_ceil(TILE);
        let tiles_y = grid_h.div_ceil(TILE);
        let mut tiles = vec![Vec::new(); tiles_x * tiles_y];
        let mut instances = Vec::new();
        for object in &scene.objects {
            let offset = match object.motion {
                Motion::Static => Vec3::default(),
                Motion::Linear(v) => v * t,
                Motion::WithCamera => camera_offset,
            };
            let shape = translate(object.shape, offset);
            let (lo, hi) = shape.bounds();
            let mut z_min = f64::INFINITY;
            let mut all_in_front = true;
            let mut any_in_front = false;
            let (mut u0, mut u1, mut v0, mut v1) =
                (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..8 {
                let corner = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                let c = world_to_cam.transform_point(corner);
                z_min = z_min.min(c.z);
                if c.z < NEAR_M {
                    all_in_front = false;
                    continue;
                }
                any_in_front = true;
                let u = intrinsics.fx * c.x / c.z + intrinsics.cx;
                let v = intrinsics.fy * c.y / c.z + intrinsics.cy;
                u0 = u0.min(u);
                u1 = u1.max(u);
                v0 = v0.min(v);
                v1 = v1.max(v);
            }
            if !any_in_front || z_min > MAX_DEPTH_M {
                continue;
            }
            // Grid index = pixel coordinate + 1.
            let (c0, c1, r0, r1) = if all_in_front {
                let c0 = (u0.floor() + 1.0).max(0.0);
                let c1 = (u1.ceil() + 1.0).min(grid_w as f64 - 1.0);
                let r0 = (v0.floor() + 1.0).max(0.0);
                let r1 = (v1.ceil() + 1.0).min(grid_h as f64 - 1.0);
                if c0 > c1 || r0 > r1 {
                    // Outside the image: still needed by LiDAR rays beyond the image.
                    instances.push(Instance { shape, object: *object, offset });
                    continue;
                }
                (c0 as usize, c1 as usize, r0 as usize, r1 as usize)
            } else {
                (0, grid_w - 1, 0, grid_h - 1)
            };
            let index = instances.len() as u32;
            instances.push(Instance { shape, object: *object, offset });
            for ty in r0 / TILE..=r1 / TILE {
                for tx in c0 / TILE..=c1 / TILE {
                    tiles[ty * tiles_x + tx].push(index);
                }
            }
        }
        FrameScene { scene, pose, intrinsics, instances, tiles, tiles_x, sky_seed }
    }

    /// The camera-to-world pose of this frame.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Casts the ray through ground-truth pixel `(u, v)`; `u, v` in -1..=W and -1..=H use the
    /// culling tiles, any other position tests every primitive.
    pub fn sample(&self, u: f64, v: f64) -> Sample {
        let grid = (u + 1.0, v + 1.0);
        let (gw, gh) = (self.intrinsics.width as f64 + 2.0, self.intrinsics.height as f64 + 2.0);
        let inside = grid.0 >= 0.0 && grid.1 >= 0.0 && grid.0 < gw && grid.1 < gh;
        if inside {
            let tile = (grid.1 as usize / TILE) * self.tiles_x + grid.0 as usize / TILE;
            self.cast(u, v, self.tiles[tile].iter().map(|&i| &self.instances[i as usize]))
        } else {
            self.cast(u, v, self.instances.iter())
        }
    }

    fn cast<'b>(&self, u: f64, v: f64, candidates: impl Iterator<Item = &'b Instance>) -> Sample {
        let k = &self.intrinsics;
        let ray_cam = k.ray(u, v);
        let d = self.pose.rotate(ray_cam);
        let o = self.pose.translation;
        let mut best_t = f64::INFINITY;
        let mut best: Option<(&Instance, Vec3)> = None;
        for instance in candidates {
            if let Some((t, n)) = intersect(&instance.shape, o, d)
                && t < best_t
            {
                best_t = t;
                best = Some((instance, n));
            }
        }
        let ground_t = if d.y > 0.0 { -o.y / d.y } else { f64::INFINITY };
        let ray_len = d.length();
        let sky_colour = || sky(self.sky_seed, d, 1.0 / k.fx);
        let (t, colour, moving) = if ground_t < best_t {
            let p = o + d * ground_t;
            let cos = (d.y / ray_len).abs().max(0.125);
            let fp = ground_t * ray_len / k.fx / cos;
            (ground_t, shade_ground(self.scene.ground_seed, p.x, p.z, fp), false)
        } else if let Some((instance, n)) = best {
            let p = o + d * best_t;
            let cos = (d.dot(n) / ray_len).abs().max(0.125);
            let fp = best_t * ray_len / k.fx / cos;
            let point = SurfacePoint { local: p - instance.offset, normal: n, footprint: fp };
            let moving = !matches!(instance.object.motion, Motion::Static);
            (best_t, shade(instance.object.material, &point), moving)
        } else {
            return Sample { depth: 0.0, colour: sky_colour(), moving: false, reflectance: 0.0 };
        };
        // The ray has z = 1 in camera coordinates, so t is the depth.
        if t > MAX_DEPTH_M {
            return Sample { depth: 0.0, colour: sky_colour(), moving: false, reflectance: 0.0 };
        }
        let fog = smoothstep(FOG_START_M, MAX_DEPTH_M, t);
        let colour = if fog > 0.0 {
            let s = sky_colour();
            std::array::from_fn(|i| colour[i] + (s[i] - colour[i]) * fog)
        } else {
            colour
        };
        Sample { depth: t, colour, moving, reflectance: reflectance(colour) }
    }
}

/// One rendered frame, before encoding.
#[derive(Debug, Clone)]
pub struct RenderedFrame {
    /// Input-resolution RGB, row-major, 8-bit after exposure.
    pub rgb: Vec<[u8; 3]>,
    /// Input width and height.
    pub size: (u32, u32),
    /// Ground-truth depth (camera z, metres; 0 = invalid), `2W x 2H`, row-major.
    pub depth_gt: Vec<f64>,
    /// Moving-object mask at ground-truth resolution (pixel-centre samples).
    pub moving_gt: Vec<bool>,
    /// Moving-object mask at input resolution: true if any sample of the pixel's tent
    /// filter hit a moving object (conservative at object borders).
    pub moving: Vec<bool>,
    /// LiDAR reflectance at ground-truth resolution.
    pub reflectance_gt: Vec<f64>,
    /// The camera-to-world pose.
    pub pose: Pose,
    /// The exposure applied.
    pub exposure: Exposure,
    /// LiDAR returns (see [`crate::data::lidar`]).
    pub lidar: Vec<LidarReturn>,
}

/// Quantises a colour in [0, 1] to 8 bits (round half away from zero).
fn to_u8(c: f64) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Renders `frame` of `scene` at input size `width x height` with ground truth at twice
/// that size.
pub fn render_frame(
    scene: &Scene,
    frame: u32,
    width: u32,
    height: u32,
    exposure: Exposure,
) -> RenderedFrame {
    let gt = Intrinsics::for_size(2 * width, 2 * height);
    let fs = FrameScene::new(scene, frame, gt, scene.sky_seed);
    let (gw, gh) = (gt.width as usize + 2, gt.height as usize + 2);
    let mut grid = Vec::with_capacity(gw * gh);
    for j in 0..gh {
        for i in 0..gw {
            grid.push(fs.sample(i as f64 - 1.0, j as f64 - 1.0));
        }
    }
    let (w, h) = (width as usize, height as usize);
    let (gtw, gth) = (gt.width as usize, gt.height as usize);
    let mut depth_gt = Vec::with_capacity(gtw * gth);
    let mut moving_gt = Vec::with_capacity(gtw * gth);
    let mut reflectance_gt = Vec::with_capacity(gtw * gth);
    for j in 0..gth {
        for i in 0..gtw {
            let s = &grid[(j + 1) * gw + i + 1];
            depth_gt.push(s.depth);
            moving_gt.push(s.moving);
            reflectance_gt.push(s.reflectance);
        }
    }
    const TENT: [f64; 3] = [0.25, 0.5, 0.25];
    let mut rgb = Vec::with_capacity(w * h);
    let mut moving = Vec::with_capacity(w * h);
    for v in 0..h {
        for u in 0..w {
            let mut c = [0.0; 3];
            let mut any_moving = false;
            for (b, wb) in TENT.iter().enumerate() {
                for (a, wa) in TENT.iter().enumerate() {
                    // Sample (2u + a - 1, 2v + b - 1) sits at grid index (2u + a, 2v + b).
                    let s = &grid[(2 * v + b) * gw + 2 * u + a];
                    let weight = wa * wb;
                    for (acc, value) in c.iter_mut().zip(s.colour) {
                        *acc += weight * value;
                    }
                    any_moving |= s.moving;
                }
            }
            rgb.push(c.map(|x| to_u8(exposure.gain * x + exposure.bias)));
            moving.push(any_moving);
        }
    }
    RenderedFrame {
        rgb,
        size: (width, height),
        depth_gt,
        moving_gt,
        moving,
        reflectance_gt,
        pose: fs.pose(),
        exposure,
        lidar: scan(&fs, &grid, gt),
    }
}
