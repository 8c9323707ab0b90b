//! Pure tensor functions, one family per file.
//!
//! Every function takes owned tensors and plain parameters and returns tensors: no hidden
//! state, no globals, no backend RNG, no device creation (the device comes from an input).
//! Maps stay maps (`[B,1,H,W]`); reductions are separate and named `*_loss`. Contract
//! violations (wrong ranks, mismatched shapes) panic with a message that names the function
//! and the shapes; data read from users is validated before it reaches these functions.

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
