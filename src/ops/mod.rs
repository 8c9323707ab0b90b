//! Pure tensor functions, one family per file.
//!
//! Every function takes owned tensors and plain parameters and returns tensors: no hidden
//! state, no globals, no backend RNG, no device creation (the device comes from an input).
//! Maps stay maps (`[B,1,H,W]`); reductions are separate and named `*_loss`. Contract
//! violations (wrong ranks, mismatched shapes) panic with a message that names the function
//! and the shapes; data read from users is validated before it reaches these functions.
//!
//! # Map
//! | module | what |
//! |---|---|
//! | [`depth_repr`] | depth representations (eqs. 1-3) and the depth-variance regulariser |
//! | [`photometric`] | SSIM and the photometric error, the brightness transform, DW-SSIM, smoothness |
//! | [`illumination`] | the illumination axis as the loss composes it: inverted brightness, regulariser, DW-SSIM error |
//! | [`geometry`] | rotations, transforms, backprojection, projection, sampling, the inverse warp |
//! | [`masks`] | min reprojection, auto-mask, depth consistency, uncertainty, motion regularisers |
//! | [`sources`] | per-pixel reductions over the sources under the depth-consistency mask |
//! | [`metrics`] | the Eigen protocol's mask, median scaling and seven errors |
//! | [`reduce`] | deterministic full reductions |
//! | `check` | the shape assertions shared by the functions (private) |
//! | [`photometric_kernel`] | the photometric error as one fused pass with its own backward; tested against the composition and benched, not used by training (it measured no gain in the step, docs/notes.md 2026-12-17); kept as the starting point of the fused kernels of the speed work |

mod check;
pub mod depth_repr;
pub mod geometry;
pub mod illumination;
pub mod masks;
pub mod metrics;
pub mod photometric;
pub mod photometric_kernel;
pub mod reduce;
pub mod sources;
