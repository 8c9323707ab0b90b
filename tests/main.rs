//! The one integration-test binary: each area is a module.

mod common;
mod conformance;
mod depth_repr;
mod determinism;
mod eval;
mod masks;
mod metrics;
