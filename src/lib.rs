//! monodepth-repro: a bit-deterministic reproducibility harness for Kim & Kim (2021),
//! *Revisiting Self-Supervised Monocular Depth Estimation*.
//!
//! # Map: paper section -> module
//! | paper | module | what |
//! |---|---|---|
//! | 3.1 depth representations (eqs. 1-3) | [`ops::depth_repr`] | scaled disparity, disparity, softplus, variance loss |
//! | 3.2 photometric error, illumination | [`ops::photometric`], [`ops::illumination`] | SSIM + L1, aI + b and its inverse and regulariser, DW-SSIM and its weight, smoothness |
//! | 3.2-3.4 geometry and warping | [`ops::geometry`] | rotations, transforms, projection, validity, sampling, inverse warp |
//! | 3.3 occlusion | [`ops::masks`], [`ops::sources`] | min reprojection, depth-consistency mask, DC-masked mean, M+D penalised minimum |
//! | 3.4 dynamic objects | [`ops::masks`] | auto-mask, uncertainty loss, motion-field normalisation, sparsity, smoothness |
//! | 4 evaluation (Eigen protocol) | [`ops::metrics`], [`eval`] | mask, Garg crop, median scaling, seven metrics |
//! | 4, Table 1 | [`nn`] | encoders, depth decoder, pose net, motion net |
//! | 5, Tables 2-3 | [`experiment`] | the paper's experiment rows as data |
//! | 3-5, a row's loss | [`train::plan`], [`train::step`], [`train::loss`] | the row resolved per axis; the networks' predictions; the loss composed from `ops` |
//! | 4-5, Tables 2-3 | [`train`] | the seeded training loop, checkpoints, evaluation |
//! | - | [`record`] | a run folder's files, typed, and whether a folder is current |
//! | 5, Tables 2-3 | [`results`] | the committed records, the report beside the paper's numbers, the ablation pairs |
//! | 5, ablations | [`protocol`] | paired comparisons over seeds: intervals, verdicts, minimum detectable effect |
//! | 5, truth diagnostics | [`diagnostics`] | errors on moving objects and occlusion edges vs the rest; mask agreement with the truth |
//! | - | [`conformance`] | the golden-file contract (v1 and its additions), registry, check and verify |
//! | - | [`determinism`] | ChaCha8 streams, tensor checksums, manifests |
//! | - | [`plots`] | the report's figures |
//! | 4, data | [`data`] | the synthetic KITTI-like drives (renderer, ground truth) and the loader of KITTI raw |
//! | - | [`backend`] | the burn devices the crate computes on (flex; ndarray, cuda, wgpu by feature) |
//! | - | `kernel` | the scaffold of the crate's own kernels: backend dispatch, conversions, reflection, one autodiff op (crate-private) |
//! | - | [`host`] | host tensors: shape and row-major f32 data between burn, goldens and evaluation |
//! | - | [`error`] | the crate's one error type and its exit codes |
//!
//! Dependencies point one way: `ops` <- `eval` and `conformance`; nothing depends on the binary.
//!
//! # References cited in the docs
//! `reference-semantics.md <section>` (the reference implementations' formulas, constants and
//! border rules, restated), `burn-notes.md` (measured facts about burn 0.22) and
//! `conformance-v1.md` (the golden format) are committed under `docs/`, with
//! `differences.md`: every difference from the paper and the reference implementations under
//! a slug, which the code that makes the choice cites (for example
//! DIFFERENCE(softplus-unclamped) in [`train::plan`]); `tests/docs.rs` checks the citations
//! against the headings, both ways.

#![warn(missing_docs)]

pub mod backend;
pub mod conformance;
pub mod data;
pub mod determinism;
pub mod diagnostics;
pub mod error;
pub mod eval;
pub mod experiment;
pub mod host;
pub(crate) mod kernel;
pub mod nn;
pub mod ops;
pub mod plots;
pub mod protocol;
pub mod record;
pub mod results;
pub mod train;

pub use error::{Error, Result};
