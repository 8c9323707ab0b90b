//! The one integration-test binary: each area is a module.

mod common;
mod conformance;
mod data;
mod data_geometry;
mod depth_repr;
mod determinism;
mod diagnostics;
mod docs;
mod eval;
mod experiment;
mod geometry;
mod hostile;
mod masks;
mod metrics;
mod module_maps;
mod nn;
mod photometric;
mod protocol;
mod record;
mod results;
mod train;
