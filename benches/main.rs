//! The one criterion bench binary: one group per family. Benches are not tests: nothing
//! here asserts a time.

mod depth_repr;
mod masks;
mod metrics;

criterion::criterion_main!(depth_repr::benches, masks::benches, metrics::benches);
