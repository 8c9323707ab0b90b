//! Determinism primitives: the one RNG type, sub-seed derivation, tensor checksums and
//! checksum manifests.
//!
//! # Rules
//! - All host randomness comes from [`SeedRng`] (ChaCha8). No `thread_rng`, no time, no
//!   process id, no `HashMap` iteration order reaches an output.
//! - A stream of randomness is named by `(run seed, stream name, index)` and created with
//!   [`rng`]. The three parts are hashed with SHA-256 (see [`derive_seed`]), so streams are
//!   independent of each other and of the order in which they are created: the augmentation
//!   of sample 17 in epoch 3 does not depend on how many samples were drawn before it.
//! - Floats are drawn from integers with fixed arithmetic ([`uniform_f64`], [`uniform_f32`]),
//!   so a stream gives the same numbers on every machine. [`standard_normal`] uses `ln`, `cos`
//!   and `sqrt` of the platform's libm; those agree across machines of one kind (one glibc).
//! - A tensor's checksum is SHA-256 over its rank, its dimensions (each as u64 little-endian)
//!   and its elements as f32 little-endian bytes, row-major. Two tensors with equal checksums
//!   are bit-identical, including the sign of zero and NaN payloads.
//! - A [`ChecksumManifest`] maps names to hex checksums in an ordered map, so its JSON is the
//!   same on every run.

use std::collections::BTreeMap;

use burn::tensor::Tensor;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The one RNG type for all host randomness.
pub type SeedRng = ChaCha8Rng;

/// Domain separator of the seed derivation; changing it changes every stream.
const SEED_DOMAIN: &[u8] = b"monodepth-repro/seed/v1";

/// The 32-byte ChaCha8 seed of the stream `(run_seed, stream, index)`.
///
/// # Formula
/// ```text
/// seed = SHA-256( "monodepth-repro/seed/v1" || run_seed as u64 LE
///                 || len(stream) as u64 LE || stream (UTF-8) || index as u64 LE )
/// ```
/// The length prefix keeps `("ab", 1)` and `("a", ...)` from colliding.
pub fn derive_seed(run_seed: u64, stream: &str, index: u64) -> [u8; 32] {
    let mut hasher = Sha256::new();
    hasher.update(SEED_DOMAIN);
    hasher.update(run_seed.to_le_bytes());
    hasher.update((stream.len() as u64).to_le_bytes());
    hasher.update(stream.as_bytes());
    hasher.update(index.to_le_bytes());
    hasher.finalize().into()
}

/// A fresh RNG for the stream `(run_seed, stream, index)`.
pub fn rng(run_seed: u64, stream: &str, index: u64) -> SeedRng {
    SeedRng::from_seed(derive_seed(run_seed, stream, index))
}

/// A uniform draw in `[0, 1)` with 53 random bits.
pub fn uniform_f64(rng: &mut SeedRng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform draw in `[0, 1)` with 24 random bits (every value exactly representable).
pub fn uniform_f32(rng: &mut SeedRng) -> f32 {
    (rng.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// A uniform draw in `[lo, hi)`, computed in f64 and rounded once to f32.
pub fn uniform_range_f32(rng: &mut SeedRng, lo: f32, hi: f32) -> f32 {
    (lo as f64 + (hi as f64 - lo as f64) * uniform_f64(rng)) as f32
}

/// A standard normal draw (Box-Muller, one value per two uniforms).
pub fn standard_normal(rng: &mut SeedRng) -> f64 {
    // 1 - u lies in (0, 1], so the logarithm is finite.
    let u1 = 1.0 - uniform_f64(rng);
    let u2 = uniform_f64(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// `count` uniform f32 values in `[lo, hi)`.
pub fn uniform_vec(rng: &mut SeedRng, count: usize, lo: f32, hi: f32) -> Vec<f32> {
    (0..count).map(|_| uniform_range_f32(rng, lo, hi)).collect()
}

/// Hex SHA-256 of a row-major f32 array of the given shape (see the module rules).
pub fn checksum_f32(shape: &[usize], data: &[f32]) -> String {
    let mut hasher = Sha256::new();
    hasher.update((shape.len() as u64).to_le_bytes());
    for &dim in shape {
        hasher.update((dim as u64).to_le_bytes());
    }
    for value in data {
        hasher.update(value.to_le_bytes());
    }
    hex(&hasher.finalize())
}

/// Hex SHA-256 of a float tensor (its values are read back to the host).
///
/// # Panics
/// If the tensor's elements cannot be read as f32.
pub fn tensor_checksum<const D: usize>(tensor: &Tensor<D>) -> String {
    let shape = tensor.dims().to_vec();
    let data = tensor
        .to_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("tensor_checksum: a float tensor converts to f32");
    checksum_f32(&shape, &data)
}

/// Hex SHA-256 of raw bytes (files, JSON).
pub fn checksum_bytes(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write;
    bytes.iter().fold(String::with_capacity(2 * bytes.len()), |mut out, byte| {
        let _ = write!(out, "{byte:02x}");
        out
    })
}

/// Named checksums in a fixed (lexicographic) order.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ChecksumManifest {
    /// Name to hex SHA-256.
    pub entries: BTreeMap<String, String>,
}

impl ChecksumManifest {
    /// Records `checksum` under `name`, replacing an earlier entry of that name.
    pub fn insert(&mut self, name: impl Into<String>, checksum: impl Into<String>) {
        self.entries.insert(name.into(), checksum.into());
    }

    /// The checksum recorded under `name`.
    pub fn get(&self, name: &str) -> Option<&str> {
        self.entries.get(name).map(String::as_str)
    }

    /// Names whose checksums differ between `self` and `other`, or that only one of them has.
    pub fn differences(&self, other: &ChecksumManifest) -> Vec<String> {
        let mut names: Vec<String> = self
            .entries
            .iter()
            .filter(|(name, sum)| other.get(name) != Some(sum.as_str()))
            .map(|(name, _)| name.clone())
            .collect();
        names.extend(other.entries.keys().filter(|name| self.get(name).is_none()).cloned());
        names.sort();
        names
    }
}
