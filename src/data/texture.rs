//! Seeded procedural textures: value noise and its fractal sum, in f64.
//!
//! A texture is a pure function of (texture seed, surface coordinates in metres). Lattice
//! values come from an integer hash, interpolation uses the quintic fade polynomial, so the
//! values are identical on every IEEE-754 machine. Octaves whose wavelength is below the
//! pixel footprint are faded out ([`fbm2`]'s `footprint`), a band limit that keeps the
//! supersampled image free of texture aliasing.

/// 64-bit integer hash (the splitmix64 finaliser) of a lattice point and a seed.
fn hash(seed: u64, a: i64, b: i64, c: i64) -> u64 {
    let mut h = seed ^ 0x9e37_79b9_7f4a_7c15;
    for v in [a, b, c] {
        h ^= v as u64;
        h = h.wrapping_add(0x9e37_79b9_7f4a_7c15);
        h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        h ^= h >> 31;
    }
    h
}

/// A lattice value in `[-1, 1)`.
fn lattice(seed: u64, a: i64, b: i64, c: i64) -> f64 {
    (hash(seed, a, b, c) >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
}

fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// 2-D value noise in `[-1, 1]` with unit lattice spacing.
pub fn value_noise2(seed: u64, x: f64, y: f64) -> f64 {
    let (fx, fy) = (x.floor(), y.floor());
    let (ix, iy) = (fx as i64, fy as i64);
    let (tx, ty) = (fade(x - fx), fade(y - fy));
    let v00 = lattice(seed, ix, iy, 0);
    let v10 = lattice(seed, ix + 1, iy, 0);
    let v01 = lattice(seed, ix, iy + 1, 0);
    let v11 = lattice(seed, ix + 1, iy + 1, 0);
    lerp(lerp(v00, v10, tx), lerp(v01, v11, tx), ty)
}

/// 3-D value noise in `[-1, 1]` with unit lattice spacing.
pub fn value_noise3(seed: u64, x: f64, y: f64, z: f64) -> f64 {
    let (fx, fy, fz) = (x.floor(), y.floor(), z.floor());
    let (ix, iy, iz) = (fx as i64, fy as i64, fz as i64);
    let (tx, ty, tz) = (fade(x - fx), fade(y - fy), fade(z - fz));
    let mut planes = [0.0; 2];
    for (dz, plane) in planes.iter_mut().enumerate() {
        let k = iz + dz as i64;
        let v00 = lattice(seed, ix, iy, k);
        let v10 = lattice(seed, ix + 1, iy, k);
        let v01 = lattice(seed, ix, iy + 1, k);
        let v11 = lattice(seed, ix + 1, iy + 1, k);
        *plane = lerp(lerp(v00, v10, tx), lerp(v01, v11, tx), ty);
    }
    lerp(planes[0], planes[1], tz)
}

/// Weight of an octave of wavelength `wavelength` for a pixel footprint `footprint` (metres):
/// 1 when the wavelength is at least 4 footprints, 0 below 2, linear in between.
fn octave_weight(wavelength: f64, footprint: f64) -> f64 {
    ((wavelength / footprint - 2.0) * 0.5).clamp(0.0, 1.0)
}

/// Fractal sum of 2-D value noise, roughly in `[-1, 1]`.
///
/// # Formula
/// ```text
/// fbm(x, y) = sum_k w_k 0.5^k noise(seed + k, x 2^k / L, y 2^k / L) / sum_k 0.5^k
/// ```
/// with `L = base_wavelength` and `w_k` the band-limit weight of wavelength `L / 2^k`.
pub fn fbm2(seed: u64, x: f64, y: f64, base_wavelength: f64, octaves: u32, footprint: f64) -> f64 {
    fbm(base_wavelength, octaves, footprint, |k, wavelength| {
        value_noise2(seed.wrapping_add(k as u64), x / wavelength, y / wavelength)
    })
}

/// Fractal sum of 3-D value noise (see [`fbm2`]).
pub fn fbm3(seed: u64, p: [f64; 3], base_wavelength: f64, octaves: u32, footprint: f64) -> f64 {
    fbm(base_wavelength, octaves, footprint, |k, wavelength| {
        value_noise3(
            seed.wrapping_add(k as u64),
            p[0] / wavelength,
            p[1] / wavelength,
            p[2] / wavelength,
        )
    })
}

/// The octave loop shared by [`fbm2`] and [`fbm3`]: `noise(k, wavelength)` is octave `k`.
/// An octave of weight 0 is skipped without halving the wavelength; every later octave then
/// has weight 0 as well, so this only saves work (and keeps the pinned checksums).
fn fbm(base_wavelength: f64, octaves: u32, footprint: f64, noise: impl Fn(u32, f64) -> f64) -> f64 {
    let mut sum = 0.0;
    let mut norm = 0.0;
    let mut amplitude = 1.0;
    let mut wavelength = base_wavelength;
    for k in 0..octaves {
        norm += amplitude;
        let w = octave_weight(wavelength, footprint);
        if w == 0.0 {
            amplitude *= 0.5;
            continue;
        }
        sum += w * amplitude * noise(k, wavelength);
        amplitude *= 0.5;
        wavelength *= 0.5;
    }
    if norm == 0.0 { 0.0 } else { sum / norm }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_bounded_and_seeded() {
        let mut differ = 0;
        for i in 0..500 {
            let (x, y) = (i as f64 * 0.137, i as f64 * 0.291);
            let a = value_noise2(1, x, y);
            assert!((-1.0..=1.0).contains(&a));
            if a != value_noise2(2, x, y) {
                differ += 1;
            }
        }
        assert!(differ > 450);
    }

    #[test]
    fn band_limit_removes_fine_octaves() {
        // With a footprint larger than every wavelength the texture is flat.
        assert_eq!(fbm2(3, 0.3, 0.7, 1.0, 6, 10.0), 0.0);
    }
}
