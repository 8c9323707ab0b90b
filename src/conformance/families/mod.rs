//! The golden cases and the adapters from case data to the pure functions, one file per
//! family. Adapters validate everything read from a file (shapes, channel counts, value
//! ranges the contract requires) and return the crate's error before any tensor function
//! could panic.
//!
//! | module | family |
//! |---|---|
//! | [`depth_repr`] | depth representations |
//! | [`photometric`] | SSIM, photometric error, brightness, DW-SSIM, smoothness |
//! | [`geometry`] | camera geometry and warping |
//! | [`masks`] | occlusion and dynamic-object masks, uncertainty, motion regularisers |
//! | [`metrics`] | the evaluation metrics |
//! | [`loss`] | the pieces the training loss composes |
//! | [`row_loss`] | `row_loss` (family `loss`): a row's whole loss given the networks' maps |

use super::registry::{FunctionSpec, Outputs};
use crate::determinism::{self, SeedRng};
use crate::host::HostTensor;

pub mod depth_repr;
pub mod geometry;
pub mod loss;
pub mod masks;
pub mod metrics;
pub mod photometric;
pub mod row_loss;

/// The seed of every random golden input; it is stated in each random case's id.
pub const GOLDEN_SEED: u64 = 2021;

/// The registered functions of `family` (empty for a family not implemented yet).
pub fn functions(family: &str) -> Vec<FunctionSpec> {
    match family {
        "depth_repr" => depth_repr::functions(),
        "geometry" => geometry::functions(),
        "loss" => loss::functions(),
        "masks" => masks::functions(),
        "metrics" => metrics::functions(),
        "photometric" => photometric::functions(),
        _ => Vec::new(),
    }
}

/// The RNG of one random case: stream `goldens/<function>/<case>` of [`GOLDEN_SEED`].
pub(crate) fn case_rng(function: &str, case: &str) -> SeedRng {
    determinism::rng(GOLDEN_SEED, &format!("goldens/{function}/{case}"), 0)
}

/// A random case's name: `random-seed<GOLDEN_SEED>-<shape tag>`.
pub(crate) fn random_name(tag: &str) -> String {
    format!("random-seed{GOLDEN_SEED}-{tag}")
}

/// A random case's name and the RNG its inputs are drawn from, in order.
pub(crate) fn random_case(function: &str, tag: &str) -> (String, SeedRng) {
    let name = random_name(tag);
    let rng = case_rng(function, &name);
    (name, rng)
}

/// The number of elements of a shape.
pub(crate) fn count(shape: &[usize]) -> usize {
    shape.iter().product()
}

/// Builds an output map from `(name, tensor)` pairs.
pub(crate) fn outputs<const N: usize>(pairs: [(&str, HostTensor); N]) -> Outputs {
    pairs.into_iter().map(|(name, tensor)| (name.to_string(), tensor)).collect()
}
