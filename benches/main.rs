//! The one criterion bench binary: one group per family.

use criterion::{criterion_group, criterion_main};

mod nn;

criterion_group!(nn_benches, nn::benches);
criterion_main!(nn_benches);
