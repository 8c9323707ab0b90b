//! The analytic scene of a drive: a road plane and a list of boxes, vertical cylinders and
//! spheres, each with a material and a motion.
//!
//! [`build_scene`] is a pure function of (dataset seed, drive). Layout across the road
//! (x, metres; the camera drives in the lane centred at x = 1.75):
//!
//! ```text
//!  facades | sidewalk  | parking | oncoming | overtaking | camera lane | parking | sidewalk | facades
//!  <-13-s  | -12.5..-9 | -9..-7  | -7..-3.5 | -3.5..0    | 0..3.5      | 3.5..5.5| 5.5..9   | 9.5+s->
//! ```
//! Trees and poles stand on the sidewalks; parked cars in the parking strips; moving cars in
//! the three lanes: oncoming traffic, faster cars overtaking the camera, and (in some drives)
//! one car ahead of the camera moving with exactly the camera's velocity.

use crate::data::camera::CameraPath;
use crate::data::math::Vec3;
use crate::data::spec::SequenceSpec;
use crate::determinism::{SeedRng, rng, uniform_f64};

/// The surface appearance of a primitive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Material {
    /// Facade with a base colour and a window grid.
    Facade {
        /// Base colour (RGB in [0, 1]).
        base: [f64; 3],
        /// Texture seed.
        seed: u64,
    },
    /// Painted metal pole.
    Pole,
    /// Tree bark.
    Bark,
    /// Tree canopy.
    Foliage {
        /// Texture seed.
        seed: u64,
    },
    /// Car paint.
    CarBody {
        /// Paint colour.
        base: [f64; 3],
        /// Texture seed.
        seed: u64,
    },
    /// Car windows.
    Glass,
    /// Tyres.
    Tyre,
}

/// A shape in the object's frame-0 position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Axis-aligned box.
    Box {
        /// Minimum corner.
        min: Vec3,
        /// Maximum corner.
        max: Vec3,
    },
    /// Cylinder with a vertical (y) axis through (x, z), from `y_top` to `y_bottom`.
    Cylinder {
        /// Axis x.
        x: f64,
        /// Axis z.
        z: f64,
        /// Radius.
        radius: f64,
        /// Top (smaller y).
        y_top: f64,
        /// Bottom (larger y).
        y_bottom: f64,
    },
    /// Sphere.
    Sphere {
        /// Centre.
        centre: Vec3,
        /// Radius.
        radius: f64,
    },
}

impl Shape {
    /// The axis-aligned bounding box `(min, max)`.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            Shape::Box { min, max } => (min, max),
            Shape::Cylinder { x, z, radius, y_top, y_bottom } => (
                Vec3::new(x - radius, y_top, z - radius),
                Vec3::new(x + radius, y_bottom, z + radius),
            ),
            Shape::Sphere { centre, radius } => {
                let r = Vec3::new(radius, radius, radius);
                (centre - r, centre + r)
            }
        }
    }
}

/// How an object moves over the frames of a drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// Part of the static world.
    Static,
    /// Constant velocity (m/s) in world coordinates.
    Linear(Vec3),
    /// Moves with exactly the camera's translation (it is static relative to the camera
    /// up to the camera's rotation).
    WithCamera,
}

/// One primitive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Object {
    /// Geometry at frame 0.
    pub shape: Shape,
    /// Appearance.
    pub material: Material,
    /// Motion.
    pub motion: Motion,
}

/// Everything needed to render any frame of one drive.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The camera trajectory.
    pub camera: CameraPath,
    /// All primitives except the road plane.
    pub objects: Vec<Object>,
    /// Seed of the road and sidewalk textures.
    pub ground_seed: u64,
    /// Seed of the cloud texture.
    pub sky_seed: u64,
}

/// Road boundaries and strips (x, metres).
pub mod layout {
    /// Left edge of the oncoming lane.
    pub const ROAD_LEFT: f64 = -7.0;
    /// Right edge of the camera lane.
    pub const ROAD_RIGHT: f64 = 3.5;
    /// Oncoming lane centre.
    pub const ONCOMING_X: f64 = -5.25;
    /// Overtaking lane centre.
    pub const OVERTAKING_X: f64 = -1.75;
    /// Right parking strip: 3.5..5.5.
    pub const PARK_RIGHT_X: f64 = 4.5;
    /// Left parking strip: -9..-7.
    pub const PARK_LEFT_X: f64 = -8.0;
    /// Outer edge of the right sidewalk.
    pub const SIDEWALK_RIGHT: f64 = 9.0;
    /// Outer edge of the left sidewalk.
    pub const SIDEWALK_LEFT: f64 = -12.5;
}

const FACADE_COLOURS: [[f64; 3]; 6] = [
    [0.72, 0.66, 0.55],
    [0.62, 0.42, 0.35],
    [0.80, 0.78, 0.72],
    [0.50, 0.52, 0.55],
    [0.70, 0.58, 0.40],
    [0.45, 0.38, 0.33],
];

const CAR_COLOURS: [[f64; 3]; 7] = [
    [0.75, 0.08, 0.06],
    [0.10, 0.20, 0.55],
    [0.85, 0.85, 0.85],
    [0.12, 0.12, 0.13],
    [0.55, 0.57, 0.60],
    [0.20, 0.40, 0.22],
    [0.85, 0.62, 0.10],
];

fn range(r: &mut SeedRng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * uniform_f64(r)
}

fn pick<T: Copy>(r: &mut SeedRng, items: &[T]) -> T {
    items[((uniform_f64(r) * items.len() as f64) as usize).min(items.len() - 1)]
}

fn texture_seed(r: &mut SeedRng) -> u64 {
    use rand_chacha::rand_core::Rng;
    r.next_u64()
}

/// Pushes a car (body, cabin, four tyres) centred at (x, z) with length along z.
fn push_car(objects: &mut Vec<Object>, r: &mut SeedRng, x: f64, z: f64, motion: Motion) {
    let length = range(r, 3.9, 4.7);
    let width = range(r, 1.7, 1.9);
    let body_top = -range(r, 0.95, 1.1);
    let cabin_top = body_top - range(r, 0.4, 0.55);
    let base = pick(r, &CAR_COLOURS);
    let seed = texture_seed(r);
    let (hl, hw) = (0.5 * length, 0.5 * width);
    let body = Material::CarBody { base, seed };
    let mut push = |min: Vec3, max: Vec3, material: Material| {
        objects.push(Object { shape: Shape::Box { min, max }, material, motion });
    };
    push(Vec3::new(x - hw, body_top, z - hl), Vec3::new(x + hw, -0.25, z + hl), body);
    let cabin_back = z - hl + 0.25 * length;
    let cabin_front = z + hl - 0.3 * length;
    push(
        Vec3::new(x - hw + 0.1, cabin_top, cabin_back),
        Vec3::new(x + hw - 0.1, body_top, cabin_front),
        Material::Glass,
    );
    for (dx, dz) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let cx = x + dx * (hw - 0.2);
        let cz = z + dz * (hl - 0.75);
        push(
            Vec3::new(cx - 0.15, -0.62, cz - 0.31),
            Vec3::new(cx + 0.15, 0.0, cz + 0.31),
            Material::Tyre,
        );
    }
}

/// Buildings along one side between `z_start` and `z_end`. `side` is +1 (right) or -1.
fn push_facades(objects: &mut Vec<Object>, r: &mut SeedRng, side: f64, z_start: f64, z_end: f64) {
    let mut z = z_start;
    while z < z_end {
        let length = range(r, 8.0, 25.0);
        let setback = range(r, 0.0, 6.0);
        let height = range(r, 6.0, 18.0);
        let near = if side > 0.0 { 9.5 + setback } else { -13.0 - setback };
        let far = near + side * 12.0;
        let (x0, x1) = if side > 0.0 { (near, far) } else { (far, near) };
        let material = Material::Facade { base: pick(r, &FACADE_COLOURS), seed: texture_seed(r) };
        objects.push(Object {
            shape: Shape::Box {
                min: Vec3::new(x0, -height, z),
                max: Vec3::new(x1, 0.0, z + length),
            },
            material,
            motion: Motion::Static,
        });
        z += length;
        if uniform_f64(r) < 0.3 {
            z += range(r, 2.0, 8.0);
        }
    }
}

/// Poles and trees along one side.
fn push_street_furniture(objects: &mut Vec<Object>, r: &mut SeedRng, side: f64, z0: f64, z1: f64) {
    let pole_x = if side > 0.0 { 5.9 } else { -9.4 };
    let tree_x = if side > 0.0 { 7.4 } else { -11.0 };
    let mut z = z0 + range(r, 0.0, 15.0);
    while z < z1 {
        let height = range(r, 4.5, 6.5);
        objects.push(Object {
            shape: Shape::Cylinder {
                x: pole_x,
                z,
                radius: range(r, 0.07, 0.12),
                y_top: -height,
                y_bottom: 0.0,
            },
            material: Material::Pole,
            motion: Motion::Static,
        });
        z += range(r, 15.0, 35.0);
    }
    let mut z = z0 + range(r, 0.0, 10.0);
    while z < z1 {
        let trunk = range(r, 2.0, 3.0);
        let radius = range(r, 1.1, 1.7);
        objects.push(Object {
            shape: Shape::Cylinder {
                x: tree_x,
                z,
                radius: range(r, 0.12, 0.2),
                y_top: -trunk - 0.5,
                y_bottom: 0.0,
            },
            material: Material::Bark,
            motion: Motion::Static,
        });
        objects.push(Object {
            shape: Shape::Sphere { centre: Vec3::new(tree_x, -trunk - 0.8 * radius, z), radius },
            material: Material::Foliage { seed: texture_seed(r) },
            motion: Motion::Static,
        });
        z += range(r, 9.0, 30.0);
    }
}

/// The scene of drive `seq` for dataset seed `seed`.
pub fn build_scene(seed: u64, seq: &SequenceSpec) -> Scene {
    let mut r = rng(seed, "scene", u64::from(seq.index));
    let camera = CameraPath::draw(&mut r, seq);
    let travel = camera.distance(seq.frames.saturating_sub(1));
    let duration = seq.frames as f64 * crate::data::camera::FRAME_INTERVAL_S;
    let (z0, z1) = (-25.0, travel + 100.0);
    let mut objects = Vec::new();
    for side in [1.0, -1.0] {
        push_facades(&mut objects, &mut r, side, z0, z1);
        push_street_furniture(&mut objects, &mut r, side, z0, z1);
    }
    for x in [layout::PARK_RIGHT_X, layout::PARK_LEFT_X] {
        let mut z = z0 + range(&mut r, 0.0, 6.0);
        while z < z1 {
            if uniform_f64(&mut r) < 0.55 {
                push_car(&mut objects, &mut r, x, z, Motion::Static);
            }
            z += range(&mut r, 5.5, 9.0);
        }
    }
    // Oncoming traffic: evenly spaced, all at one speed, starting ahead so they pass by.
    let oncoming_speed = range(&mut r, 8.0, 14.0);
    let mut z = range(&mut r, 10.0, 40.0);
    while z < z1 + oncoming_speed * duration {
        let v = Motion::Linear(Vec3::new(0.0, 0.0, -oncoming_speed));
        push_car(&mut objects, &mut r, layout::ONCOMING_X, z, v);
        z += range(&mut r, 25.0, 70.0);
    }
    // Overtaking cars: faster than the camera's cruise speed, starting behind it.
    let overtake_speed = camera.cruise_speed + range(&mut r, 2.0, 5.0);
    let mut z = -range(&mut r, 8.0, 30.0);
    let catch_up = (overtake_speed - camera.cruise_speed) * duration + 30.0;
    while z > -catch_up {
        let v = Motion::Linear(Vec3::new(0.0, 0.0, overtake_speed));
        push_car(&mut objects, &mut r, layout::OVERTAKING_X, z, v);
        z -= range(&mut r, 30.0, 90.0);
    }
    if seq.events.camera_velocity_car {
        let ahead = range(&mut r, 11.0, 18.0);
        let x0 = camera.pose(0).translation.x;
        push_car(&mut objects, &mut r, x0, ahead, Motion::WithCamera);
    }
    let ground_seed = texture_seed(&mut r);
    Scene { camera, objects, ground_seed, sky_seed: texture_seed(&mut r) }
}
