//! Surface colours: the procedural textures of every material, the sun light and the sky.
//!
//! Shading is Lambertian (view-independent), so a static surface point has the same colour in
//! every frame up to the texture band limit; that keeps the photometric assumption of the
//! training losses true except where the dataset breaks it on purpose (moving objects,
//! occlusions, exposure changes).

use crate::data::math::Vec3;
use crate::data::scene::{Material, layout};
use crate::data::texture::{fbm2, fbm3};

/// Direction towards the sun (world, y down), not normalised.
const SUN: Vec3 = Vec3::new(0.45, -0.8, 0.35);
/// Ambient share of the light.
const AMBIENT: f64 = 0.55;

/// A surface point to be shaded.
pub struct SurfacePoint {
    /// Point in the object's own (frame-0) coordinates: textures stick to moving objects.
    pub local: Vec3,
    /// Unit normal.
    pub normal: Vec3,
    /// Size of one ground-truth pixel on the surface, metres (the texture band limit).
    pub footprint: f64,
}

fn lambert(albedo: [f64; 3], normal: Vec3) -> [f64; 3] {
    let sun = SUN * (1.0 / SUN.length());
    let light = AMBIENT + (1.0 - AMBIENT) * normal.dot(sun).max(0.0);
    albedo.map(|c| (c * light).clamp(0.0, 1.0))
}

fn scale(c: [f64; 3], s: f64) -> [f64; 3] {
    c.map(|v| v * s)
}

fn grey(g: f64) -> [f64; 3] {
    [g, g, g]
}

/// Fractional part in [0, 1).
fn frac(x: f64) -> f64 {
    x - x.floor()
}

/// Albedo of the road plane (y = 0) at world (x, z).
fn ground_albedo(seed: u64, x: f64, z: f64, fp: f64) -> [f64; 3] {
    let coarse = fbm2(seed, x, z, 4.0, 10, fp);
    let grain = fbm2(seed ^ 0x55, x, z, 0.3, 6, fp);
    if (layout::ROAD_LEFT..=layout::ROAD_RIGHT).contains(&x) {
        let marking = (x.abs() < 0.075 && frac(z / 9.0) < 1.0 / 3.0)
            || ((x + 3.6).abs() < 0.06 || (x + 3.4).abs() < 0.06)
            || (3.35..=3.5).contains(&x)
            || (-7.0..=-6.85).contains(&x);
        if marking {
            return grey(0.80 + 0.06 * grain);
        }
        let g = 0.31 + 0.07 * coarse + 0.06 * grain;
        return [g, g, g * 1.03];
    }
    let in_parking =
        (layout::ROAD_RIGHT..=5.5).contains(&x) || (-9.0..=layout::ROAD_LEFT).contains(&x);
    if in_parking {
        if frac(z / 6.0) < 0.02 {
            return grey(0.75);
        }
        let g = 0.25 + 0.06 * coarse + 0.05 * grain;
        return grey(g);
    }
    let on_sidewalk =
        (5.5..=layout::SIDEWALK_RIGHT).contains(&x) || (layout::SIDEWALK_LEFT..=-9.0).contains(&x);
    if on_sidewalk {
        if (5.5..5.75).contains(&x) || (-9.25..-9.0).contains(&x) {
            return grey(0.68 + 0.05 * grain);
        }
        let seam = frac(x / 0.5) < 0.06 || frac(z / 0.5) < 0.06;
        let g = if seam { 0.38 } else { 0.56 + 0.07 * coarse + 0.05 * grain };
        return [g, g * 0.98, g * 0.94];
    }
    // Verges between and behind the buildings: grass and dirt.
    let t = 0.5 + 0.5 * coarse;
    [0.22 + 0.12 * t + 0.05 * grain, 0.30 + 0.08 * t + 0.05 * grain, 0.14 + 0.05 * grain]
}

/// Albedo of a primitive's material at a surface point.
fn material_albedo(material: Material, p: &SurfacePoint) -> [f64; 3] {
    let q = [p.local.x, p.local.y, p.local.z];
    let fp = p.footprint;
    match material {
        Material::Facade { base, seed } => {
            // Facade coordinates: along the wall and height above the road.
            let along = if p.normal.x.abs() > 0.5 { p.local.z } else { p.local.x };
            let height = -p.local.y;
            let wall = 1.0 + 0.22 * fbm2(seed, along, height, 3.0, 9, fp);
            let (fa, fh) = (along.rem_euclid(2.6), height.rem_euclid(3.0));
            let in_window = height > 3.0 && (0.7..1.9).contains(&fa) && (0.9..2.3).contains(&fh);
            if in_window {
                let edge = (fa - 0.7).min(1.9 - fa).min(fh - 0.9).min(2.3 - fh);
                if edge < 0.08 {
                    return grey(0.85);
                }
                let g = 0.17 + 0.08 * fbm2(seed ^ 7, along, height, 1.5, 6, fp);
                return [g * 0.8, g * 0.9, g * 1.15];
            }
            if (fh - 0.2).abs() < 0.1 && height > 3.0 {
                return scale(base, 0.7);
            }
            scale(base, wall)
        }
        Material::Pole => grey(0.46 * (1.0 + 0.15 * fbm3(11, q, 0.5, 5, fp))),
        Material::Bark => {
            let s = 1.0 + 0.35 * fbm3(12, [q[0], q[1] * 0.25, q[2]], 0.2, 5, fp);
            scale([0.33, 0.24, 0.16], s)
        }
        Material::Foliage { seed } => {
            let t = 0.5 + 0.5 * fbm3(seed, q, 1.0, 8, fp);
            scale([0.20, 0.40, 0.13], 0.45 + 1.0 * t)
        }
        Material::CarBody { base, seed } => {
            let s = 0.88 + 0.14 * fbm3(seed, q, 0.8, 6, fp);
            let low = -p.local.y < 0.45;
            scale(base, if low { 0.55 * s } else { s })
        }
        Material::Glass => {
            let g = 0.12 + 0.1 * (0.5 + 0.5 * fbm3(13, q, 0.6, 5, fp));
            [g * 0.85, g * 0.95, g * 1.1]
        }
        Material::Tyre => grey(0.06 + 0.03 * fbm3(14, q, 0.2, 3, fp)),
    }
}

/// Shaded colour of a primitive's surface point.
pub fn shade(material: Material, p: &SurfacePoint) -> [f64; 3] {
    lambert(material_albedo(material, p), p.normal)
}

/// Shaded colour of the road plane at world (x, z).
pub fn shade_ground(seed: u64, x: f64, z: f64, footprint: f64) -> [f64; 3] {
    lambert(ground_albedo(seed, x, z, footprint), Vec3::new(0.0, -1.0, 0.0))
}

/// LiDAR reflectance of a colour (its luminance).
pub fn reflectance(colour: [f64; 3]) -> f64 {
    0.299 * colour[0] + 0.587 * colour[1] + 0.114 * colour[2]
}

/// Sky colour in world direction `d` (any length): a horizon-to-zenith gradient with clouds.
/// It depends on the direction only, as for a surface at infinity.
pub fn sky(seed: u64, d: Vec3, angular_footprint: f64) -> [f64; 3] {
    let n = d * (1.0 / d.length());
    let up = (-n.y).max(0.0);
    let t = (up * 3.0).min(1.0);
    let horizon = [0.86, 0.89, 0.93];
    let zenith = [0.38, 0.56, 0.86];
    let base: [f64; 3] = std::array::from_fn(|i| horizon[i] + (zenith[i] - horizon[i]) * t);
    let c = fbm3(seed, [n.x * 6.0, n.y * 12.0, n.z * 6.0], 1.0, 6, angular_footprint * 12.0);
    let cloud = ((c - 0.05) * 2.5).clamp(0.0, 1.0) * (0.3 + 0.7 * t);
    std::array::from_fn(|i| base[i] + (0.97 - base[i]) * cloud)
}
