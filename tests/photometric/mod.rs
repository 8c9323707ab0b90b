//! Family `photometric`: properties against independent host f64 formulas, gradient checks,
//! bad input and one snapshot (the goldens are checked in conformance).

mod bad_input;
mod fused;
mod gradients;
mod oracle;
mod properties;
mod snapshot;
