//! monodepth-repro: a bit-deterministic reproducibility harness for Kim & Kim (2021),
//! *Revisiting Self-Supervised Monocular Depth Estimation*.
//!
//! # Map: paper section -> module
//! | paper | module | what |
//! |---|---|---|
//! | 3.1 depth representations (eqs. 1-3) | [`ops::depth_repr`] | scaled disparity, disparity, softplus, variance loss |
//! | 3.2-3.4 geometry and warping | [`ops::geometry`] | rotations, transforms, projection, sampling, inverse warp |
//! | 4 evaluation (Eigen protocol) | [`ops::metrics`], [`eval`] | mask, Garg crop, median scaling, seven metrics |
//! | 5, Tables 2-3 | [`experiment`] | the paper's experiment rows as data |
//! | 4-5, Tables 2-3 | [`train`] | the seeded training loop, checkpoints, evaluation, report |
//! | - | [`conformance`] | the golden-file contract (v1), registry, check and verify |
//! | - | [`determinism`] | ChaCha8 streams, tensor checksums, manifests |
//!
//! | - | [`plots`] | the report's figures |
//!
//! Dependencies point one way: `ops` <- `eval` and `conformance`; nothing depends on the binary.
//!
//! # References cited in the docs
//! `reference-semantics.md <section>` (the reference implementations' formulas, constants and
//! border rules, restated), `burn-notes.md` (measured facts about burn 0.22) and
//! `conformance-v1.md` (the golden format) are committed under `docs/`.

pub mod backend;
pub mod conformance;
pub mod data;
pub mod determinism;
pub mod error;
pub mod eval;
pub mod experiment;
pub mod host;
pub mod nn;
pub mod ops;
pub mod plots;
pub mod train;

pub use error::{Error, Result};
